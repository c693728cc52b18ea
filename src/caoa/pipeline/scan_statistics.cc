#include "caoa/pipeline/scan_statistics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "caoa/geometry/knn.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/categories.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/pipeline/scan_benchmark.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

// Raw labels of structure: neither an annotated object nor clutter.
bool IsStructureLabel(const std::string& label) {
  static const std::set<std::string> kStructure = {
      "wall", "floor", "ceiling", "floor /other room", "wall /other room", "ceiling /other room"};
  return kStructure.count(ToLower(label)) > 0;
}

// The q-quantile (0..1) by linear interpolation; -1 for an empty set.
double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return -1.0;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double weight = position - static_cast<double>(below);
  return values[below] * (1.0 - weight) + values[above] * weight;
}

// Values >= 0 only (the -1 of "not measured" left out).
std::vector<double> Measured(const std::vector<double>& values) {
  std::vector<double> kept;
  for (const double v : values) {
    if (v >= 0.0) kept.push_back(v);
  }
  return kept;
}

ScanAnnotation FindAnnotation(const std::vector<ScanAnnotation>& annotations,
                              const std::string& path, const std::string& scan_id) {
  for (const ScanAnnotation& annotation : annotations) {
    if (annotation.id_scan == scan_id) return annotation;
  }
  throw InputError(path, "no annotation of scan " + scan_id);
}

// Scan vertices inside the model's annotated box grown by `context_m` on every side length.
std::vector<int> ContextBoxVertices(const Points& vertices, const Eigen::Matrix4d& scan_from_cad,
                                    const AlignedModel& model, double context_m) {
  const Eigen::Matrix3d linear = scan_from_cad.topLeftCorner<3, 3>();
  const Eigen::Vector3d center = (scan_from_cad * model.center.homogeneous()).head<3>();
  Eigen::Matrix3d axes;
  Eigen::Vector3d half;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d column = linear.col(a);
    const double length = column.norm();
    axes.col(a) = length > 0.0 ? Eigen::Vector3d(column / length) : Eigen::Vector3d::Unit(a);
    half[a] = std::abs(model.bbox[a]) * length + 0.5 * context_m;
  }
  std::vector<int> inside;
  for (size_t v = 0; v < vertices.size(); ++v) {
    const Eigen::Vector3d local = axes.transpose() * (vertices[v].cast<double>() - center);
    if ((local.cwiseAbs().array() <= half.array()).all()) inside.push_back(static_cast<int>(v));
  }
  return inside;
}

double MeanVertexSpacing(const Points& vertices) {
  if (vertices.size() < 2) return 0.0;
  const KdTree tree(vertices);
  double sum = 0.0;
  for (const Vector3f& v : vertices) {
    std::vector<float> squared;
    tree.KNearest(v, 2, &squared);
    sum += std::sqrt(static_cast<double>(squared.back()));
  }
  return sum / static_cast<double>(vertices.size());
}

ScanStatistics MeasureOneScan(const std::string& scan_dir, const ScanAnnotation& annotation,
                              CadPool& library, const ScanStatisticsOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const ScanNetScene scene = ReadScanNetScene(scan_dir);
  CAOA_CHECK_INPUT(!scene.mesh.vertices.empty(), scan_dir, "the scan mesh has no vertices");
  ScanStatistics result;
  ScanStatisticsOne one;
  one.scan_id = scene.scene_id;
  one.vertices = static_cast<int>(scene.mesh.vertices.size());
  one.surface_m2 = scene.mesh.SurfaceArea();
  one.vertices_per_m2 = one.surface_m2 > 0.0 ? one.vertices / one.surface_m2 : 0.0;
  one.mean_vertex_spacing_m = MeanVertexSpacing(scene.mesh.vertices);
  std::map<int, int> segment_size;
  for (const int segment : scene.segmentation.seg_indices) ++segment_size[segment];
  one.segments = static_cast<int>(segment_size.size());
  for (const auto& [segment, size] : segment_size) one.segment_sizes.push_back(size);
  std::sort(one.segment_sizes.begin(), one.segment_sizes.end());
  one.instances = static_cast<int>(scene.instances.instances.size());
  one.annotated_models = static_cast<int>(annotation.aligned_models.size());

  const TruthInstances truth = FindTruthInstances(scene, annotation, library);
  std::vector<bool> annotated_vertex(scene.mesh.vertices.size(), false);
  std::set<int> modelled_instances;
  for (const int instance : truth.instance_of_model) {
    if (instance < 0) continue;
    modelled_instances.insert(instance);
    for (const int v : scene.instances.instances[instance].vertices) annotated_vertex[v] = true;
  }
  for (size_t i = 0; i < scene.instances.instances.size(); ++i) {
    const ScanInstance& instance = scene.instances.instances[i];
    if (modelled_instances.count(static_cast<int>(i)) || IsStructureLabel(instance.label) ||
        instance.vertices.empty()) {
      continue;
    }
    ++one.unmodelled_instances;
    Aabb box;
    for (const int v : instance.vertices) box.Extend(scene.mesh.vertices[v]);
    one.unmodelled_diagonal_m.push_back((box.max - box.min).norm());
  }

  const KdTree scan_tree(scene.mesh.vertices);
  const Eigen::Matrix4d scan_from_world = annotation.world_from_scan.InverseMatrix();
  for (size_t m = 0; m < annotation.aligned_models.size(); ++m) {
    const AlignedModel& model = annotation.aligned_models[m];
    ModelStatistics row;
    row.scan_id = scene.scene_id;
    row.model_index = static_cast<int>(m);
    row.model = model.Key();
    row.category = BenchmarkClassName(BenchmarkClassOfSynset(model.catid_cad));
    row.observed_share.assign(options.observed_tolerances_m.size(), -1.0);
    const Eigen::Matrix4d scan_from_cad = scan_from_world * model.world_from_cad.Matrix();
    const int instance = truth.instance_of_model[m];
    const std::vector<int> no_vertices;
    const std::vector<int>& mask =
        instance >= 0 ? scene.instances.instances[instance].vertices : no_vertices;
    row.mask_vertices = static_cast<int>(mask.size());

    const CadModel* cad = library.Contains(model.Key()) ? library.Model(model.Key()) : nullptr;
    if (cad != nullptr && !cad->mesh.empty()) {
      TriangleMesh posed = cad->mesh;
      TransformMesh(scan_from_cad, &posed);
      row.has_mesh = true;
      row.surface_m2 = posed.SurfaceArea();
      const size_t count =
          static_cast<size_t>(std::clamp(row.surface_m2 * options.samples_per_m2, 500.0,
                                         static_cast<double>(options.max_samples_per_model)));
      Rng rng(DeriveSeed(options.seed, scene.scene_id, static_cast<uint64_t>(m)));
      const Points samples = SampleSurfaceUniform(posed, count, &rng);
      std::vector<float> to_scan;
      scan_tree.NearestAll(samples, nullptr, &to_scan);
      for (size_t t = 0; t < options.observed_tolerances_m.size(); ++t) {
        const double squared = options.observed_tolerances_m[t] * options.observed_tolerances_m[t];
        const size_t seen = static_cast<size_t>(
            std::count_if(to_scan.begin(), to_scan.end(), [&](float d) { return d <= squared; }));
        row.observed_share[t] = static_cast<double>(seen) / static_cast<double>(samples.size());
      }
      if (!mask.empty()) {
        Points mask_points;
        mask_points.reserve(mask.size());
        for (const int v : mask) mask_points.push_back(scene.mesh.vertices[v]);
        const KdTree cad_tree(samples);
        std::vector<float> to_cad;
        cad_tree.NearestAll(mask_points, nullptr, &to_cad);
        std::vector<double> distances(to_cad.size());
        int off = 0;
        for (size_t i = 0; i < to_cad.size(); ++i) {
          distances[i] = std::sqrt(static_cast<double>(to_cad[i]));
          if (distances[i] > options.leak_distance_m) ++off;
        }
        row.mask_distance_median_m = Quantile(distances, 0.5);
        row.mask_distance_p90_m = Quantile(distances, 0.9);
        row.mask_off_cad_share = static_cast<double>(off) / static_cast<double>(mask.size());
      }
    }
    const std::vector<int> context =
        ContextBoxVertices(scene.mesh.vertices, scan_from_cad, model, options.context_m);
    row.context_vertices = static_cast<int>(context.size());
    if (!context.empty()) {
      const size_t unannotated = static_cast<size_t>(std::count_if(
          context.begin(), context.end(), [&](int v) { return !annotated_vertex[v]; }));
      row.context_unannotated_share =
          static_cast<double>(unannotated) / static_cast<double>(context.size());
    }
    one.models_with_mask += row.mask_vertices > 0 ? 1 : 0;
    one.models_with_mesh += row.has_mesh ? 1 : 0;
    result.models.push_back(row);
  }
  one.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.scans.push_back(one);
  return result;
}

Json Distribution(const std::vector<double>& values) {
  const std::vector<double> kept = Measured(values);
  Json json;
  json["count"] = kept.size();
  json["median"] = Quantile(kept, 0.5);
  json["p10"] = Quantile(kept, 0.1);
  json["p90"] = Quantile(kept, 0.9);
  return json;
}

std::string Fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

std::string ToleranceName(double tolerance_m) {
  return StrCat(static_cast<int>(std::lround(tolerance_m * 100.0)), "cm");
}

}  // namespace

void ScanStatisticsOptions::Check() const {
  CAOA_CHECK_INPUT(!scans.empty(), "--scans", "no scan given");
  for (const std::string& scan : scans) {
    CAOA_CHECK_INPUT(DirectoryExists(scan), scan, "not a scan folder");
  }
  CAOA_CHECK_INPUT(
      !annotations.empty() && (FileExists(annotations) || DirectoryExists(annotations)),
      annotations.empty() ? "--annotations" : annotations, "missing annotations");
  CAOA_CHECK_INPUT(!library.empty() && DirectoryExists(library),
                   library.empty() ? "--library" : library, "not a CAD library folder");
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "no output folder");
  CAOA_CHECK_INPUT(reference.empty() || FileExists(reference), reference, "missing reference");
  CAOA_CHECK_INPUT(samples_per_m2 > 0.0 && max_samples_per_model >= 500, "--samples-per-m2",
                   "must be > 0 (and at most 500 samples per model is too few)");
  CAOA_CHECK_INPUT(!observed_tolerances_m.empty(), "--tolerances", "no tolerance");
  for (const double t : observed_tolerances_m) {
    CAOA_CHECK_INPUT(t > 0.0 && t < 1.0, "--tolerances", "tolerance " << t << " not in (0, 1) m");
  }
  CAOA_CHECK_INPUT(leak_distance_m > 0.0, "--leak-distance", "must be > 0");
  CAOA_CHECK_INPUT(context_m >= 0.0, "--context", "must be >= 0");
}

ScanStatistics MeasureScanStatistics(const ScanStatisticsOptions& options) {
  options.Check();
  const std::vector<ScanAnnotation> annotations = ReadScanAnnotations(options.annotations);
  CadPool library(options.library);
  ScanStatistics all;
  all.label = options.label;
  Progress progress("scan statistics", options.scans.size());
  for (const std::string& scan_dir : options.scans) {
    const std::string scan_id = Basename(scan_dir);
    try {
      const ScanAnnotation annotation = FindAnnotation(annotations, options.annotations, scan_id);
      ScanStatistics one = MeasureOneScan(scan_dir, annotation, library, options);
      all.scans.insert(all.scans.end(), one.scans.begin(), one.scans.end());
      all.models.insert(all.models.end(), one.models.begin(), one.models.end());
    } catch (const InputError& error) {
      // One unreadable scan of many is counted, not a stop (a single scan still fails).
      if (options.scans.size() == 1) throw;
      all.skipped.push_back(scan_id + ": " + error.what());
      LOG(WARNING) << "scan-stats: skipped " << scan_id << ": " << error.what();
    }
    progress.Advance();
  }
  return all;
}

Json ScanStatisticsJson(const ScanStatistics& statistics, const ScanStatisticsOptions& options) {
  Json json;
  json["label"] = statistics.label;
  json["options"] = {{"samples_per_m2", options.samples_per_m2},
                     {"observed_tolerances_m", options.observed_tolerances_m},
                     {"leak_distance_m", options.leak_distance_m},
                     {"context_m", options.context_m},
                     {"annotations", options.annotations},
                     {"library", options.library},
                     {"seed", options.seed}};
  json["skipped"] = statistics.skipped;

  // Per model.
  std::vector<std::vector<double>> observed(options.observed_tolerances_m.size());
  std::vector<double> distance_median, distance_p90, off_cad, context;
  Json models = Json::array();
  for (const ModelStatistics& m : statistics.models) {
    for (size_t t = 0; t < observed.size(); ++t) observed[t].push_back(m.observed_share[t]);
    distance_median.push_back(m.mask_distance_median_m);
    distance_p90.push_back(m.mask_distance_p90_m);
    off_cad.push_back(m.mask_off_cad_share);
    context.push_back(m.context_unannotated_share);
    Json row = {{"scan", m.scan_id},
                {"model_index", m.model_index},
                {"model", m.model},
                {"category", m.category},
                {"has_mesh", m.has_mesh},
                {"surface_m2", m.surface_m2},
                {"mask_vertices", m.mask_vertices},
                {"mask_distance_median_m", m.mask_distance_median_m},
                {"mask_distance_p90_m", m.mask_distance_p90_m},
                {"mask_off_cad_share", m.mask_off_cad_share},
                {"context_vertices", m.context_vertices},
                {"context_unannotated_share", m.context_unannotated_share}};
    for (size_t t = 0; t < observed.size(); ++t) {
      row["observed_share_" + ToleranceName(options.observed_tolerances_m[t])] =
          m.observed_share[t];
    }
    models.push_back(row);
  }

  // Per scan.
  std::vector<double> density, spacing, segment_sizes, segments_per_m2, unmodelled_per_scan,
      unmodelled_diagonal, unmodelled_share;
  Json scans = Json::array();
  for (const ScanStatisticsOne& s : statistics.scans) {
    density.push_back(s.vertices_per_m2);
    spacing.push_back(s.mean_vertex_spacing_m);
    for (const int size : s.segment_sizes) segment_sizes.push_back(size);
    segments_per_m2.push_back(s.surface_m2 > 0.0 ? s.segments / s.surface_m2 : -1.0);
    unmodelled_per_scan.push_back(s.unmodelled_instances);
    const int objects = s.unmodelled_instances + s.models_with_mask;
    unmodelled_share.push_back(objects > 0 ? static_cast<double>(s.unmodelled_instances) / objects
                                           : -1.0);
    unmodelled_diagonal.insert(unmodelled_diagonal.end(), s.unmodelled_diagonal_m.begin(),
                               s.unmodelled_diagonal_m.end());
    scans.push_back(
        {{"scan", s.scan_id},
         {"vertices", s.vertices},
         {"surface_m2", s.surface_m2},
         {"vertices_per_m2", s.vertices_per_m2},
         {"mean_vertex_spacing_m", s.mean_vertex_spacing_m},
         {"segments", s.segments},
         {"segment_vertices_median",
          Quantile(std::vector<double>(s.segment_sizes.begin(), s.segment_sizes.end()), 0.5)},
         {"instances", s.instances},
         {"annotated_models", s.annotated_models},
         {"models_with_mask", s.models_with_mask},
         {"models_with_mesh", s.models_with_mesh},
         {"unmodelled_instances", s.unmodelled_instances},
         {"seconds", s.seconds}});
  }

  Json summary;
  summary["scans"] = statistics.scans.size();
  summary["models"] = statistics.models.size();
  summary["vertices_per_m2"] = Distribution(density);
  summary["mean_vertex_spacing_m"] = Distribution(spacing);
  for (size_t t = 0; t < observed.size(); ++t) {
    summary["observed_share_" + ToleranceName(options.observed_tolerances_m[t])] =
        Distribution(observed[t]);
  }
  summary["mask_distance_median_m"] = Distribution(distance_median);
  summary["mask_distance_p90_m"] = Distribution(distance_p90);
  summary["mask_off_cad_share"] = Distribution(off_cad);
  summary["context_unannotated_share"] = Distribution(context);
  summary["segment_vertices"] = Distribution(segment_sizes);
  summary["segments_per_m2"] = Distribution(segments_per_m2);
  summary["unmodelled_instances_per_scan"] = Distribution(unmodelled_per_scan);
  summary["unmodelled_share_of_objects"] = Distribution(unmodelled_share);
  summary["unmodelled_diagonal_m"] = Distribution(unmodelled_diagonal);
  json["summary"] = summary;
  json["scans"] = scans;
  json["models"] = models;
  return json;
}

std::string ScanStatisticsMarkdown(const Json& statistics, const Json* reference) {
  const Json& summary = statistics.at("summary");
  const std::string label = statistics.value("label", std::string("scans"));
  std::string md = StrCat("Scan statistics of ", summary.value("scans", 0), " scan(s), ",
                          summary.value("models", 0), " annotated models (`", label, "`)");
  if (reference != nullptr) {
    md += StrCat(" beside `", reference->value("label", std::string("reference")), "` (",
                 reference->at("summary").value("scans", 0), " scan(s))");
  }
  md +=
      ". Median over models (per-scan quantities: over scans; segment sizes: over segments), "
      "90th percentile in brackets.\n\n";
  md += reference != nullptr ? StrCat("| statistic | ", label, " | ",
                                      reference->value("label", std::string("reference")),
                                      " | ratio | within 25% |\n|---|---:|---:|---:|:---:|\n")
                             : StrCat("| statistic | ", label, " |\n|---|---:|\n");
  auto cell = [](const Json& d) {
    if (d.value("count", 0) == 0) return std::string("-");
    return StrCat(Fixed(d.at("median").get<double>(), 3), " (", Fixed(d.at("p90").get<double>(), 3),
                  ")");
  };
  for (const auto& [name, distribution] : summary.items()) {
    if (!distribution.is_object()) continue;
    md += StrCat("| ", name, " | ", cell(distribution), " |");
    if (reference != nullptr) {
      const Json& ref_summary = reference->at("summary");
      if (ref_summary.contains(name) && ref_summary.at(name).value("count", 0) > 0 &&
          distribution.value("count", 0) > 0) {
        const double a = distribution.at("median").get<double>();
        const double b = ref_summary.at(name).at("median").get<double>();
        const bool both_zero = std::abs(a) < 1e-12 && std::abs(b) < 1e-12;
        const double ratio = std::abs(b) > 1e-12 ? a / b : (both_zero ? 1.0 : 0.0);
        md += StrCat(
            " ", cell(ref_summary.at(name)), " | ",
            std::abs(b) > 1e-12 || both_zero ? Fixed(ratio, 2) : "-", " | ",
            both_zero || (std::abs(b) > 1e-12 && std::abs(ratio - 1.0) <= 0.25) ? "yes" : "no",
            " |");
      } else {
        md += " - | - | - |";
      }
    }
    md += "\n";
  }
  return md;
}

ScanStatisticsReport RunScanStatisticsJob(const ScanStatisticsOptions& options) {
  // The reference first: a bad one fails before minutes of measuring, and before any output.
  Json reference;
  if (!options.reference.empty()) {
    reference = ReadJsonFile(options.reference);
    CAOA_CHECK_INPUT(reference.is_object() && reference.contains("summary") &&
                         reference.at("summary").is_object(),
                     options.reference, "not a statistics.json of `caoa scan-stats` (no summary)");
  }
  ScanStatisticsReport report;
  report.statistics = MeasureScanStatistics(options);
  CAOA_CHECK_INPUT(
      !report.statistics.scans.empty(), options.scans.front(),
      "no scan could be measured (" << report.statistics.skipped.size() << " skipped)");
  const Json json = ScanStatisticsJson(report.statistics, options);
  CreateDirectories(options.out_dir);
  report.json_path = JoinPaths(options.out_dir, "statistics.json");
  report.markdown_path = JoinPaths(options.out_dir, "statistics.md");
  WriteJsonFile(report.json_path, json);
  WriteFileAtomic(report.markdown_path,
                  ScanStatisticsMarkdown(json, options.reference.empty() ? nullptr : &reference));
  return report;
}

}  // namespace caoa
