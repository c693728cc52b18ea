# Command implementations (each RunX parses options, then calls a library function).
caoa_add_library(caoa_exe_lib
  SOURCES commands.cc eval_command.cc simulate_command.cc dataset_command.cc
          dataset_synthetic_command.cc align_train_command.cc capcm_command.cc align_command.cc
          segment_command.cc library_command.cc view_command.cc
  DEPS caoa_eval caoa_sim caoa_simulate caoa_render caoa_dataset caoa_align caoa_capcm caoa_nn
       caoa_pipeline caoa_segment CLI11::CLI11)

add_executable(caoa caoa.cc)
target_link_libraries(caoa PRIVATE caoa_exe_lib)
set_target_properties(caoa PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
caoa_add_test(caoa_exe_test SOURCES caoa_test.cc eval_command_test.cc library_command_test.cc
              config_test.cc
              DEPS caoa_exe_lib)
if(CAOA_BUILD_TESTS)
  target_compile_definitions(caoa_exe_test PRIVATE CAOA_BINARY="$<TARGET_FILE:caoa>")
endif()
# Kill-part-way tests: SIGKILL `caoa` dataset builds and trainings, then --resume them.
caoa_add_test(caoa_crash_safety_test SOURCES crash_safety_test.cc DEPS caoa_exe_lib
              TIMEOUT 1800)
if(CAOA_BUILD_TESTS)
  target_compile_definitions(caoa_crash_safety_test PRIVATE CAOA_BINARY="$<TARGET_FILE:caoa>")
  add_dependencies(caoa_crash_safety_test caoa)
endif()
# Dataset, training and help commands with messy input (broken OBJ, no test split, unwritable --out).
caoa_add_test(caoa_data_cli_test SOURCES data_cli_test.cc DEPS caoa_exe_lib TIMEOUT 600)
if(CAOA_BUILD_TESTS)
  target_compile_definitions(caoa_data_cli_test PRIVATE CAOA_BINARY="$<TARGET_FILE:caoa>")
  add_dependencies(caoa_data_cli_test caoa)
endif()
# The fan-out recipe of docs/distributed.md: two local shards of `caoa align`, merged, evaluated.
if(CAOA_BUILD_TESTS)
  add_test(NAME caoa_fanout_align_test
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/test_fanout_align.sh $<TARGET_FILE:caoa>)
  set_tests_properties(caoa_fanout_align_test PROPERTIES TIMEOUT 600)
endif()
# `caoa view` in a real browser: headless Chromium + puppeteer-core (web/test/, docs/viewer.md);
# skipped (exit 77) without Chromium, node, web/node_modules or the viewer's script.
if(CAOA_BUILD_TESTS)
  add_test(NAME caoa_viewer_browser_test
           COMMAND ${PROJECT_SOURCE_DIR}/web/test/run_viewer_browser_test.sh $<TARGET_FILE:caoa>)
  set_tests_properties(caoa_viewer_browser_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
