caoa_add_library(caoa_util
  SOURCES binary_io.cc file.cc logging.cc manifest.cc progress.cc random.cc sha256.cc shard.cc
          string.cc
  DEPS glog::glog nlohmann_json::nlohmann_json)
# SHA-256 from nettle (Debian nettle-dev): GLOBAL so that the folders linking caoa_util resolve
# the imported target of its link interface.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET GLOBAL nettle)
target_link_libraries(caoa_util PRIVATE PkgConfig::NETTLE)
caoa_add_test(caoa_util_test
  SOURCES util_test.cc binary_io_test.cc enum_names_test.cc sha256_test.cc DEPS caoa_util)
