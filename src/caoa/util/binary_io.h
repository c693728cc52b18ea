// Byte strings of caoa's binary file formats (dataset shards, embedding caches): fields are
// written with memcpy in the machine's byte order (little-endian on every supported machine; a
// format that must detect a foreign byte order stores a byte-order mark), and reads are bounds
// checked so that a truncated or corrupt file gives an InputError naming it, never a crash.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace caoa {

// FNV-1a over 64-bit words (then over the trailing bytes), seeded with the size and finalised
// with MixBits: cheap enough (one multiply per 8 bytes) to verify every record on every read,
// and every single-word change alters the result. The dataset shard format's checksum.
uint64_t WordChecksum(const char* data, size_t size);

// MixBits chained over 64-bit words, the last one zero-padded. The embedding cache format's
// checksum (kept so that caches written before stay readable and byte-identical).
uint64_t MixedWordChecksum(const char* data, size_t size);

// Appends fields to a byte string.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "Put copies raw bytes");
    PutBytes(&value, sizeof(T));
  }
  void PutBytes(const void* data, size_t size) {
    if (size == 0) return;
    const size_t at = bytes_.size();
    bytes_.resize(at + size);
    std::memcpy(&bytes_[at], data, size);
  }
  // The elements' raw bytes, without a count. T is a packed value type: a number or a
  // fixed-size Eigen vector (not trivially copyable by the letter, but plain floats).
  template <typename T>
  void PutArray(const std::vector<T>& values) {
    PutBytes(values.data(), values.size() * sizeof(T));
  }
  // A uint32 length, then the characters. CHECK-fails above `max_bytes`.
  void PutString(const std::string& text,
                 uint32_t max_bytes = std::numeric_limits<uint32_t>::max());

  std::string& bytes() { return bytes_; }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Reads fields in order from a byte range that it does not own. Every overrun throws
// InputError(path, what + ": " + reason + " (at byte N)").
class ByteReader {
 public:
  ByteReader(const char* data, size_t size, std::string path, std::string what)
      : data_(data), size_(size), path_(std::move(path)), what_(std::move(what)) {}

  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>, "Get copies raw bytes");
    T value;
    GetBytes(&value, sizeof(T));
    return value;
  }
  void GetBytes(void* out, size_t size) {
    Require(size);
    if (size > 0) std::memcpy(out, data_ + position_, size);
    position_ += size;
  }
  // `count` elements written by PutArray.
  template <typename T>
  std::vector<T> GetArray(size_t count) {
    if (count > (size_ - position_) / sizeof(T)) Fail("truncated");
    std::vector<T> values(count);
    GetBytes(static_cast<void*>(values.data()), count * sizeof(T));
    return values;
  }
  // A string written by PutString; fails when its length exceeds `max_bytes`.
  std::string GetString(uint32_t max_bytes = std::numeric_limits<uint32_t>::max());

  size_t position() const { return position_; }
  size_t remaining() const { return size_ - position_; }
  [[noreturn]] void Fail(const std::string& reason) const;

 private:
  void Require(size_t bytes) const {
    if (bytes > size_ - position_) Fail("truncated");
  }

  const char* data_;
  size_t size_;
  size_t position_ = 0;
  std::string path_;
  std::string what_;
};

}  // namespace caoa
