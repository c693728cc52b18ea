# caoa_add_library(NAME [TEST_ONLY] SOURCES a.cc b.cc DEPS lib1 lib2)
# A library that is not TEST_ONLY is installed and exported as caoa::<NAME without caoa_>
# (cmake/CaoaInstall.cmake, docs/install.md); the same alias exists in the build tree.
function(caoa_add_library name)
  cmake_parse_arguments(ARG "TEST_ONLY" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                             $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                             $<INSTALL_INTERFACE:include>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(NOT ARG_TEST_ONLY)
    string(REGEX REPLACE "^caoa_" "" export_name ${name})
    set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name})
    add_library(caoa::${export_name} ALIAS ${name})
    set_property(GLOBAL APPEND PROPERTY CAOA_INSTALLED_LIBRARIES ${name})
  endif()
endfunction()

# caoa_add_test(NAME SOURCES a_test.cc DEPS lib1) -- one GoogleTest binary, every TEST registered.
function(caoa_add_test name)
  if(NOT CAOA_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} caoa_testing GTest::gtest GTest::gtest_main)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  if(CAOA_SANITIZE)
    # ASan + UBSan run caoa's code 2-5x slower (scripts/sanitize.sh): more time, never a skip.
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 4")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()
