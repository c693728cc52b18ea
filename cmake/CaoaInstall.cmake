# `cmake --install build --prefix P` (docs/install.md):
#   P/bin/caoa                         the command line
#   P/lib/libcaoa_*.a                  the static libraries, exported as caoa::<name>
#   P/lib/cmake/caoa/                  caoaConfig.cmake, caoaConfigVersion.cmake, caoaTargets.cmake
#   P/include/caoa/<module>/*.h        the public headers (with the generated util/version.h)
#   P/share/caoa/models/               the shipped models (caoa/, pool/, segmenter/), found at run
#                                      time relative to the binary (pipeline/shipped_models.h)
#   P/share/doc/caoa/                  README.md, LICENSE, CITATION.cff
#   P/${CAOA_PYTHON_INSTALL_DIR}/      the Python module, when it is built (its own install rule)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CAOA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/caoa)
set(CAOA_INSTALL_MODELSDIR ${CMAKE_INSTALL_DATADIR}/caoa/models)

install(TARGETS caoa RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

get_property(CAOA_INSTALLED_LIBRARIES GLOBAL PROPERTY CAOA_INSTALLED_LIBRARIES)
install(TARGETS ${CAOA_INSTALLED_LIBRARIES} EXPORT caoaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT caoaTargets NAMESPACE caoa:: DESTINATION ${CAOA_INSTALL_CMAKEDIR})

# Headers: every library header; not the tests' (*_test.h) nor the test-only testing/ folder.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/caoa/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/caoa
        FILES_MATCHING PATTERN "*.h"
        PATTERN "*_test.h" EXCLUDE
        PATTERN "testing" EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/generated/caoa/util/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/caoa/util)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CAOA_INSTALL_MODELSDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
              ${PROJECT_SOURCE_DIR}/CITATION.cff
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CAOA_EXPORTED_NAMES "")
foreach(library ${CAOA_INSTALLED_LIBRARIES})
  get_target_property(export_name ${library} EXPORT_NAME)
  list(APPEND CAOA_EXPORTED_NAMES caoa::${export_name})
endforeach()
string(REPLACE ";" " " CAOA_EXPORTED_NAMES "${CAOA_EXPORTED_NAMES}")
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/caoaConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/cmake/caoaConfig.cmake
                              INSTALL_DESTINATION ${CAOA_INSTALL_CMAKEDIR}
                              PATH_VARS CAOA_INSTALL_MODELSDIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/caoaConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/caoaConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/caoaConfigVersion.cmake
        DESTINATION ${CAOA_INSTALL_CMAKEDIR})

# The install test (tests/install/): installs into <build>/install-test/prefix, builds the tiny
# consumer project against it and runs the installed binary away from the source tree; a second
# test imports the installed Python module (skipped when it is not built).
if(CAOA_BUILD_TESTS)
  add_test(NAME caoa_install_test
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/run_install_test.sh
                   ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/install-test ${CMAKE_INSTALL_LIBDIR}
                   ${CAOA_PYTHON_INSTALL_DIR} ${CMAKE_COMMAND})
  set_tests_properties(caoa_install_test PROPERTIES TIMEOUT 600
                       FIXTURES_SETUP caoa_installed RESOURCE_LOCK caoa_install_prefix)
  add_test(NAME caoa_install_python_test
           COMMAND ${PROJECT_SOURCE_DIR}/tests/install/run_install_python_test.sh
                   ${CMAKE_BINARY_DIR}/install-test ${CAOA_PYTHON_INSTALL_DIR})
  set_tests_properties(caoa_install_python_test PROPERTIES TIMEOUT 300
                       FIXTURES_REQUIRED caoa_installed RESOURCE_LOCK caoa_install_prefix
                       SKIP_RETURN_CODE 77)
endif()
