# Google Benchmark targets: run by hand (never by ctest), e.g. ./build/benchmarks/caoa_bench_geometry
function(caoa_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE CAOA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

caoa_add_benchmark(caoa_bench_geometry SOURCES bench_geometry.cc DEPS caoa_geometry)
caoa_add_benchmark(caoa_bench_io SOURCES bench_io.cc DEPS caoa_io)
caoa_add_benchmark(caoa_bench_align SOURCES bench_align.cc DEPS caoa_align caoa_sim)
caoa_add_benchmark(caoa_bench_capcm SOURCES bench_capcm.cc DEPS caoa_capcm)
caoa_add_benchmark(caoa_bench_pipeline SOURCES bench_pipeline.cc DEPS caoa_pipeline caoa_sim)
caoa_add_benchmark(caoa_bench_sparse SOURCES bench_sparse.cc DEPS caoa_sparse caoa_align caoa_io caoa_sim)
