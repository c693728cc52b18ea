#include "caoa/util/binary_io.h"

#include <algorithm>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {

uint64_t WordChecksum(const char* data, size_t size) {
  constexpr uint64_t kPrime = 0x100000001b3ull;
  uint64_t hash = 0xcbf29ce484222325ull ^ size;
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t word;
    std::memcpy(&word, data + i, 8);
    hash = (hash ^ word) * kPrime;
  }
  for (; i < size; ++i) hash = (hash ^ static_cast<uint8_t>(data[i])) * kPrime;
  return MixBits(hash);
}

uint64_t MixedWordChecksum(const char* data, size_t size) {
  uint64_t hash = 0x9e3779b97f4a7c15ull;
  for (size_t i = 0; i < size; i += 8) {
    uint64_t word = 0;
    std::memcpy(&word, data + i, std::min<size_t>(8, size - i));
    hash = MixBits(hash ^ word);
  }
  return hash;
}

void ByteWriter::PutString(const std::string& text, uint32_t max_bytes) {
  CAOA_CHECK_LE(text.size(), max_bytes) << "string too long for its binary field";
  Put<uint32_t>(static_cast<uint32_t>(text.size()));
  bytes_ += text;
}

std::string ByteReader::GetString(uint32_t max_bytes) {
  const uint32_t length = Get<uint32_t>();
  if (length > max_bytes) Fail("string length " + std::to_string(length) + " too large");
  Require(length);
  std::string text(data_ + position_, length);
  position_ += length;
  return text;
}

void ByteReader::Fail(const std::string& reason) const {
  throw InputError(path_, what_ + ": " + reason + " (at byte " + std::to_string(position_) + ")");
}

}  // namespace caoa
