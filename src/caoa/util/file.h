// File helpers: bounded reads and crash-safe (atomic) writes.
//
// Every result file caoa writes goes through AtomicFileWriter: the data is written to a temporary
// name in the same folder, flushed to disk, then renamed over the target, so a job killed at any
// moment leaves either the previous complete file or the new one, never a half-written file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace caoa {

// Largest file any reader accepts unless told otherwise (4 GiB): a ScanNet scene is ~10 MB.
constexpr uint64_t kDefaultMaxFileBytes = 4ull << 30;

bool FileExists(const std::string& path);
bool DirectoryExists(const std::string& path);
uint64_t FileSize(const std::string& path);  // Throws InputError when missing.
// Creates `path` and its parents; throws InputError on failure.
void CreateDirectories(const std::string& path);
// Creates `dir` when needed and checks that a file can be written in it (InputError naming it
// otherwise): the trainings and builders call it before any work, so that an unwritable --out
// fails at once rather than after the first epoch.
void EnsureWritableFolder(const std::string& dir);
std::string JoinPaths(const std::string& a, const std::string& b);
std::string Basename(const std::string& path);  // "a/b/c.ply" -> "c.ply"
std::string Dirname(const std::string& path);   // "a/b/c.ply" -> "a/b"
std::string Stem(const std::string& path);      // "a/b/c.ply" -> "c"
// Files (not folders) directly inside `dir` whose names end with `suffix`, sorted by name.
std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix = "");
std::vector<std::string> ListDirectories(const std::string& dir);

// Reads a whole file; throws InputError when it is missing, unreadable or larger than max_bytes.
std::string ReadFileToString(const std::string& path, uint64_t max_bytes = kDefaultMaxFileBytes);

// Writes to "<path>.tmp.<pid>" and renames onto `path` in Commit(). If the writer is destroyed
// without Commit() (an exception, a failed check), the temporary file is removed.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Write(const void* data, size_t bytes);
  void Write(const std::string& text) { Write(text.data(), text.size()); }
  // Flushes, fsyncs and renames. Throws InputError on any I/O failure.
  void Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_path_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

// Convenience: atomically replaces `path` with `contents`.
void WriteFileAtomic(const std::string& path, const std::string& contents);

}  // namespace caoa
