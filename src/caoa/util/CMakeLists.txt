caoa_add_library(caoa_util
  SOURCES file.cc logging.cc manifest.cc progress.cc random.cc shard.cc string.cc
  DEPS glog::glog nlohmann_json::nlohmann_json)
caoa_add_test(caoa_util_test SOURCES util_test.cc DEPS caoa_util)
