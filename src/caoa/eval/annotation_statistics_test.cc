// Statistics of the 1,505 real S2C-Completion files (docs/simulated-world.md compares the
// simulated worlds with them): the flat models are counted as they are and reported separately.
#include "caoa/eval/annotation_statistics.h"

#include <gtest/gtest.h>

#include "caoa/testing/testing.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(AnnotationStatistics, FlatScalesAreFoundByTheirRatio) {
  EXPECT_FALSE(IsFlatScale(Eigen::Vector3d(1, 1, 1)));
  EXPECT_FALSE(IsFlatScale(Eigen::Vector3d(1, 0.016, 1)));  // The thinnest real model kept.
  EXPECT_TRUE(IsFlatScale(Eigen::Vector3d(1.1, 1.1, 1.6e-11)));
  EXPECT_TRUE(IsFlatScale(Eigen::Vector3d(-2e-13, 0.7, 0.8)));  // A reflection's sign.
  EXPECT_TRUE(IsFlatScale(Eigen::Vector3d(0.5, 0, 0.5)));
}

TEST(AnnotationStatistics, RealFilesCountFlatModelsAsTheyAreAndReportThem) {
  CAOA_REQUIRE_REAL_DATA();
  const std::vector<ScanAnnotation> scans =
      ReadS2cFolder(JoinPaths(RealDataDir(), "s2c_completion/per_scene"));
  ASSERT_EQ(scans.size(), 1505u);
  const AnnotationStatistics stats = ComputeAnnotationStatistics(scans);
  EXPECT_EQ(stats.num_models, 14218);
  EXPECT_EQ(stats.num_flat_models, 74);
  EXPECT_EQ(stats.num_scans_with_flat_models, 58);
  // Counted as they are: the class counts of shared/data/real/README.md, flat displays included.
  EXPECT_EQ(stats.per_class.at(BenchmarkClass::kDisplay).count, 770);
  EXPECT_EQ(stats.per_class.at(BenchmarkClass::kChair).count, 4672);
  for (const auto& [c, class_stats] : stats.per_class) {
    EXPECT_TRUE(class_stats.median_extent_m.allFinite());
    EXPECT_GT(class_stats.median_extent_m.minCoeff(), 0.0) << BenchmarkClassName(c);
  }
  const std::vector<std::string> names = FlatModelNames(scans);
  ASSERT_EQ(names.size(), 74u);
  EXPECT_EQ(names.front(), "scene0006_01 model 3 (03211117_28b6e44e37586fd797e8123bbbc761d8)");
  const std::string table = FormatStatisticsComparison(stats, &stats);
  EXPECT_NE(table.find("| 74 in 58 scans | 74 in 58 scans |"), std::string::npos) << table;
}

}  // namespace
}  // namespace caoa
