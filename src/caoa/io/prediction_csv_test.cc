#include "caoa/io/prediction_csv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

const std::string kHeader = "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz\n";

std::vector<PredictionRow> RowsOf(const std::string& text) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("scene.csv"), text);
  return ReadPredictionRows(dir.File("scene.csv"));
}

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
  EXPECT_EQ(rows[0].line, 2);
  EXPECT_TRUE(rows[1].pose.translation.isApprox(row.pose.translation));
  EXPECT_TRUE(rows[1].pose.scale.isApprox(row.pose.scale));
  const auto folder = ReadPredictionFolder(dir.path());
  ASSERT_EQ(folder.count("scene0000_00"), 1u);
  // The folder reader keeps the header row (the evaluator skips it as an unknown key).
  ASSERT_EQ(folder.at("scene0000_00").size(), 3u);
  EXPECT_TRUE(folder.at("scene0000_00")[0].header);
  EXPECT_FALSE(folder.at("scene0000_00")[0].error.empty());
  EXPECT_FALSE(folder.at("scene0000_00")[1].header);
}

TEST(PredictionCsv, NoRowIsSkipped) {
  // As Python's csv.reader in the public script: the first row of a file without a header is data.
  const std::string data = "03001627,abc,0,0,0,1,0,0,0,1,1,1\n";
  const auto rows = RowsOf(data + data);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].header);
  EXPECT_TRUE(rows[0].error.empty());
  EXPECT_EQ(rows[0].line, 1);
  ScopedTempDir dir;
  WriteTestFile(dir.File("a.csv"), data + data);
  EXPECT_EQ(ReadPredictionCsv(dir.File("a.csv")).size(), 2u);
  // Any first row without numbers is a header, whatever its words.
  EXPECT_TRUE(RowsOf("scanId,objectCategory,alignedModelId,tx\n" + data)[0].header);
  EXPECT_TRUE(RowsOf("header\n" + data)[0].header);
  // A first row with numbers is data, even a broken one.
  const auto broken = RowsOf("03001627,abc,1,2\n");
  EXPECT_FALSE(broken[0].header);
  EXPECT_NE(broken[0].error.find("expected 12 columns, got 4"), std::string::npos);
}

TEST(PredictionCsv, QuotedFieldsAsPythonsCsvModule) {
  // As pandas or a spreadsheet write them.
  const auto rows = RowsOf(
      "\"catid_cad\",\"id_cad\",\"tx\",\"ty\",\"tz\",\"qw\",\"qx\",\"qy\",\"qz\",\"sx\",\"sy\","
      "\"sz\"\n"
      "\"02747177\",\"93d5f21e94ac5fb68a606c63493ddb7c\",\"1.5\",\"-2\",\"0.25\",\"1\",\"0\",\"0\","
      "\"0\",\"0.5\",\"0.5\",\"0.5\"\n"
      "03001627,\"with, comma\",1,2,3,1,0,0,0,1,1,1\n"
      "03001627,\"say \"\"hi\"\"\",1,2,3,1,0,0,0,1,1,1\n"
      "03001627,\"two\nlines\",1,2,3,1,0,0,0,1,1,1\n"
      "03001627,\"ab\"c,1,2,3,1,0,0,0,1,1,1\n"
      "03001627,a\"b,1,2,3,1,0,0,0,1,1,1\n"
      "03001627, \"x\",1,2,3,1,0,0,0,1,1,1\n");
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_TRUE(rows[0].header);
  EXPECT_EQ(rows[1].catid_cad, "02747177");
  EXPECT_EQ(rows[1].id_cad, "93d5f21e94ac5fb68a606c63493ddb7c");
  EXPECT_TRUE(rows[1].error.empty()) << rows[1].error;
  EXPECT_DOUBLE_EQ(rows[1].pose.translation.x(), 1.5);
  EXPECT_DOUBLE_EQ(rows[1].pose.scale.z(), 0.5);
  EXPECT_EQ(rows[2].id_cad, "with, comma");
  EXPECT_EQ(rows[2].num_fields, 12);
  EXPECT_EQ(rows[3].id_cad, "say \"hi\"");
  EXPECT_EQ(rows[4].id_cad, "two\nlines");
  EXPECT_EQ(rows[4].line, 5);
  EXPECT_EQ(rows[5].line, 7);           // After the two-line row.
  EXPECT_EQ(rows[5].id_cad, "abc");     // Text after a closing quote is kept (strict=False).
  EXPECT_EQ(rows[6].id_cad, "a\"b");    // A quote inside an unquoted field is a character.
  EXPECT_EQ(rows[7].id_cad, " \"x\"");  // No skipinitialspace: a space first, then it is text.
  // A file of quoted fields only is read, not refused.
  ScopedTempDir dir;
  WriteTestFile(
      dir.File("q.csv"),
      "\"03001627\",\"abc\",\"0\",\"0\",\"0\",\"1\",\"0\",\"0\",\"0\",\"1\",\"1\",\"1\"\n");
  EXPECT_EQ(ReadPredictionCsv(dir.File("q.csv")).size(), 1u);
}

TEST(PredictionCsv, LineEndsBlankLinesAndEndOfFile) {
  const std::string data = "03001627,abc,0,0,0,1,0,0,0,1,1,1";
  const auto rows = RowsOf(kHeader + "\r\n" + data + "\r\n\r\n   \n" + data + "\r" + data);
  ASSERT_EQ(rows.size(), 4u);  // Blank lines and lines of spaces are left out.
  EXPECT_EQ(rows[1].line, 3);
  EXPECT_EQ(rows[2].line, 6);
  EXPECT_EQ(rows[3].line, 7);              // A lone CR ends a line too (universal newlines).
  EXPECT_EQ(rows[3].pose.scale.z(), 1.0);  // No trailing newline: the last field is complete.
  for (const PredictionRow& row : rows) EXPECT_EQ(row.num_fields, 12);
  // End of file inside a quoted field: the field is kept as it is.
  const auto open = RowsOf("03001627,\"abc");
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].id_cad, "abc");
  EXPECT_TRUE(RowsOf("").empty());
  EXPECT_TRUE(RowsOf("\n\n  \n").empty());
}

TEST(PredictionCsv, FieldsAreNotStripped) {
  const auto rows = RowsOf("03001627, abc ,1 , 2,3,1,0,0,0,1,1,1\n");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].id_cad, " abc ");  // Matches no CAD, as in the public script.
  EXPECT_TRUE(rows[0].error.empty());  // Numbers may have spaces (Python's float()).
  EXPECT_EQ(rows[0].pose.translation, Eigen::Vector3d(1, 2, 3));
  ScopedTempDir dir;
  WriteTestFile(dir.File("a.csv"), "03001627,abc ,1,2,3,1,0,0,0,1,1,1\n");
  EXPECT_THROW(ReadPredictionCsv(dir.File("a.csv")), InputError);
}

TEST(PredictionCsv, NumbersAsPythonsFloat) {
  EXPECT_EQ(ParsePythonFloat("1.5"), 1.5);
  EXPECT_EQ(ParsePythonFloat("  -2.5e-1\t"), -0.25);
  EXPECT_EQ(ParsePythonFloat("+.5"), 0.5);
  EXPECT_EQ(ParsePythonFloat("5."), 5.0);
  EXPECT_EQ(ParsePythonFloat("1_000.000_1"), 1000.0001);
  EXPECT_EQ(ParsePythonFloat("1E1_0"), 1e10);
  EXPECT_EQ(ParsePythonFloat("1e400"), std::numeric_limits<double>::infinity());
  EXPECT_EQ(ParsePythonFloat("-1e400"), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(ParsePythonFloat("1e-400"), 0.0);
  EXPECT_EQ(ParsePythonFloat("-Infinity"), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(ParsePythonFloat("iNf"), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(*ParsePythonFloat("NaN")));
  EXPECT_TRUE(std::isnan(*ParsePythonFloat("-nan")));
  for (const char* bad : {"", " ", "two", "0x10", "0x1p3", "1e", "1e+", ".", "-", "1_", "_1",
                          "1__0", "1._5", "nan(1)", "infinit", "1.5.", "1,5", "1 5", "--1"}) {
    EXPECT_FALSE(ParsePythonFloat(bad).has_value()) << "'" << bad << "'";
  }
}

TEST(PredictionCsv, RowsThePublicScriptToleratesAreReadWithTheirIssues) {
  const auto rows = RowsOf(kHeader +
                           "03001627,a,nan,0,0,1,0,0,0,1,1,1\n"                  // 1
                           "03001627,a,0,0,0,1,0,0,0,0,1,1\n"                    // 2
                           "03001627,a,0,0,0,1,0,0,0,1,-1,1\n"                   // 3
                           "03001627,a,0,0,0,0,0,0,0,1,1,1\n"                    // 4
                           "03001627,a,0,0,0,2,0,0,0,1,1,1\n"                    // 5
                           "03001627,a,0,0,0,1,0,0,0,1,1,1,0.9\n"                // 6
                           "03001627,a,0,0,0,1e200,1e200,0,0,1,1,1\n"            // 7
                           "03001627,a,0,0,0,inf,0,0,0,1,1,1\n"                  // 8
                           "03001627,a,0,0,0,0.7071068,0,0.7071068,0,1,1,1\n");  // 9
  ASSERT_EQ(rows.size(), 10u);
  using I = PredictionRowIssue;
  const std::vector<std::vector<I>> expected = {
      {I::kNonFinite},         {I::kScaleNotPositive},  {I::kScaleNotPositive},
      {I::kZeroQuaternion},    {I::kNonUnitQuaternion}, {I::kExtraFields},
      {I::kNonUnitQuaternion}, {I::kNonFinite},         {}};
  for (size_t i = 0; i < expected.size(); ++i) {
    const PredictionRow& row = rows[i + 1];
    EXPECT_TRUE(row.error.empty()) << i << ": " << row.error;
    EXPECT_EQ(FindPredictionRowIssues(row), expected[i]) << "row " << i + 1;
    for (I issue : FindPredictionRowIssues(row)) {
      EXPECT_FALSE(DescribePredictionRowIssue(row, issue).empty());
    }
    EXPECT_NO_THROW(CheckPredictionRowScorable(row, /*strict=*/false));
    if (expected[i].empty()) {
      EXPECT_NO_THROW(CheckPredictionRowScorable(row, /*strict=*/true));
    } else {
      EXPECT_THROW(CheckPredictionRowScorable(row, /*strict=*/true), InputError);
    }
  }
  // Raw values kept: the scale as written, the rotation normalised or marked.
  EXPECT_EQ(rows[3].pose.scale.y(), -1.0);
  EXPECT_EQ(rows[4].pose.rotation.coeffs(), Eigen::Vector4d::Zero());
  EXPECT_NEAR(rows[5].pose.rotation.w(), 1.0, 1e-15);
  EXPECT_EQ(rows[5].raw_wxyz[0], 2.0);
  EXPECT_NEAR(rows[7].pose.rotation.w(), M_SQRT1_2, 1e-15);  // No overflow.
  EXPECT_TRUE(std::isnan(rows[8].pose.rotation.w()));
}

TEST(PredictionCsv, RowsThatCannotBeScored) {
  const auto rows = RowsOf(kHeader +
                           "03001627,abc,1,two,3,1,0,0,0,1,1,1\n"
                           "03001627,abc,1,2,3,1,0,0,0,1,1\n"
                           "03001627;abc;1;2;3;1;0;0;0;1;1;1\n"
                           "03001627,abc,0x1p3,2,3,1,0,0,0,1,1,1\n");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NE(rows[1].error.find("column 4 (ty) is not a number: 'two'"), std::string::npos)
      << rows[1].error;
  EXPECT_NE(rows[2].error.find("expected 12 columns, got 11"), std::string::npos);
  EXPECT_EQ(rows[3].num_fields, 1);
  EXPECT_FALSE(rows[3].error.empty());
  EXPECT_FALSE(rows[4].error.empty());  // Python's float() refuses hex.
  for (size_t i = 1; i < rows.size(); ++i) {
    try {
      CheckPredictionRowScorable(rows[i], /*strict=*/false);
      ADD_FAILURE() << "row " << i << " accepted";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find("scene.csv: line " + std::to_string(i + 1)),
                std::string::npos)
          << error.what();
    }
  }
}

TEST(PredictionCsv, StrictReaderRefusesWhatItDoesNotWrite) {
  ScopedTempDir dir;
  for (const std::string& bad :
       {std::string(""), std::string("\n \n"), kHeader + "03001627,abc,nan,0,0,1,0,0,0,1,1,1\n",
        kHeader + "03001627,abc,0,0,0,0,0,0,0,1,1,1\n",
        kHeader + "03001627,abc,0,0,0,1,0,0,0,1,-1,1\n",
        kHeader + "03001627,abc,0,0,0,1,0,0,0,1,1,1,1\n",
        kHeader + "03001627,abc,1,2,3,1,0,0,0,1,1\n"}) {
    WriteTestFile(dir.File("bad.csv"), bad);
    EXPECT_THROW(ReadPredictionCsv(dir.File("bad.csv")), InputError) << bad;
  }
  WriteTestFile(dir.File("header_only.csv"), kHeader);
  EXPECT_TRUE(ReadPredictionCsv(dir.File("header_only.csv")).empty());
}

TEST(PredictionCsv, WriterQuotesFieldsThatNeedIt) {
  ScopedTempDir dir;
  PredictionRow row;
  row.catid_cad = "03001627";
  row.id_cad = "a,\"b\"";
  WritePredictionCsv(dir.File("w.csv"), {row});
  const auto rows = ReadPredictionCsv(dir.File("w.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].id_cad, "a,\"b\"");
}

TEST(PredictionCsv, FieldLongerThanPythonsLimit) {
  ScopedTempDir dir;
  WriteTestFile(dir.File("long.csv"), "03001627," + std::string(kMaxCsvFieldChars, 'a') + ",1\n");
  EXPECT_EQ(ReadPredictionRows(dir.File("long.csv")).size(), 1u);
  WriteTestFile(dir.File("long.csv"),
                "03001627," + std::string(kMaxCsvFieldChars + 1, 'a') + ",1\n");
  EXPECT_THROW(ReadPredictionRows(dir.File("long.csv")), InputError);
}

}  // namespace
}  // namespace caoa
