#include "caoa/util/sha256.h"

#include <gtest/gtest.h>

#include <string>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Two blocks of padding (56 bytes) and more than one block of data.
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000, 'a')),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
}

TEST(Sha256, OfFileIsOfItsBytes) {
  ScopedTempDir dir;
  const std::string path = dir.File("weights.bin");
  std::string bytes(70000, '\0');  // Over a thousand 64-byte blocks.
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31 + 7);
  WriteFileAtomic(path, bytes);
  EXPECT_EQ(Sha256OfFile(path), Sha256Hex(bytes));
  EXPECT_NE(Sha256OfFile(path), Sha256Hex(bytes.substr(1)));
  EXPECT_THROW(Sha256OfFile(dir.File("missing.bin")), InputError);
}

}  // namespace
}  // namespace caoa
