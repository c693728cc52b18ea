// For the command-line tests of exe/: `caoa <arguments>` through RunCommandLine in the test's own
// process (no process start: LibTorch takes seconds to load on a busy machine), stdout captured.
// For commands that only print; a command whose output must be read from a file or that may
// crash runs as a child process (RunShellCommand of testing/testing.h).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "caoa/exe/commands.h"
#include "caoa/testing/testing.h"
#include "caoa/util/string.h"

namespace caoa {

inline CommandResult RunCaoaInProcess(const std::string& arguments) {
  std::vector<std::string> words = {"caoa"};
  for (const std::string& word : SplitWhitespace(arguments)) words.push_back(word);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  CommandResult result;
  testing::internal::CaptureStdout();
  result.exit_code = RunCommandLine(static_cast<int>(words.size()), argv.data());
  result.output = testing::internal::GetCapturedStdout();
  return result;
}

inline bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace caoa
