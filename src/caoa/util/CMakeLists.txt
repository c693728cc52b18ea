caoa_add_library(caoa_util
  SOURCES binary_io.cc file.cc logging.cc progress.cc random.cc shard.cc string.cc
  DEPS glog::glog)
caoa_add_test(caoa_util_test SOURCES util_test.cc binary_io_test.cc DEPS caoa_util)
