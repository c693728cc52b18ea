#include "caoa/io/instance_masks.h"

#include <gtest/gtest.h>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

TEST(InstanceMasks, RoundTrip) {
  ScopedTempDir dir;
  std::vector<PredictedInstance> instances(2);
  instances[0] = {"pred_mask/scene0000_00_000.txt", 5, 0.9, {0, 2}};
  instances[1] = {"pred_mask/scene0000_00_001.txt", 7, 0.25, {3}};
  WriteInstancePredictions(dir.File("scene0000_00.txt"), instances, 5);
  const auto back = ReadInstancePredictions(dir.File("scene0000_00.txt"), 5);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].vertices, (std::vector<int>{0, 2}));
  EXPECT_EQ(back[1].label_id, 7);
  EXPECT_DOUBLE_EQ(back[1].confidence, 0.25);
}

TEST(InstanceMasks, WrongLineCountNamesTheMaskFile) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("m.txt"), "0\n1\n1\n");
  WriteTestFile(dir.File("list.txt"), "m.txt 3 0.5\n");
  try {
    ReadInstancePredictions(dir.File("list.txt"), 4);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), dir.File("m.txt"));
    EXPECT_NE(error.reason().find("3 lines"), std::string::npos);
  }
  EXPECT_THROW(ReadInstanceMask(dir.File("m.txt"), 2), InputError);
  EXPECT_EQ(ReadInstanceMask(dir.File("m.txt"), 3), (std::vector<int>{1, 2}));
}

TEST(InstanceMasks, MalformedLists) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("m.txt"), "0\n2\n");
  EXPECT_THROW(ReadInstanceMask(dir.File("m.txt"), 2), InputError);
  WriteTestFile(dir.File("list1.txt"), "missing.txt 3 0.5\n");
  EXPECT_THROW(ReadInstancePredictions(dir.File("list1.txt"), 2), InputError);
  WriteTestFile(dir.File("list2.txt"), "m.txt three 0.5\n");
  EXPECT_THROW(ReadInstancePredictions(dir.File("list2.txt"), 2), InputError);
  WriteTestFile(dir.File("list3.txt"), "m.txt 3\n");
  EXPECT_THROW(ReadInstancePredictions(dir.File("list3.txt"), 2), InputError);
  WriteTestFile(dir.File("list4.txt"), "m.txt 3 nan\n");
  EXPECT_THROW(ReadInstancePredictions(dir.File("list4.txt"), 2), InputError);
}

}  // namespace
}  // namespace caoa
