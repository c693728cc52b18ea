// Throwing checks and the project's error types.
//
// Bad input never aborts the process: readers and commands throw caoa::InputError, which names the
// offending file and the reason, and the `caoa` binary turns it into a message and exit code 2.
// Internal invariants use CAOA_CHECK, which throws caoa::Error with the failed expression.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace caoa {

// Base class of every exception thrown by caoa.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A user-supplied file or option is missing, malformed or out of range.
class InputError : public Error {
 public:
  InputError(const std::string& path, const std::string& reason)
      : Error(path.empty() ? reason : path + ": " + reason), path_(path), reason_(reason) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_;
  std::string reason_;
};

namespace internal {

// Collects a message with operator<< and throws it when the full expression ends.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* expression) {
    stream_ << "Check failed at " << file << ":" << line << ": " << expression << ". ";
  }
  ~CheckFailure() noexcept(false) { throw Error(stream_.str()); }
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

}  // namespace internal

// Formats anything streamable into a string: StrCat("a", 1, 2.5).
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}

}  // namespace caoa

#define CAOA_CHECK(condition) \
  if (condition) {            \
  } else                      \
    ::caoa::internal::CheckFailure(__FILE__, __LINE__, #condition).stream()

#define CAOA_CHECK_EQ(a, b) CAOA_CHECK((a) == (b)) << (a) << " vs " << (b) << ". "
#define CAOA_CHECK_LT(a, b) CAOA_CHECK((a) < (b)) << (a) << " vs " << (b) << ". "
#define CAOA_CHECK_LE(a, b) CAOA_CHECK((a) <= (b)) << (a) << " vs " << (b) << ". "
#define CAOA_CHECK_GT(a, b) CAOA_CHECK((a) > (b)) << (a) << " vs " << (b) << ". "
#define CAOA_CHECK_GE(a, b) CAOA_CHECK((a) >= (b)) << (a) << " vs " << (b) << ". "

// Throws InputError(path, message) when `condition` is false; the message is streamed.
#define CAOA_CHECK_INPUT(condition, path, message)                  \
  do {                                                              \
    if (!(condition)) {                                             \
      std::ostringstream caoa_check_input_stream;                   \
      caoa_check_input_stream << message;                           \
      throw ::caoa::InputError((path), caoa_check_input_stream.str()); \
    }                                                               \
  } while (false)
