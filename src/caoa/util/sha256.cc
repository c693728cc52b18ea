#include "caoa/util/sha256.h"

#include <nettle/sha2.h>

#include <cstdint>

#include "caoa/util/file.h"

namespace caoa {

std::string Sha256Hex(const std::string& bytes) {
  sha256_ctx context;
  sha256_init(&context);
  sha256_update(&context, bytes.size(), reinterpret_cast<const uint8_t*>(bytes.data()));
  uint8_t digest[SHA256_DIGEST_SIZE];
  sha256_digest(&context, sizeof(digest), digest);
  constexpr char kHexDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * sizeof(digest));
  for (const uint8_t byte : digest) {
    hex += kHexDigits[byte >> 4];
    hex += kHexDigits[byte & 15];
  }
  return hex;
}

std::string Sha256OfFile(const std::string& path) { return Sha256Hex(ReadFileToString(path)); }

}  // namespace caoa
