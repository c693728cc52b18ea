// Randomized cross-check of `EvaluateBenchmark` against an independent, straightforward
// re-implementation of the public script's loop (Scan2CAD Routines/Script/EvaluateBenchmark.py)
// written here: many scans of perturbed ground truth (noise near each threshold, flips about up,
// swapped models of a category, dropped, duplicated and shuffled rows, rows the public script
// tolerates), written as CSV text with and without a header, with quoted fields, CRLF and blank
// lines, read back by ReadPredictionFolder and scored by both. Equal per scan and per class.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

using Fields = std::vector<std::string>;  // One row as Python's csv.reader returns it.
using Counts = std::map<std::string, std::pair<int, int>>;  // name -> (n_good, n_total).

// ---- The public script, re-implemented on plain Eigen matrices (SE3.py and the loop) ----------

Eigen::Matrix4d ComposeMat4(const Eigen::Vector3d& t, const Eigen::Vector4d& q_wxyz,
                            const Eigen::Vector3d& s, const Eigen::Vector3d& center) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity(), R = T, S = T, C = T;
  T.block<3, 1>(0, 3) = t;
  R.block<3, 3>(0, 0) = Eigen::Quaterniond(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3])
                            .normalized()
                            .toRotationMatrix();
  S.block<3, 3>(0, 0) = s.asDiagonal();
  C.block<3, 1>(0, 3) = center;
  return T * R * S * C;
}

struct Trs {
  Eigen::Vector3d t;
  Eigen::Vector4d q;  // w, x, y, z.
  Eigen::Vector3d s;
};

Trs DecomposeMat4(const Eigen::Matrix4d& M) {
  Eigen::Matrix3d R = M.block<3, 3>(0, 0);
  const Eigen::Vector3d s(R.col(0).norm(), R.col(1).norm(), R.col(2).norm());
  for (int k = 0; k < 3; ++k) R.col(k) /= s[k];
  const Eigen::Quaterniond q(R);
  return {M.block<3, 1>(0, 3), Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()), s};
}

Trs TrsOf(const Pose9& pose) {
  const auto q = pose.RotationWxyz();
  return {pose.translation, Eigen::Vector4d(q[0], q[1], q[2], q[3]), pose.scale};
}

// calc_rotation_diff: no normalisation; np.arccos raises for |dot| > 1 and the script returns 0.
double CalcRotationDiff(const Eigen::Vector4d& q, const Eigen::Vector4d& q00) {
  const double dot = std::abs(q00.dot(q));
  if (dot > 1.0) return 0.0;
  return 2.0 * std::acos(dot) * 180.0 / M_PI;  // NaN stays NaN.
}

Eigen::Vector4d TimesRotY(const Eigen::Vector4d& q, double angle) {
  const Eigen::Quaterniond product =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]) *
      Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()));
  return Eigen::Vector4d(product.w(), product.x(), product.y(), product.z());
}

std::string CatName(const std::string& catid) {
  static const std::map<std::string, std::string> top = {
      {"03211117", "display"},  {"04379243", "table"},    {"02808440", "bathtub"},
      {"02747177", "trashbin"}, {"04256520", "sofa"},     {"03001627", "chair"},
      {"02933112", "cabinet"},  {"02871439", "bookshelf"}};
  const auto it = top.find(catid);
  return it == top.end() ? "other" : it->second;
}

struct ReferenceResult {
  Counts per_scan, per_class;
};

ReferenceResult PublicScript(const std::vector<ScanAnnotation>& annotations,
                             const CadAppearances& appearances,
                             const std::map<std::string, std::vector<Fields>>& predictions) {
  ReferenceResult result;
  std::map<std::pair<std::string, std::string>, std::vector<const AlignedModel*>> groundtruth;
  std::map<std::pair<std::string, std::string>, Symmetry> cad2info;
  std::map<std::string, const ScanAnnotation*> testscenes_gt;
  for (const ScanAnnotation& r : annotations) {
    if (!predictions.count(r.id_scan)) continue;
    testscenes_gt[r.id_scan] = &r;
    for (const AlignedModel& model : r.aligned_models) {
      groundtruth[{r.id_scan, model.catid_cad}].push_back(&model);
      cad2info[{model.catid_cad, model.id_cad}] = model.sym;
      ++result.per_class[CatName(model.catid_cad)].second;
      ++result.per_scan[r.id_scan].second;
    }
  }
  for (const auto& [id_scan, alignments] : predictions) {
    if (!testscenes_gt.count(id_scan)) continue;
    const ScanAnnotation& scan = *testscenes_gt.at(id_scan);
    std::map<std::string, int> appearance_counter;
    for (const Fields& alignment : alignments) {
      const std::string catid_cad = alignment[0], id_cad = alignment[1];
      const std::string cadkey = catid_cad + "_" + id_cad;
      const auto& allowed_map = appearances.at(id_scan);
      const int allowed = allowed_map.count(cadkey) ? allowed_map.at(cadkey) : 0;
      if (appearance_counter[cadkey] >= allowed) continue;
      ++appearance_counter[cadkey];
      const Symmetry sym = cad2info.at({catid_cad, id_cad});
      auto number = [&](int i) { return std::strtod(alignment.at(i).c_str(), nullptr); };
      const Eigen::Vector3d t(number(2), number(3), number(4));
      const Eigen::Vector4d q(number(5), number(6), number(7), number(8));
      const Eigen::Vector3d s(number(9), number(10), number(11));
      auto& models = groundtruth[{id_scan, catid_cad}];
      for (size_t idx = 0; idx < models.size(); ++idx) {
        const AlignedModel& model_gt = *models[idx];
        const Trs scan_trs = TrsOf(scan.world_from_scan);
        const Trs cad_trs = TrsOf(model_gt.world_from_cad);
        const Eigen::Matrix4d Mscan =
            ComposeMat4(scan_trs.t, scan_trs.q, scan_trs.s, Eigen::Vector3d::Zero());
        const Eigen::Matrix4d Mcad = ComposeMat4(cad_trs.t, cad_trs.q, cad_trs.s, -model_gt.center);
        const Trs gt = DecomposeMat4(Mscan.inverse() * Mcad);
        const double error_translation = (t - gt.t).norm();
        const double error_scale = 100.0 * std::abs(s.cwiseQuotient(gt.s).mean() - 1.0);
        const int m = sym == Symmetry::kRotate2     ? 2
                      : sym == Symmetry::kRotate4   ? 4
                      : sym == Symmetry::kRotateInf ? 36
                                                    : 1;
        double error_rotation = std::numeric_limits<double>::infinity();
        for (int i = 0; i < m; ++i) {
          const double e = CalcRotationDiff(q, TimesRotY(gt.q, (i * 2.0 / m) * M_PI));
          error_rotation =
              std::isnan(e) || std::isnan(error_rotation) ? NAN : std::min(error_rotation, e);
        }
        const bool is_valid = error_translation <= 0.2 && error_rotation <= 20 && error_scale <= 20;
        if (is_valid) {
          ++result.per_scan[id_scan].first;
          ++result.per_class[CatName(catid_cad)].first;
          models.erase(models.begin() + idx);
          break;
        }
      }
    }
  }
  return result;
}

// ---- Random scans and their prediction files ---------------------------------------------------

struct CadChoice {
  std::string catid;
  std::string id;
  Symmetry sym;
};

const std::vector<CadChoice>& CadPool() {
  // Shared across scans: the last evaluated scan's label counts (the script's cad2info), and
  // the models of one synset can stand in for each other.
  static const std::vector<CadChoice> pool = {
      {"03001627", "chair_a", Symmetry::kNone},      {"03001627", "chair_b", Symmetry::kNone},
      {"03001627", "chair_c", Symmetry::kRotate4},   {"04379243", "table_a", Symmetry::kRotate2},
      {"04379243", "table_b", Symmetry::kRotate4},   {"04379243", "table_c", Symmetry::kNone},
      {"02747177", "bin_a", Symmetry::kRotateInf},   {"04256520", "sofa_a", Symmetry::kNone},
      {"02933112", "cabinet_a", Symmetry::kNone},    {"02818832", "bed_a", Symmetry::kNone},
      {"03211117", "display_flat", Symmetry::kNone},  // Given a degenerate scale below.
  };
  return pool;
}

ScanAnnotation RandomScan(const std::string& id, Rng* rng) {
  ScanAnnotation scan;
  scan.id_scan = id;
  scan.world_from_scan = Pose9::FromWxyz(
      Eigen::Vector3d(rng->Uniform(-5, 5), rng->Uniform(-2, 2), rng->Uniform(-5, 5)),
      {-M_SQRT1_2, M_SQRT1_2, 0, 0}, Eigen::Vector3d::Ones());
  const int n = rng->UniformInt(3, 12);
  for (int i = 0; i < n; ++i) {
    const CadChoice& cad = CadPool()[rng->UniformInt(0, static_cast<int>(CadPool().size()) - 1)];
    AlignedModel model;
    model.catid_cad = cad.catid;
    model.id_cad = cad.id;
    model.sym = rng->Bernoulli(0.8) ? cad.sym : Symmetry::kRotate2;  // Labels differ by scan.
    Eigen::Vector3d scale(rng->Uniform(0.3, 1.8), rng->Uniform(0.3, 1.8), rng->Uniform(0.3, 1.8));
    if (cad.id == "display_flat") scale.z() = 1e-12 * rng->Uniform(0.5, 2.0);
    // Mostly upright, sometimes tilted.
    Eigen::Quaterniond rotation = RotationAboutY(rng->Uniform(0, 2 * M_PI));
    if (rng->Bernoulli(0.2)) {
      rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(rng->Uniform(-0.5, 0.5), Eigen::Vector3d::UnitX())) *
          rotation;
    }
    // Models placed close together, so that one prediction can fit several GT models.
    model.world_from_cad =
        Pose9(Eigen::Vector3d(rng->Uniform(-1.5, 1.5), rng->Uniform(0, 1), rng->Uniform(-1.5, 1.5)),
              rotation, scale);
    model.center =
        Eigen::Vector3d(rng->Uniform(-0.1, 0.1), rng->Uniform(-0.2, 0.2), rng->Uniform(-0.1, 0.1));
    model.bbox = Eigen::Vector3d(0.4, 0.5, 0.3);
    scan.aligned_models.push_back(model);
  }
  return scan;
}

std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

Eigen::Vector3d RandomUnit(Rng* rng) {
  Eigen::Vector3d v(rng->Normal(), rng->Normal(), rng->Normal());
  return v.norm() > 1e-9 ? v.normalized() : Eigen::Vector3d::UnitX();
}

// A prediction of `model` (its benchmark GT pose, computed the public script's way), perturbed.
Fields PredictionOf(const ScanAnnotation& scan, const AlignedModel& model, Rng* rng) {
  const Trs scan_trs = TrsOf(scan.world_from_scan);
  const Trs cad_trs = TrsOf(model.world_from_cad);
  const Trs gt = DecomposeMat4(
      ComposeMat4(scan_trs.t, scan_trs.q, scan_trs.s, Eigen::Vector3d::Zero()).inverse() *
      ComposeMat4(cad_trs.t, cad_trs.q, cad_trs.s, -model.center));
  Eigen::Vector3d t = gt.t, s = gt.s;
  Eigen::Quaterniond q(gt.q[0], gt.q[1], gt.q[2], gt.q[3]);
  std::string catid = model.catid_cad, id = model.id_cad;
  const double kind = rng->Uniform();
  if (kind < 0.15) {
    // Exact GT.
  } else if (kind < 0.30) {
    t += rng->Uniform(0.17, 0.23) * RandomUnit(rng);  // Near the 20 cm threshold.
  } else if (kind < 0.45) {
    q = Eigen::Quaterniond(Eigen::AngleAxisd(rng->Uniform(17, 23) * M_PI / 180, RandomUnit(rng))) *
        q;  // Near 20 degrees.
  } else if (kind < 0.55) {
    s *= rng->Uniform(0.77, 1.23);  // Near 20 %.
  } else if (kind < 0.62) {
    s = s.cwiseProduct(
        Eigen::Vector3d(rng->Uniform(0.6, 1.4), rng->Uniform(0.6, 1.4), rng->Uniform(0.6, 1.4)));
  } else if (kind < 0.72) {
    q = q * RotationAboutY(rng->Bernoulli(0.5) ? M_PI : M_PI / 2);  // Flips about the CAD's up.
    t += rng->Uniform(0, 0.1) * RandomUnit(rng);
  } else if (kind < 0.80) {
    // Another model of the category listed in the scan's appearances.
    std::vector<std::string> others;
    for (const AlignedModel& other : scan.aligned_models) {
      if (other.catid_cad == catid && other.id_cad != id) others.push_back(other.id_cad);
    }
    if (!others.empty()) id = others[rng->UniformInt(0, static_cast<int>(others.size()) - 1)];
  } else if (kind < 0.84) {
    t += 2.0 * RandomUnit(rng);  // Far off: may fit another GT model of the category.
  } else if (kind < 0.87) {
    id += rng->Bernoulli(0.5) ? " " : "\t";  // Matches nothing (fields are not stripped).
  } else if (kind < 0.89) {
    t[rng->UniformInt(0, 2)] = NAN;
  } else if (kind < 0.91) {
    s[rng->UniformInt(0, 2)] = rng->Bernoulli(0.5) ? 0.0 : -s[0];
  } else if (kind < 0.93) {
    q = Eigen::Quaterniond(0, 0, 0, 0);
  } else if (kind < 0.95) {
    q.coeffs()[rng->UniformInt(0, 3)] = NAN;
  } else {
    t += rng->Uniform(0, 0.1) * RandomUnit(rng);
  }
  Fields fields = {catid,         id,
                   Number(t.x()), Number(t.y()),
                   Number(t.z()), Number(q.w()),
                   Number(q.x()), Number(q.y()),
                   Number(q.z()), Number(s.x()),
                   Number(s.y()), Number(s.z())};
  if (rng->Bernoulli(0.03)) fields.push_back("0.87");  // A confidence column: ignored.
  return fields;
}

std::string CsvText(const std::vector<Fields>& rows, bool header, Rng* rng) {
  const std::string newline = rng->Bernoulli(0.3) ? "\r\n" : "\n";
  const bool quote_all = rng->Bernoulli(0.2);
  std::string text;
  if (header) text += "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz" + newline;
  for (const Fields& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      const bool quote = quote_all || rng->Bernoulli(0.1);
      text += (i ? "," : "") + (quote ? "\"" + row[i] + "\"" : row[i]);
    }
    text += newline;
    if (rng->Bernoulli(0.05)) text += newline;  // A blank line (skipped).
  }
  return text;
}

TEST(PublicScriptCrossCheck, RandomScansScoreTheSamePerScanAndPerClass) {
  Rng rng(20240611);
  int total_aligned = 0, total_gt = 0, total_rows = 0, headerless = 0, empty_files = 0;
  for (int round = 0; round < 8; ++round) {
    std::vector<ScanAnnotation> annotations;
    CadAppearances appearances;
    std::map<std::string, std::vector<Fields>> predictions;
    ScopedTempDir dir;
    for (int k = 0; k < 25; ++k) {
      char id[32];
      std::snprintf(id, sizeof(id), "scene%04d_%02d", round * 100 + k, k % 3);
      annotations.push_back(RandomScan(id, &rng));
      const ScanAnnotation& scan = annotations.back();
      for (const AlignedModel& model : scan.aligned_models) ++appearances[id][model.Key()];
      if (rng.Bernoulli(0.08)) continue;  // No CSV: the scan does not count.
      std::vector<Fields> rows;
      if (!rng.Bernoulli(0.04)) {  // Else an empty file: the scan counts with nothing aligned.
        for (const AlignedModel& model : scan.aligned_models) {
          if (rng.Bernoulli(0.1)) continue;  // Dropped.
          rows.push_back(PredictionOf(scan, model, &rng));
          if (rng.Bernoulli(0.15)) rows.push_back(PredictionOf(scan, model, &rng));  // Twice.
        }
        if (rng.Bernoulli(0.3)) {  // Unknown CADs, their numbers never read.
          rows.push_back({"03001627", "not_in_this_scan", "x", "y", "z"});
          rows.push_back({"04379243", "unknown", "1", "2", "3", "1", "0", "0", "0", "a", "b", "c"});
        }
        for (size_t i = rows.size(); i > 1; --i) {  // Shuffled.
          std::swap(rows[i - 1], rows[rng.UniformInt(0, static_cast<int>(i) - 1)]);
        }
      }
      const bool header = rng.Bernoulli(0.5);
      headerless += !header;
      empty_files += rows.empty() && !header;
      WriteTestFile(dir.File(std::string(id) + ".csv"), CsvText(rows, header, &rng));
      total_rows += static_cast<int>(rows.size());
      predictions[id] = rows;
    }
    const ReferenceResult expected = PublicScript(annotations, appearances, predictions);
    const BenchmarkResult result =
        EvaluateBenchmark(annotations, appearances, ReadPredictionFolder(dir.path()));
    ASSERT_EQ(result.per_scan.size(), expected.per_scan.size());
    for (const auto& [scan, counts] : result.per_scan) {
      ASSERT_TRUE(expected.per_scan.count(scan)) << scan;
      EXPECT_EQ(counts.aligned, expected.per_scan.at(scan).first)
          << "round " << round << " " << scan;
      EXPECT_EQ(counts.total, expected.per_scan.at(scan).second) << scan;
      total_aligned += counts.aligned;
      total_gt += counts.total;
    }
    ASSERT_EQ(result.per_class.size(), expected.per_class.size());
    for (const auto& [c, counts] : result.per_class) {
      const std::string name = BenchmarkClassName(c);
      ASSERT_TRUE(expected.per_class.count(name)) << name;
      EXPECT_EQ(counts.aligned, expected.per_class.at(name).first)
          << "round " << round << " " << name;
      EXPECT_EQ(counts.total, expected.per_class.at(name).second) << name;
    }
    EXPECT_FALSE(result.warnings.empty());  // The tolerated rows are reported.
  }
  // The mix is informative: neither everything nor nothing aligned.
  std::printf("[ crosscheck ] %d/%d aligned, %d rows, %d files without a header, %d empty\n",
              total_aligned, total_gt, total_rows, headerless, empty_files);
  EXPECT_GT(total_aligned, total_gt / 4);
  EXPECT_LT(total_aligned, total_gt * 9 / 10);
  EXPECT_GT(headerless, 40);
}

}  // namespace
}  // namespace caoa
