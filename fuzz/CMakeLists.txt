# One libFuzzer executable per reader; see fuzz/fuzz_common.h and docs/reliability.md.

set(CAOA_FUZZ_TARGETS ply obj json scan2cad scannet cad_library instance_masks prediction_csv vox
    npy)
foreach(target ${CAOA_FUZZ_TARGETS})
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE caoa_io)
  target_include_directories(${target}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()

