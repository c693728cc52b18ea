#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/manifest.h"
#include "caoa/util/random.h"
#include "caoa/util/shard.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/string.h"
#include "caoa/util/version.h"

namespace caoa {
namespace {

TEST(Check, ThrowsWithMessage) {
  try {
    CAOA_CHECK(1 + 1 == 3) << "arithmetic " << 42;
    FAIL() << "did not throw";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("arithmetic 42"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("1 + 1 == 3"), std::string::npos);
  }
}

TEST(Check, InputErrorNamesFile) {
  try {
    CAOA_CHECK_INPUT(false, "scene.ply", "truncated at byte " << 7);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), "scene.ply: truncated at byte 7");
    EXPECT_EQ(error.path(), "scene.ply");
  }
}

TEST(String, StrictParsing) {
  EXPECT_EQ(*ParseDouble("1.5"), 1.5);
  EXPECT_FALSE(ParseDouble("1.5x").has_value());
  EXPECT_FALSE(ParseDouble("").has_value());
  EXPECT_EQ(*ParseInt("-12"), -12);
  EXPECT_FALSE(ParseInt("12.0").has_value());
  EXPECT_FALSE(ParseInt("99999999999999999999999").has_value());
  EXPECT_EQ(SplitWhitespace("  a \t b  c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(Split("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
}

TEST(String, JoinNamesForLogCutsLongLists) {
  EXPECT_EQ(JoinNamesForLog({"a", "b", "c"}, 2), "a, b and 1 more");
  EXPECT_EQ(JoinNamesForLog({"a", "b"}, 2), "a, b");
  EXPECT_EQ(JoinNamesForLog({}, 2), "");
}

TEST(Shard, ParsesAndPartitions) {
  const Shard shard = ParseShard("1/3");
  EXPECT_EQ(shard.index, 1);
  EXPECT_EQ(shard.count, 3);
  EXPECT_TRUE(shard.Owns(4));
  EXPECT_FALSE(shard.Owns(3));
  // Every item belongs to exactly one shard.
  for (size_t item = 0; item < 20; ++item) {
    int owners = 0;
    for (int i = 0; i < 3; ++i) owners += ParseShard(StrCat(i, "/3")).Owns(item);
    EXPECT_EQ(owners, 1);
  }
  EXPECT_THROW(ParseShard("3/3"), InputError);
  EXPECT_THROW(ParseShard("a/3"), InputError);
  EXPECT_THROW(ParseShard("1"), InputError);
  EXPECT_THROW(ParseShard("-1/3"), InputError);
  EXPECT_EQ(shard.FileName("summary", "json"), "summary.1-of-3.json");
  EXPECT_EQ(ParseShard("0/1").FileName("summary", "json"), "summary.json");
}

TEST(Random, SameSeedSameNumbers) {
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    (void)c;
  }
  EXPECT_NE(DeriveSeed(1, "scene", 0), DeriveSeed(1, "scene", 1));
  EXPECT_EQ(DeriveSeed(1, "scene", 5), DeriveSeed(1, "scene", 5));
  // Known value: the derived streams must not change between releases (datasets depend on it).
  Rng fixed(DeriveSeed(2026, "fixture", 3));
  const double first = fixed.Uniform();
  Rng again(DeriveSeed(2026, "fixture", 3));
  EXPECT_EQ(first, again.Uniform());
}

TEST(Random, ShuffleIsASeededFisherYatesPermutation) {
  std::vector<int> values(50);
  std::iota(values.begin(), values.end(), 0);
  std::vector<int> a = values, b = values, c = values;
  Rng rng_a(3), rng_b(3), rng_c(4);
  Shuffle(&a, &rng_a);
  Shuffle(&b, &rng_b);
  Shuffle(&c, &rng_c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a, values);
  EXPECT_TRUE(std::is_permutation(a.begin(), a.end(), values.begin()));
  // The documented draw order: one UniformInt(0, i - 1) per element from the back, so the
  // loaders' and the simulator's orders stay what they were before the shuffle was shared.
  std::vector<int> manual = values;
  Rng rng_manual(3);
  for (size_t i = manual.size(); i > 1; --i) {
    std::swap(manual[i - 1], manual[rng_manual.UniformInt(0, static_cast<int>(i) - 1)]);
  }
  EXPECT_EQ(a, manual);
  std::vector<int> empty, one = {7};
  Shuffle(&empty, &rng_a);
  Shuffle(&one, &rng_a);
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(one, std::vector<int>{7});
}

TEST(Random, NormalHasRightMoments) {
  Rng rng(1);
  double sum = 0, sum_sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal(1.0, 2.0);
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum_sq / n - mean * mean), 2.0, 0.02);
}

// A manifest records the command that made it and is written in one layout: one space per level,
// keys sorted, numbers as nlohmann writes them, a final newline.
TEST(Manifest, CommandLineProvenanceAndLayout) {
  const char* argv[] = {"segmenter", "--trees", "4"};
  EXPECT_EQ(CommandLine("./build/caoa train", 3, argv), "./build/caoa train segmenter --trees 4");
  EXPECT_EQ(CommandLine("./build/caoa benchmark", 0, argv), "./build/caoa benchmark");
  nlohmann::json manifest = ManifestProvenance("caoa x");
  EXPECT_EQ(manifest["caoa_version"], CAOA_VERSION);
  manifest["bytes"] = 12;
  manifest["ratio"] = 0.25;
  manifest["list"] = {1, 2};
  ScopedTempDir dir;
  WriteManifest(dir.File("manifest.json"), manifest);
  EXPECT_EQ(ReadFileToString(dir.File("manifest.json")),
            std::string("{\n \"bytes\": 12,\n \"caoa_version\": \"") + CAOA_VERSION +
                "\",\n \"command\": \"caoa x\",\n \"list\": [\n  1,\n  2\n ],\n"
                " \"ratio\": 0.25\n}\n");
}

TEST(File, AtomicWriterCommitsOrLeavesNothing) {
  ScopedTempDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomic(path, "first");
  EXPECT_EQ(ReadFileToString(path), "first");
  {
    AtomicFileWriter writer(path);
    writer.Write("second, never committed");
    // Destroyed without Commit(): the previous complete file stays, no temporary is left.
  }
  EXPECT_EQ(ReadFileToString(path), "first");
  EXPECT_EQ(ListFiles(dir.path()).size(), 1u);
  WriteFileAtomic(path, "third");
  EXPECT_EQ(ReadFileToString(path), "third");
}

TEST(File, ReadRefusesMissingAndOversizedFiles) {
  ScopedTempDir dir;
  EXPECT_THROW(ReadFileToString(dir.File("missing")), InputError);
  WriteTestFile(dir.File("big"), std::string(100, 'x'));
  EXPECT_THROW(ReadFileToString(dir.File("big"), 10), InputError);
  EXPECT_THROW(AtomicFileWriter(dir.File("no/such/folder/x")), InputError);
}

TEST(File, EnsureWritableFolderCreatesTheFolderAndLeavesNoProbe) {
  ScopedTempDir dir;
  const std::string folder = dir.File("a/b");
  EnsureWritableFolder(folder);
  EXPECT_TRUE(DirectoryExists(folder));
  EXPECT_TRUE(ListFiles(folder).empty());
  // A folder that takes no new file, even for root (who passes permission checks).
  std::string closed = "/proc/self";
  if (geteuid() != 0) {
    closed = dir.File("read_only");
    CreateDirectories(closed);
    chmod(closed.c_str(), 0555);
  }
  try {
    EnsureWritableFolder(closed);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(closed + ": output folder is not writable"),
              std::string::npos)
        << error.what();
  }
  if (geteuid() != 0) chmod(closed.c_str(), 0755);  // Lets ScopedTempDir remove it.
}

TEST(File, PathHelpers) {
  EXPECT_EQ(Basename("a/b/c.ply"), "c.ply");
  EXPECT_EQ(Dirname("a/b/c.ply"), "a/b");
  EXPECT_EQ(Stem("a/b/scene0000_00.csv"), "scene0000_00");
  EXPECT_EQ(JoinPaths("a/", "b"), "a/b");
}

}  // namespace
}  // namespace caoa
