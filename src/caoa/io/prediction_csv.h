// Scan2CAD benchmark prediction files: `<scan_id>.csv`, one row per predicted alignment with
// columns catid_cad, id_cad, tx, ty, tz, qw, qx, qy, qz, sx, sy, sz, in the raw ScanNet scan frame
// and with the benchmark's `-center` convention (see BenchmarkPoseFromScanFromCad).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "caoa/geometry/pose.h"

namespace caoa {

struct PredictionRow {
  std::string catid_cad;
  std::string id_cad;
  Pose9 pose;  // Quaternion kept as read (normalised on use by the evaluator).
  Eigen::Vector4d raw_wxyz = Eigen::Vector4d(1, 0, 0, 0);  // As written in the file.
};

// The public evaluator always skips the first row as a header; so does this reader (a warning is
// logged when that row looks like data). Malformed rows (wrong column count, unparsable or
// non-finite numbers, a zero quaternion, a non-positive scale) throw InputError.
// Limits: a file of at most 64 MiB and kMaxPredictionRows rows (a Scan2CAD scan has < 100
// objects); a file without even the header row is refused as empty.
constexpr size_t kMaxPredictionRows = 1'000'000;
std::vector<PredictionRow> ReadPredictionCsv(const std::string& path);
void WritePredictionCsv(const std::string& path, const std::vector<PredictionRow>& rows);
// Every `<scan>.csv` in a folder, keyed by scan id.
std::map<std::string, std::vector<PredictionRow>> ReadPredictionFolder(const std::string& dir);

}  // namespace caoa
