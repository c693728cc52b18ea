caoa_add_library(caoa_eval SOURCES scan2cad_benchmark.cc annotation_statistics.cc eval_job.cc
                 DEPS caoa_io)
caoa_add_test(caoa_eval_test SOURCES scan2cad_benchmark_test.cc public_script_crosscheck_test.cc
                      eval_job_test.cc
              DEPS caoa_eval)
caoa_add_test(caoa_annotation_statistics_test SOURCES annotation_statistics_test.cc DEPS caoa_eval)
