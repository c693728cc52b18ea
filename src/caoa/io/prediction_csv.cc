#include "caoa/io/prediction_csv.h"

#include <cmath>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/string.h"

namespace caoa {

std::vector<PredictionRow> ReadPredictionCsv(const std::string& path) {
  const std::string text = ReadFileToString(path, 64 << 20);
  CAOA_CHECK_INPUT(!Trim(text).empty(), path,
                   "empty file (expected at least the header row catid_cad,id_cad,tx,...)");
  std::vector<PredictionRow> rows;
  const std::vector<std::string> lines = Split(text, '\n');
  bool first = true;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string line = Trim(lines[i]);
    if (line.empty()) continue;
    std::vector<std::string> fields = Split(line, ',');
    for (std::string& f : fields) f = Trim(f);
    if (first) {
      first = false;
      if (fields.size() == 12 && ParseDouble(fields[2]).has_value()) {
        LOG(WARNING) << path << ": first row looks like data; it is skipped as a header, as the "
                     << "public Scan2CAD evaluator does";
      }
      continue;
    }
    CAOA_CHECK_INPUT(rows.size() < kMaxPredictionRows, path,
                     "line " << i + 1 << ": more than " << kMaxPredictionRows << " rows");
    CAOA_CHECK_INPUT(fields.size() == 12, path,
                     "line " << i + 1 << ": expected 12 columns, got " << fields.size());
    double values[10];
    for (int k = 0; k < 10; ++k) {
      const auto value = ParseDouble(fields[k + 2]);
      CAOA_CHECK_INPUT(value && std::isfinite(*value), path,
                       "line " << i + 1 << ": column " << k + 3 << " is not a finite number: '"
                               << fields[k + 2] << "'");
      values[k] = *value;
    }
    PredictionRow row;
    row.catid_cad = fields[0];
    row.id_cad = fields[1];
    row.raw_wxyz = Eigen::Vector4d(values[3], values[4], values[5], values[6]);
    CAOA_CHECK_INPUT(row.raw_wxyz.norm() > 1e-12, path, "line " << i + 1 << ": zero quaternion");
    CAOA_CHECK_INPUT(std::isfinite(row.raw_wxyz.norm()), path,
                     "line " << i + 1 << ": quaternion too large (its norm overflows)");
    const Eigen::Vector3d scale(values[7], values[8], values[9]);
    CAOA_CHECK_INPUT((scale.array() > 0).all(), path,
                     "line " << i + 1 << ": scale must be positive");
    row.pose = Pose9::FromWxyz(Eigen::Vector3d(values[0], values[1], values[2]),
                               {values[3], values[4], values[5], values[6]}, scale);
    rows.push_back(std::move(row));
  }
  return rows;
}

void WritePredictionCsv(const std::string& path, const std::vector<PredictionRow>& rows) {
  std::string out = "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz\n";
  char buffer[512];
  for (const PredictionRow& row : rows) {
    const Pose9& p = row.pose;
    const auto q = p.RotationWxyz();
    std::snprintf(buffer, sizeof(buffer),
                  ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p.translation.x(),
                  p.translation.y(), p.translation.z(), q[0], q[1], q[2], q[3], p.scale.x(),
                  p.scale.y(), p.scale.z());
    out += row.catid_cad + "," + row.id_cad + buffer;
  }
  WriteFileAtomic(path, out);
}

std::map<std::string, std::vector<PredictionRow>> ReadPredictionFolder(const std::string& dir) {
  std::map<std::string, std::vector<PredictionRow>> predictions;
  for (const std::string& file : ListFiles(dir, ".csv")) {
    predictions[Stem(file)] = ReadPredictionCsv(file);
  }
  return predictions;
}

}  // namespace caoa
