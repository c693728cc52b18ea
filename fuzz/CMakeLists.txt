# One libFuzzer executable per reader; see fuzz/fuzz_common.h and docs/reliability.md.
# The CAD library index reader lives in caoa_sim, which links Open3D: only the sources that
# the index reader needs (cad_library.cc and the cad_shapes*.cc generators) are compiled here.
add_library(caoa_fuzz_cad_library STATIC
  ${PROJECT_SOURCE_DIR}/src/caoa/sim/cad_library.cc
  ${PROJECT_SOURCE_DIR}/src/caoa/sim/cad_shapes.cc)
target_link_libraries(caoa_fuzz_cad_library PUBLIC caoa_io)
# GenerateShape (cad_shapes.cc) dispatches to the per-family generators.
file(GLOB CAOA_FUZZ_CAD_SHAPE_FAMILIES ${PROJECT_SOURCE_DIR}/src/caoa/sim/cad_shapes_*.cc)
list(FILTER CAOA_FUZZ_CAD_SHAPE_FAMILIES EXCLUDE REGEX "_test\\.cc$")
target_sources(caoa_fuzz_cad_library PRIVATE ${CAOA_FUZZ_CAD_SHAPE_FAMILIES})

set(CAOA_FUZZ_TARGETS ply obj json scan2cad scannet cad_library instance_masks prediction_csv)
foreach(target ${CAOA_FUZZ_TARGETS})
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE caoa_io)
  target_include_directories(${target}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(cad_library_fuzzer PRIVATE caoa_fuzz_cad_library)

