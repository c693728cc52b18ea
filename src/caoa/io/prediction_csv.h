// Scan2CAD benchmark prediction files: `<scan_id>.csv`, one row per predicted alignment with
// columns catid_cad, id_cad, tx, ty, tz, qw, qx, qy, qz, sx, sy, sz, in the raw ScanNet scan frame
// and with the benchmark's `-center` convention (see BenchmarkPoseFromScanFromCad).
//
// How the public evaluator (Scan2CAD Routines/Script/EvaluateBenchmark.py) reads them, and so how
// ReadPredictionRows does: every row of Python's csv.reader (CSVHelper.read, skip_header=False),
// none skipped, fields not stripped (' 123' is not '123'); a row's numbers are parsed only once its
// "catid_id" key is found among the scan's cad_appearances. A header line is therefore harmless
// only because its key `catid_cad_id_cad` matches no model; the first data row of a file without a
// header counts. What each row means is decided by the evaluator (eval/scan2cad_benchmark.h).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "caoa/geometry/pose.h"

namespace caoa {

struct PredictionRow {
  std::string catid_cad;  // Fields 1 and 2 exactly as read (not stripped).
  std::string id_cad;
  // Rows read from a file: translation and scale as written (a scale may be zero, negative or
  // NaN; the benchmark formula scores it as it is); the rotation normalised, all four
  // coefficients zero for a zero quaternion, NaN when a component is not finite. Rows made in
  // code keep Pose9's unit rotation.
  Pose9 pose;
  Eigen::Vector4d raw_wxyz = Eigen::Vector4d(1, 0, 0, 0);  // As written in the file.
  // Where the row was read (empty and 0 for rows made in code).
  std::string path;
  int line = 0;  // 1-based line where the row starts.
  int num_fields = 12;
  // The first row of its file with no number where the numbers go ("catid_cad,id_cad,tx,...", as
  // WritePredictionCsv writes): a header line. Not counted as a prediction.
  bool header = false;
  // Why the row cannot be scored: fewer than 12 fields, or a number field that Python's float()
  // refuses. Empty when it can. The public script stops on such a row once its key is allowed;
  // with an unknown key (a header) it is skipped before any number is read.
  std::string error;
};

// What the public script tolerates in a row it scores, and how (caoa scores it the same way,
// except the quaternion, which it normalises).
enum class PredictionRowIssue {
  kExtraFields,        // More than 12 fields: the rest are ignored.
  kNonFinite,          // A NaN or infinite number: a miss.
  kScaleNotPositive,   // A zero or negative scale: the formula as it is, usually a miss.
  kZeroQuaternion,     // |<q_gt, q>| = 0: 180 degrees.
  kNonUnitQuaternion,  // | |q| - 1 | > kUnitQuaternionTolerance: the public script does not
                       // normalise (and says 0 degrees where |dot| > 1); caoa normalises.
};
constexpr double kUnitQuaternionTolerance = 1e-6;
std::vector<PredictionRowIssue> FindPredictionRowIssues(const PredictionRow& row);
// One line about `issue` in `row` and how it is scored.
std::string DescribePredictionRowIssue(const PredictionRow& row, PredictionRowIssue issue);

// Throws InputError(row.path, "line N: ...") when `row` cannot be scored (row.error) and, with
// `strict`, when it has any issue.
void CheckPredictionRowScorable(const PredictionRow& row, bool strict);

// Python's float() on one field: surrounding ASCII whitespace, a sign, digits with single
// underscores between them, an optional fraction and exponent, or inf / infinity / nan in any
// case. Out-of-range values become +-inf or 0 as in Python. std::nullopt for anything else
// (hex floats, "1e", "", "nan(1)").
std::optional<double> ParsePythonFloat(const std::string& text);

// Limits: a file of at most 64 MiB, kMaxPredictionRows rows (a Scan2CAD scan has < 100 objects),
// fields of at most kMaxCsvFieldChars characters (Python's csv.field_size_limit(), beyond which
// the public script stops too).
constexpr size_t kMaxPredictionRows = 1'000'000;
constexpr size_t kMaxCsvFieldChars = 131072;

// Every row of `path` as Python's csv.reader (excel dialect) returns it: fields split on commas,
// quoted fields ("a,b", "" for a quote inside, may span lines), LF, CRLF or CR line ends. Blank
// lines (and lines of spaces only) are left out (the public script stops on an empty row). The
// numbers are parsed as Python's float(); rows that cannot be scored carry `error`. Throws
// InputError only for the limits above.
std::vector<PredictionRow> ReadPredictionRows(const std::string& path);

// A file this project wrote, read strictly: the rows of ReadPredictionRows without the header,
// each checked as `caoa eval --strict` checks a row it scores (CheckPredictionRowScorable with
// strict), with ids free of surrounding spaces; a file without any row, not even a header, is
// refused. Throws InputError naming the file and line.
std::vector<PredictionRow> ReadPredictionCsv(const std::string& path);
// Writes the header row catid_cad,id_cad,tx,...,sz, then one row per prediction (%.9g; fields
// quoted as Python's csv module quotes them when they hold a comma, quote or line break).
void WritePredictionCsv(const std::string& path, const std::vector<PredictionRow>& rows);
// Every `<scan>.csv` in a folder, keyed by scan id, read with ReadPredictionRows (header rows
// included, so that the evaluator treats every row as the public script does).
std::map<std::string, std::vector<PredictionRow>> ReadPredictionFolder(const std::string& dir);

}  // namespace caoa
