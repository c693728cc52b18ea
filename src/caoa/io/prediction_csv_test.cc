#include "caoa/io/prediction_csv.h"

#include <gtest/gtest.h>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

TEST(PredictionCsv, RoundTripKeepsLeadingZeros) {
  ScopedTempDir dir;
  PredictionRow row;
  row.catid_cad = "02747177";
  row.id_cad = "85d8a1ad55fa646878725384d6baf445";
  row.pose = Pose9::FromWxyz(Eigen::Vector3d(1, -2, 0.5), {0.5, 0.5, 0.5, 0.5},
                             Eigen::Vector3d(0.3, 0.4, 0.5));
  WritePredictionCsv(dir.File("scene0000_00.csv"), {row, row});
  const auto rows = ReadPredictionCsv(dir.File("scene0000_00.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].catid_cad, "02747177");
  EXPECT_TRUE(rows[1].pose.translation.isApprox(row.pose.translation));
  EXPECT_TRUE(rows[1].pose.scale.isApprox(row.pose.scale));
  const auto folder = ReadPredictionFolder(dir.path());
  ASSERT_EQ(folder.count("scene0000_00"), 1u);
}

TEST(PredictionCsv, FirstRowIsAlwaysTheHeader) {
  ScopedTempDir dir;
  const std::string data = "03001627,abc,0,0,0,1,0,0,0,1,1,1\n";
  WriteTestFile(dir.File("a.csv"), data + data);
  EXPECT_EQ(ReadPredictionCsv(dir.File("a.csv")).size(), 1u);  // As the public evaluator.
}

TEST(PredictionCsv, MalformedRows) {
  ScopedTempDir dir;
  const std::string header = "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz\n";
  WriteTestFile(dir.File("cols.csv"), header + "03001627,abc,0,0,0,1,0,0,0,1,1\n");
  EXPECT_THROW(ReadPredictionCsv(dir.File("cols.csv")), InputError);
  WriteTestFile(dir.File("nan.csv"), header + "03001627,abc,nan,0,0,1,0,0,0,1,1,1\n");
  EXPECT_THROW(ReadPredictionCsv(dir.File("nan.csv")), InputError);
  WriteTestFile(dir.File("q.csv"), header + "03001627,abc,0,0,0,0,0,0,0,1,1,1\n");
  EXPECT_THROW(ReadPredictionCsv(dir.File("q.csv")), InputError);
  WriteTestFile(dir.File("s.csv"), header + "03001627,abc,0,0,0,1,0,0,0,1,-1,1\n");
  EXPECT_THROW(ReadPredictionCsv(dir.File("s.csv")), InputError);
}

}  // namespace
}  // namespace caoa
