// Shared helpers of the libFuzzer targets in fuzz/.
//
// Contract tested by every target: a reader given arbitrary bytes either returns a well-formed
// result or throws caoa::InputError whose message names the file. Any other exception (a
// caoa::Error from an internal check, an nlohmann::json exception, std::bad_alloc, ...) escapes
// the fuzz target and libFuzzer reports it as a crash, like the sanitizers' reports, leaks,
// timeouts (-timeout) and allocations over -malloc_limit_mb.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "caoa/util/check.h"

namespace caoa_fuzz {

// A private folder for the inputs, created once per process (in /dev/shm when it exists, so that
// the per-input file writes stay in memory) and removed at exit.
inline const std::string& TempDir() {
  static const std::string dir = [] {
    const char* base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string pattern = std::string(base) + "/caoa_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    static std::string cleanup_dir = pattern;
    std::atexit([] {
      const std::string command = "rm -rf '" + cleanup_dir + "'";
      if (std::system(command.c_str()) != 0) std::fprintf(stderr, "could not remove %s\n",
                                                          cleanup_dir.c_str());
    });
    return pattern;
  }();
  return dir;
}

inline std::string TempPath(const std::string& name) { return TempDir() + "/" + name; }

// Writes bytes to `path` (plain write: the readers must cope with whatever is there).
inline void WriteBytes(const std::string& path, const uint8_t* data, size_t size) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    std::perror(path.c_str());
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
}

inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = TempPath(name);
  WriteBytes(path, data, size);
  return path;
}

// An InputError must name the file it is about (the path given to the reader).
inline void CheckNamesFile(const caoa::InputError& error, const std::string& path) {
  if (std::string(error.what()).find(path) == std::string::npos) {
    std::fprintf(stderr, "InputError does not name %s: %s\n", path.c_str(), error.what());
    std::abort();
  }
}

// Aborts (a crash for libFuzzer) when a successful read breaks an invariant.
#define CAOA_FUZZ_ASSERT(condition)                                               \
  do {                                                                            \
    if (!(condition)) {                                                           \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #condition,     \
                   __FILE__, __LINE__);                                           \
      std::abort();                                                               \
    }                                                                             \
  } while (false)

}  // namespace caoa_fuzz
