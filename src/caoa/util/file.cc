#include "caoa/util/file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "caoa/util/check.h"

namespace caoa {
namespace fs = std::filesystem;

bool FileExists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

bool DirectoryExists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

uint64_t FileSize(const std::string& path) {
  struct stat info;
  CAOA_CHECK_INPUT(stat(path.c_str(), &info) == 0, path, "cannot open: " << std::strerror(errno));
  CAOA_CHECK_INPUT(S_ISREG(info.st_mode), path, "not a regular file");
  return static_cast<uint64_t>(info.st_size);
}

void CreateDirectories(const std::string& path) {
  if (path.empty() || DirectoryExists(path)) return;
  std::error_code error;
  fs::create_directories(path, error);
  CAOA_CHECK_INPUT(!error && DirectoryExists(path), path,
                   "cannot create folder: " << error.message());
}

void EnsureWritableFolder(const std::string& dir) {
  CreateDirectories(dir);
  // Root passes permission checks, so probe by writing rather than with access(2).
  const std::string probe = JoinPaths(dir, StrCat(".caoa_write_probe.", getpid()));
  const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  CAOA_CHECK_INPUT(fd >= 0, dir, "output folder is not writable: " << std::strerror(errno));
  close(fd);
  std::remove(probe.c_str());
}

std::string JoinPaths(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  if (!b.empty() && b.front() == '/') return b;
  return a.back() == '/' ? a + b : a + "/" + b;
}

std::string Basename(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Dirname(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string Stem(const std::string& path) {
  const std::string base = Basename(path);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

namespace {
std::vector<std::string> ListEntries(const std::string& dir, bool want_dirs,
                                     const std::string& suffix) {
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "not a folder");
  std::vector<std::string> names;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    const bool is_dir = entry.is_directory();
    if (is_dir != want_dirs) continue;
    if (!suffix.empty() &&
        (name.size() < suffix.size() ||
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)) {
      continue;
    }
    names.push_back(JoinPaths(dir, name));
  }
  CAOA_CHECK_INPUT(!error, dir, "cannot list folder: " << error.message());
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix) {
  return ListEntries(dir, /*want_dirs=*/false, suffix);
}

std::vector<std::string> ListDirectories(const std::string& dir) {
  return ListEntries(dir, /*want_dirs=*/true, "");
}

std::string ReadFileToString(const std::string& path, uint64_t max_bytes) {
  const uint64_t size = FileSize(path);
  CAOA_CHECK_INPUT(size <= max_bytes, path,
                   "file is " << size << " bytes, over the limit of " << max_bytes << " bytes");
  std::ifstream in(path, std::ios::binary);
  CAOA_CHECK_INPUT(in.good(), path, "cannot open for reading");
  std::string contents(size, '\0');
  in.read(contents.data(), static_cast<std::streamsize>(size));
  CAOA_CHECK_INPUT(static_cast<uint64_t>(in.gcount()) == size, path, "read failed");
  return contents;
}

AtomicFileWriter::AtomicFileWriter(const std::string& path)
    : path_(path), temp_path_(path + ".tmp." + std::to_string(getpid())) {
  const std::string dir = Dirname(path);
  CAOA_CHECK_INPUT(DirectoryExists(dir), path, "output folder " << dir << " does not exist");
  file_ = std::fopen(temp_path_.c_str(), "wb");
  CAOA_CHECK_INPUT(file_ != nullptr, temp_path_, "cannot create: " << std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicFileWriter::Write(const void* data, size_t bytes) {
  CAOA_CHECK(file_ != nullptr && !committed_) << "write after commit";
  if (bytes == 0) return;
  CAOA_CHECK_INPUT(std::fwrite(data, 1, bytes, file_) == bytes, temp_path_,
                   "write failed: " << std::strerror(errno));
}

void AtomicFileWriter::Commit() {
  CAOA_CHECK(file_ != nullptr && !committed_) << "commit twice";
  const bool flushed = std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  CAOA_CHECK_INPUT(flushed && closed, temp_path_, "flush failed: " << std::strerror(errno));
  CAOA_CHECK_INPUT(std::rename(temp_path_.c_str(), path_.c_str()) == 0, path_,
                   "cannot rename from " << temp_path_ << ": " << std::strerror(errno));
  committed_ = true;
}

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  AtomicFileWriter writer(path);
  writer.Write(contents);
  writer.Commit();
}

}  // namespace caoa
