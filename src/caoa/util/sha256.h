// SHA-256 (FIPS 180-4) of a byte string or a file, from nettle: the digests that the model
// manifests, the segment / align summaries and the CAD pool's cache keys record.
#pragma once

#include <string>

namespace caoa {

// Lowercase hex digest (64 characters).
std::string Sha256Hex(const std::string& bytes);
// Of a whole file; throws InputError when it cannot be read.
std::string Sha256OfFile(const std::string& path);

}  // namespace caoa
