// Test helpers: temporary folders and the real fixture data in ../shared/data/real.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace caoa {

// ../shared/data/real beside the checkout (or $CAOA_REAL_DATA); "" when absent.
std::string RealDataDir();

// A fresh empty folder under the system temp dir, removed with its contents on destruction.
class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// The exit code (-1 when the command did not exit normally) and the output (stdout and stderr
// together) of a shell command line.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
CommandResult RunShellCommand(const std::string& command_line);

// Writes `contents` to `path` (not atomically: tests also write broken files on purpose).
void WriteTestFile(const std::string& path, const std::string& contents);

}  // namespace caoa

// Skips the current test with a clear message when the real fixture data is absent.
#define CAOA_REQUIRE_REAL_DATA()                                                        \
  do {                                                                                  \
    if (::caoa::RealDataDir().empty()) {                                                \
      GTEST_SKIP() << "real fixture data not found (../shared/data/real or "            \
                      "$CAOA_REAL_DATA); skipping";                                     \
    }                                                                                   \
  } while (false)
