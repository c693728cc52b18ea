#include "caoa/util/binary_io.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "caoa/util/check.h"

namespace caoa {
namespace {

TEST(BinaryIo, FieldsRoundTrip) {
  ByteWriter out;
  out.Put<uint32_t>(0x01020304u);
  out.Put<double>(-2.5);
  out.PutString("chair");
  out.PutString("");
  out.PutArray(std::vector<float>{1.0f, -0.25f, 3.5f});
  out.PutBytes("END", 3);
  // 4 + 8 + (4 + 5) + 4 + 3 * 4 + 3 bytes, in that order.
  ASSERT_EQ(out.bytes().size(), 40u);
  EXPECT_EQ(out.bytes().substr(16, 5), "chair");

  ByteReader in(out.bytes().data(), out.bytes().size(), "file.bin", "test record");
  EXPECT_EQ(in.Get<uint32_t>(), 0x01020304u);
  EXPECT_EQ(in.Get<double>(), -2.5);
  EXPECT_EQ(in.GetString(), "chair");
  EXPECT_EQ(in.GetString(), "");
  EXPECT_EQ(in.GetArray<float>(3), (std::vector<float>{1.0f, -0.25f, 3.5f}));
  char end[3];
  in.GetBytes(end, 3);
  EXPECT_EQ(std::string(end, 3), "END");
  EXPECT_EQ(in.position(), 40u);
  EXPECT_EQ(in.remaining(), 0u);
}

// The error names the file, what was being read, why and where.
std::string ReadError(const std::string& bytes, const std::function<void(ByteReader*)>& read) {
  ByteReader in(bytes.data(), bytes.size(), "file.bin", "test record");
  try {
    read(&in);
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "file.bin");
    return error.reason();
  }
  return "no error";
}

TEST(BinaryIo, OverrunsThrowInputErrors) {
  ByteWriter out;
  out.Put<uint32_t>(7);
  out.PutBytes("abc", 3);
  const std::string bytes = out.bytes();
  EXPECT_EQ(ReadError(bytes, [](ByteReader* in) { in->Get<uint64_t>(); }),
            "test record: truncated (at byte 0)");
  // A string claiming 7 characters where 3 remain.
  EXPECT_EQ(ReadError(bytes, [](ByteReader* in) { in->GetString(); }),
            "test record: truncated (at byte 4)");
  EXPECT_EQ(ReadError(bytes, [](ByteReader* in) { in->GetString(/*max_bytes=*/6); }),
            "test record: string length 7 too large (at byte 4)");
  // An element count whose byte size would wrap around is caught before any allocation.
  EXPECT_EQ(ReadError(bytes, [](ByteReader* in) { in->GetArray<double>(size_t{1} << 62); }),
            "test record: truncated (at byte 0)");
  EXPECT_EQ(ReadError(bytes, [](ByteReader* in) { in->Fail("bad magic"); }),
            "test record: bad magic (at byte 0)");
}

TEST(BinaryIo, StringLimitIsCheckedOnWrite) {
  ByteWriter out;
  EXPECT_THROW(out.PutString("too long", /*max_bytes=*/4), Error);
  out.PutString("fits", /*max_bytes=*/4);
  EXPECT_EQ(out.bytes().size(), 8u);
}

// The values are part of the file formats (dataset shards, embedding caches): a change here
// makes every file written before unreadable.
TEST(BinaryIo, ChecksumsArePinned) {
  const std::string text = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(WordChecksum("", 0), 0xc3817c016ba4ff30ull);
  EXPECT_EQ(WordChecksum(text.data(), text.size()), 0x1f6805f7b28e198cull);
  EXPECT_EQ(MixedWordChecksum("", 0), 0x9e3779b97f4a7c15ull);  // Its seed.
  EXPECT_EQ(MixedWordChecksum(text.data(), text.size()), 0x75555b1677ff0066ull);
}

TEST(BinaryIo, ChecksumsSeeEveryWord) {
  std::string bytes(64, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7);
  const uint64_t word = WordChecksum(bytes.data(), bytes.size());
  const uint64_t mixed = MixedWordChecksum(bytes.data(), bytes.size());
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string changed = bytes;
    changed[i] ^= 1;
    EXPECT_NE(WordChecksum(changed.data(), changed.size()), word) << "byte " << i;
    EXPECT_NE(MixedWordChecksum(changed.data(), changed.size()), mixed) << "byte " << i;
  }
  // WordChecksum also covers the length; the embedding cache's zero-pads its last word (its
  // format stores the entry sizes, so a trailing zero cannot go unnoticed there).
  EXPECT_NE(WordChecksum("a\0", 2), WordChecksum("a", 1));
  EXPECT_EQ(MixedWordChecksum("a\0", 2), MixedWordChecksum("a", 1));
}

}  // namespace
}  // namespace caoa
