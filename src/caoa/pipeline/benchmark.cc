#include "caoa/pipeline/benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/render/plot.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {
// A world's world.json (written by `caoa simulate`), or null when it has none.
Json WorldRecord(const std::string& world_dir) {
  const std::string path = JoinPaths(world_dir, "world.json");
  return FileExists(path) ? ReadJsonFile(path) : Json();
}
}  // namespace

std::string BenchmarkRunOptions::LibraryDir() const {
  if (!library_dir.empty()) return library_dir;
  const std::string own = JoinPaths(world_dir, "shapenet");
  if (DirectoryExists(own)) return own;
  // A ScanNet twin has no library of its own: world.json names the pool it was built from.
  const Json record = WorldRecord(world_dir);
  if (record.is_object() && record.contains("library") && record["library"].is_string()) {
    return record["library"].get<std::string>();
  }
  return own;
}

bool BenchmarkRunOptions::IsTwinWorld() const {
  const Json record = WorldRecord(world_dir);
  return record.is_object() && record.value("name", std::string()) == "twin";
}

void BenchmarkRunOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(JoinPaths(world_dir, "scans")), world_dir,
                   "not a simulated world (no scans/ folder)");
  CAOA_CHECK_INPUT(FileExists(JoinPaths(world_dir, "scan2cad/full_annotations.json")), world_dir,
                   "no scan2cad/full_annotations.json (run `caoa simulate` to the end)");
  CAOA_CHECK_INPUT(DirectoryExists(models_dir), models_dir, "models folder not found");
  const std::string library = LibraryDir();
  CAOA_CHECK_INPUT(DirectoryExists(library), library,
                   (library_dir.empty() ? "CAD library not found (the world's shapenet/ or the "
                                          "pool its world.json names; give --library)"
                                        : "CAD library folder not found"));
  CAOA_CHECK_INPUT(!work_dir.empty() && !docs_dir.empty(), "--work/--docs", "required");
  CAOA_CHECK_INPUT(max_scans >= 0 && baseline_max_scans >= 0, "--max-scans", "must be >= 0");
  for (const RuntimeWorld& world : runtime_worlds) {
    CAOA_CHECK_INPUT(DirectoryExists(JoinPaths(world.world_dir, "scans")), world.world_dir,
                     "runtime world: not a simulated world (no scans/ folder)");
  }
}

namespace {

// The CAOA paper's Table 1 rows that have a counterpart here (paper column order: bath,
// bookshelf, cabinet, chair, other, sofa, table, class avg, avg).
struct PaperRow {
  const char* label;
  double values[9];
};
const PaperRow kPaperRows[] = {
    {"paper: FPFH", {0.00, 1.92, 0.00, 10.00, 5.41, 2.04, 1.75, 2.57, 4.45}},
    {"paper: SHOT", {0.00, 1.43, 1.16, 7.08, 3.57, 1.47, 0.44, 1.83, 3.14}},
    {"paper: CAOA (No Completion) - Sph",
     {55.75, 45.50, 45.50, 74.29, 38.31, 63.70, 53.93, 48.63, 60.92}},
    {"paper: CAOA (w/ CAPCM) - Sph",
     {84.24, 59.49, 70.62, 83.45, 58.47, 81.03, 74.55, 67.45, 75.83}},
    {"paper: CAOA (w/ CAPCM+SEM) - Sph",
     {86.51, 61.21, 72.23, 84.52, 60.55, 81.65, 78.26, 69.17, 77.51}},
    {"paper: CAOA (w/ CAPCM+SEM) - GT",
     {88.71, 73.58, 81.35, 93.87, 75.00, 87.14, 84.62, 78.15, 86.54}},
};

struct RowSpec {
  std::string label;
  AlignMethod method;
  bool completion, sem;
  bool refine = true;  // CAOA rows: the upright heading refinement after OCAM.
  // Models assigned jointly within each scan's cad_appearances counts (AlignerOptions).
  bool count_assignment = true;
};

// Row labels: "CAOA networks" is the paper's configuration (OCAM's own pose, every object's most
// similar model on its own: --no-refine --no-count-assignment); "caoa full" adds what is ours and
// not in the paper (the upright heading refinement with the fit-based model choice, and the joint
// assignment of models within each scan's cad_appearances counts).
constexpr const char kNetworks[] = "CAOA networks";
constexpr const char kFull[] = "caoa full";
std::string AblationLabel(const std::string& family, bool completion, bool sem) {
  return family + (!completion ? " (No Completion)" : sem ? " (w/ CAPCM+SEM)" : " (w/ CAPCM)");
}

std::vector<RowSpec> RowSpecs(bool baselines) {
  std::vector<RowSpec> specs;
  if (baselines) {
    specs.push_back({"FPFH", AlignMethod::kFpfh, false, false});
    specs.push_back({"SHOT", AlignMethod::kShot, false, false});
  }
  for (const bool ours : {false, true}) {
    for (const auto& [completion, sem] : {std::pair{false, false}, {true, false}, {true, true}}) {
      specs.push_back({AblationLabel(ours ? kFull : kNetworks, completion, sem), AlignMethod::kCaoa,
                       completion, sem, /*refine=*/ours, /*count_assignment=*/ours});
    }
  }
  // Each of our two additions switched off alone, to show what each adds.
  const std::string full = AblationLabel(kFull, true, true);
  specs.push_back({full + ", no refinement", AlignMethod::kCaoa, true, true, false, true});
  specs.push_back({full + ", no count assignment", AlignMethod::kCaoa, true, true, true, false});
  return specs;
}

std::string Slug(const std::string& text) {
  std::string slug;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      slug += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!slug.empty() && slug.back() != '_') {
      slug += '_';
    }
  }
  while (!slug.empty() && slug.back() == '_') slug.pop_back();
  return slug;
}

std::vector<std::string> FirstScans(const std::vector<std::string>& scans, int count) {
  if (count <= 0 || count >= static_cast<int>(scans.size())) return scans;
  return std::vector<std::string>(scans.begin(), scans.begin() + count);
}

AlignJobOptions JobFor(const BenchmarkRunOptions& options, const RowSpec& spec, bool gt_masks,
                       const std::vector<std::string>& scans, const std::string& out_dir) {
  AlignJobOptions job;
  job.scans = scans;
  job.library = options.LibraryDir();
  job.models_dir = options.models_dir;
  job.out_dir = out_dir;
  job.masks = gt_masks ? MaskSource::kGroundTruth : MaskSource::kSegmenter;
  // The benchmark scores only models of each scan's cad_appearances: retrieve among them.
  job.cad_appearances = JoinPaths(options.world_dir, "scan2cad/cad_appearances.json");
  job.segment = options.segment;
  job.aligner.method = spec.method;
  job.aligner.use_completion = spec.completion;
  job.aligner.use_sem = spec.sem;
  job.aligner.refine_pose = spec.refine;
  job.aligner.respect_candidate_counts = spec.count_assignment;
  job.aligner.num_threads = options.num_threads;
  job.aligner.cache_dir = JoinPaths(options.work_dir, "cache");
  job.outputs.write_render = false;
  job.outputs.write_completions = false;
  job.outputs.write_scene_mesh = false;
  return job;
}

double Percent(const BenchmarkResult& result, BenchmarkClass c) {
  const auto it = result.per_class.find(c);
  return it == result.per_class.end() || it->second.total == 0 ? NAN
                                                               : 100.0 * it->second.Accuracy();
}

std::string Cell(double value) {
  if (!std::isfinite(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", value);
  return text;
}

std::string RowLabel(const BenchmarkRow& row) {
  return row.label + (row.masks == "gt" ? " - GT masks" : " - predicted masks");
}

// Table 1 with the paper's columns: our rows, then the paper's.
std::string Table1Markdown(const std::vector<BenchmarkRow>& rows) {
  std::string out = "| method | scans |";
  std::string rule = "|---|---:|";
  for (BenchmarkClass c : PaperTableClasses()) {
    out += std::string(" ") + PaperColumnName(c) + " |";
    rule += "---:|";
  }
  out += " class avg | avg |\n" + rule + "---:|---:|\n";
  for (const BenchmarkRow& row : rows) {
    out += "| " + RowLabel(row) + " | " + std::to_string(row.scans) + " |";
    for (BenchmarkClass c : PaperTableClasses()) out += " " + Cell(Percent(row.result, c)) + " |";
    out += " " + Cell(100.0 * row.result.ClassAverage()) + " | " +
           Cell(100.0 * row.result.InstanceAverage()) + " |\n";
  }
  for (const PaperRow& paper : kPaperRows) {
    out += std::string("| ") + paper.label + " | real ScanNet val |";
    for (const double v : paper.values) out += " " + Cell(v) + " |";
    out += "\n";
  }
  return out;
}

std::string Table1Csv(const std::vector<BenchmarkRow>& rows) {
  std::string out = "method,masks,scans";
  for (BenchmarkClass c : AllBenchmarkClasses()) out += std::string(",") + BenchmarkClassName(c);
  out += ",class_avg,avg,aligned,total\n";
  for (const BenchmarkRow& row : rows) {
    // Labels such as "..., no refinement" hold a comma: quoted as RFC 4180 and Python's csv
    // module read it.
    const bool quote = row.label.find_first_of(",\"") != std::string::npos;
    std::string label = row.label;
    for (size_t at = label.find('"'); at != std::string::npos; at = label.find('"', at + 2)) {
      label.insert(at, 1, '"');
    }
    out +=
        (quote ? "\"" + label + "\"" : label) + "," + row.masks + "," + std::to_string(row.scans);
    for (BenchmarkClass c : AllBenchmarkClasses()) out += "," + Cell(Percent(row.result, c));
    out += "," + Cell(100.0 * row.result.ClassAverage()) + "," +
           Cell(100.0 * row.result.InstanceAverage()) + "," + std::to_string(row.result.Aligned()) +
           "," + std::to_string(row.result.Total()) + "\n";
  }
  return out;
}

// Legend labels short enough for the chart's legend column.
std::string ChartLabel(const BenchmarkRow& row) {
  std::string label = row.label;
  for (const auto& [long_form, short_form] :
       {std::pair<std::string, std::string>{", no refinement", " raw"},
        std::pair<std::string, std::string>{", no count assignment", " free"}}) {
    if (const size_t at = label.find(long_form); at != std::string::npos) {
      label = label.substr(0, at) + short_form;
    }
  }
  for (const auto& [family, short_form] :
       {std::pair<std::string, std::string>{std::string(kNetworks) + " (", "nets "},
        {std::string(kFull) + " (", "full "}}) {
    if (label.rfind(family, 0) == 0) label = short_form + label.substr(family.size());
  }
  for (const std::string drop : {"w/ ", ")"}) {
    for (size_t at = label.find(drop); at != std::string::npos; at = label.find(drop)) {
      label.erase(at, drop.size());
    }
  }
  return label + (row.masks == "gt" ? ", GT" : ", pred");
}

Image Table1Chart(const std::vector<BenchmarkRow>& rows) {
  BarChart chart;
  chart.title = "Scan2CAD alignment accuracy on the simulated validation world";
  chart.y_label = "accuracy (%)";
  for (BenchmarkClass c : PaperTableClasses()) chart.categories.push_back(PaperColumnName(c));
  chart.categories.push_back("class avg");
  chart.categories.push_back("avg");
  chart.y_min = 0.0;
  chart.y_max = 100.0;
  chart.width = 1500;
  chart.height = 620;
  for (const BenchmarkRow& row : rows) {
    chart.series_names.push_back(ChartLabel(row));
    std::vector<double> values;
    for (BenchmarkClass c : PaperTableClasses()) values.push_back(Percent(row.result, c));
    values.push_back(100.0 * row.result.ClassAverage());
    values.push_back(100.0 * row.result.InstanceAverage());
    chart.values.push_back(values);
  }
  return chart.Render();
}

const BenchmarkRow* FindRow(const std::vector<BenchmarkRow>& rows, const std::string& label,
                            const std::string& masks) {
  for (const BenchmarkRow& row : rows) {
    if (row.label == label && row.masks == masks) return &row;
  }
  return nullptr;
}

// The paper's three headline claims, checked on our rows.
std::vector<std::string> CheckClaims(const std::vector<BenchmarkRow>& rows) {
  std::vector<std::string> claims;
  const auto claim = [&](const std::string& what, const BenchmarkRow* better,
                         const BenchmarkRow* worse, double paper_gain) {
    if (better == nullptr || worse == nullptr) {
      claims.push_back(what + ": not measured (a row is missing)");
      return;
    }
    const double gain =
        100.0 * (better->result.InstanceAverage() - worse->result.InstanceAverage());
    const bool held = gain >= 0.5 * paper_gain;
    char text[256];
    std::snprintf(text, sizeof(text), "%s: paper +%.1f points, here %+.2f points (%s vs %s) -> %s",
                  what.c_str(), paper_gain, gain, RowLabel(*better).c_str(),
                  RowLabel(*worse).c_str(), held ? "held" : "not held");
    claims.push_back(text);
  };
  for (const std::string family : {kNetworks, kFull}) {
    const std::string which = family == kNetworks ? "the paper's configuration" : "ours";
    for (const std::string masks : {"predicted", "gt"}) {
      claim(family + " (" + which + "), " + masks + " masks: completion adds about 15 points",
            FindRow(rows, AblationLabel(family, true, false), masks),
            FindRow(rows, AblationLabel(family, false, false), masks), 75.83 - 60.92);
      claim(family + " (" + which + "), " + masks + " masks: SEM adds about 2 points",
            FindRow(rows, AblationLabel(family, true, true), masks),
            FindRow(rows, AblationLabel(family, true, false), masks), 77.51 - 75.83);
    }
    claim(family + " (" + which + "): ground-truth masks add about 10 points",
          FindRow(rows, AblationLabel(family, true, true), "gt"),
          FindRow(rows, AblationLabel(family, true, true), "predicted"), 86.54 - 77.51);
  }
  const std::string full = AblationLabel(kFull, true, true);
  // Our additions, measured the same way (no paper figure to hold them to).
  for (const auto& [what, row] :
       {std::pair<std::string, std::string>{"the upright heading refinement", ", no refinement"},
        {"the count assignment", ", no count assignment"}}) {
    for (const std::string masks : {"predicted", "gt"}) {
      const BenchmarkRow* with = FindRow(rows, full, masks);
      const BenchmarkRow* without = FindRow(rows, full + row, masks);
      if (with == nullptr || without == nullptr) continue;
      char text[256];
      std::snprintf(text, sizeof(text),
                    "our addition, not in the paper: %s adds %+.2f points (%s vs %s)", what.c_str(),
                    100.0 * (with->result.InstanceAverage() - without->result.InstanceAverage()),
                    RowLabel(*with).c_str(), RowLabel(*without).c_str());
      claims.push_back(text);
    }
  }
  claims.push_back(
      "(a claim counts as held when our gain is at least half of the paper's and positive)");
  return claims;
}

std::vector<RuntimeRow> MeasureRuntime(const BenchmarkRunOptions& options) {
  std::vector<RuntimeRow> runtime;
  for (const RuntimeWorld& world : options.runtime_worlds) {
    const std::string& world_dir = world.world_dir;
    BenchmarkRunOptions local = options;
    local.world_dir = world_dir;
    local.library_dir.clear();  // Runtime worlds are procedural: their own shapenet/.
    const std::vector<std::string> scans = ListScanFolders(JoinPaths(world_dir, "scans"));
    RuntimeRow row;
    row.objects = world.objects;
    const RowSpec caoa = {"caoa", AlignMethod::kCaoa, true, true};
    // Once to warm the embedding caches (library models seen for the first time), then the
    // median of three timed runs (single runs on the 2-core machine vary by up to 40%).
    RunAlignJob(JobFor(local, caoa, true, scans, JoinPaths(world_dir, "align_warmup")));
    std::vector<double> seconds;
    for (int run = 0; run < 3; ++run) {
      const AlignJobReport caoa_report =
          RunAlignJob(JobFor(local, caoa, true, scans, JoinPaths(world_dir, "align_caoa")));
      seconds.push_back(caoa_report.alignment_seconds);
      row.aligned_objects = caoa_report.objects_aligned;
    }
    std::sort(seconds.begin(), seconds.end());
    row.caoa_seconds = seconds[1];
    row.segmentation_seconds = NAN;
    if (options.segment) {
      const AlignJobReport segmented =
          RunAlignJob(JobFor(local, caoa, false, scans, JoinPaths(world_dir, "align_segmented")));
      row.segmentation_seconds = segmented.segmentation_seconds;
    }
    if (options.run_baselines) {
      row.fpfh_seconds = RunAlignJob(JobFor(local, {"fpfh", AlignMethod::kFpfh, false, false}, true,
                                            scans, JoinPaths(world_dir, "align_fpfh")))
                             .alignment_seconds;
      row.shot_seconds = RunAlignJob(JobFor(local, {"shot", AlignMethod::kShot, false, false}, true,
                                            scans, JoinPaths(world_dir, "align_shot")))
                             .alignment_seconds;
    } else {
      row.fpfh_seconds = row.shot_seconds = NAN;
    }
    runtime.push_back(row);
  }
  return runtime;
}

std::string CpuName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return Trim(line.substr(line.find(':') + 1));
  }
  return "unknown CPU";
}

}  // namespace

BenchmarkReport RunBenchmark(const BenchmarkRunOptions& options_in) {
  options_in.Check();
  BenchmarkRunOptions options = options_in;
  // Resolved once: for a twin, LibraryDir() reads world.json, and every row's job asks for it.
  options.library_dir = options.LibraryDir();
  // Every predicted-mask row segments the same scans: segment each scan once.
  if (options.segment) {
    auto cache = std::make_shared<std::map<std::string, ScanObjects>>();
    options.segment = [segment = options_in.segment, cache](const ScanNetScene& scene) {
      const auto it = cache->find(scene.scene_id);
      if (it != cache->end()) return it->second;
      return cache->emplace(scene.scene_id, segment(scene)).first->second;
    };
  }
  CreateDirectories(options.work_dir);
  CreateDirectories(options.docs_dir);
  const std::vector<ScanAnnotation> annotations =
      ReadFullAnnotations(JoinPaths(options.world_dir, "scan2cad/full_annotations.json"));
  const CadAppearances appearances =
      ReadCadAppearances(JoinPaths(options.world_dir, "scan2cad/cad_appearances.json"));
  const std::vector<std::string> all_scans = ListScanFolders(JoinPaths(options.world_dir, "scans"));

  BenchmarkReport report;
  std::vector<std::string> mask_kinds = {"gt"};
  if (options.segment) mask_kinds.insert(mask_kinds.begin(), "predicted");
  for (const RowSpec& spec : RowSpecs(options.run_baselines)) {
    for (const std::string& masks : mask_kinds) {
      const bool baseline = spec.method != AlignMethod::kCaoa;
      const std::vector<std::string> scans =
          FirstScans(all_scans, baseline ? options.baseline_max_scans : options.max_scans);
      const std::string out = JoinPaths(options.work_dir, Slug(spec.label) + "_" + masks);
      LOG(INFO) << "benchmark row " << spec.label << ", " << masks << " masks, " << scans.size()
                << " scans";
      const AlignJobReport job = RunAlignJob(JobFor(options, spec, masks == "gt", scans, out));
      BenchmarkRow row;
      row.label = spec.label;
      row.masks = masks;
      row.scans = static_cast<int>(scans.size());
      row.alignment_seconds = job.alignment_seconds;
      row.segmentation_seconds = job.segmentation_seconds;
      row.result = EvaluateBenchmark(annotations, appearances,
                                     ReadPredictionFolder(JoinPaths(out, "predictions")));
      report.rows.push_back(std::move(row));
    }
  }
  report.claims = CheckClaims(report.rows);
  report.runtime = MeasureRuntime(options);

  // Markdown.
  const bool twin = options.IsTwinWorld();
  std::string md = twin ? "# Benchmark on a ScanNet twin world\n\n"
                        : "# Benchmark on the simulated validation world\n\n";
  md += "Regenerated by:\n\n```bash\n" + options.command + "\n```\n\n";
  md +=
      StrCat("Machine: ", CpuName(), ", ", std::thread::hardware_concurrency(),
             " hardware threads, CPU only (LibTorch ",
             options.num_threads == 0 ? std::string("all cores")
                                      : std::to_string(options.num_threads) + " threads",
             "). World: `", options.world_dir, "`; CAD library: `", options.LibraryDir(),
             "`; masks: ground truth (the scans' ", "aggregations) and ",
             options.segment ? options.segmenter_name : "(none)",
             ". The paper's rows are on real ScanNet; ours on simulated scans",
             twin ? " (twins of real ScanNet layouts with the real Scan2CAD models)" : "", ".\n\n");
  md += "## Table 1: alignment accuracy (%)\n\n" + Table1Markdown(report.rows) + "\n";
  md += "All nine benchmark classes (ours):\n\n";
  std::vector<std::pair<std::string, BenchmarkResult>> nine;
  for (const BenchmarkRow& row : report.rows) nine.emplace_back(RowLabel(row), row.result);
  md += FormatBenchmarkTable(nine, TableLayout::kNineClasses) + "\n";
  md +=
      "![Table 1 chart](benchmark_table1.png)\n\nIn the chart, \"pred\" is the built-in "
      "segmenter's masks, \"GT\" the ground-truth masks, \"raw\" OCAM's own pose without "
      "the upright refinement, and \"free\" every object's model chosen on its own (no count "
      "assignment); \"nets\" are the CAOA networks rows, \"full\" the caoa full rows.\n\n"
      "**CAOA networks** is the paper's configuration: OCAM's own pose and each object's most "
      "similar model chosen on its own (`caoa align --no-refine --no-count-assignment`). "
      "**caoa full** is what `caoa align` does by default, with two additions that are not in "
      "the paper: the upright heading refinement with the fit-based choice among the most "
      "similar models, and the joint assignment of models within each scan's cad_appearances "
      "counts. Compare the paper's rows with the CAOA networks rows.\n\n## The paper's "
      "claims\n\n";
  for (const std::string& claim : report.claims) md += "- " + claim + "\n";
  if (!report.runtime.empty()) {
    md += "\n## Table 3: runtime per scene (s)\n\n";
    md +=
        "| objects | aligned | CAOA (alignment) | segmentation | CAOA total | FPFH | SHOT | "
        "FPFH / CAOA | paper CAOA + Sph |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    const std::map<int, std::string> paper = {{7, "0.35"}, {16, "0.5"}, {20, "0.56"}};
    for (const RuntimeRow& r : report.runtime) {
      const double total =
          r.caoa_seconds + (std::isfinite(r.segmentation_seconds) ? r.segmentation_seconds : 0.0);
      md += StrCat("| ", r.objects, " | ", r.aligned_objects, " | ", Cell(r.caoa_seconds), " | ",
                   Cell(r.segmentation_seconds), " | ", Cell(total), " | ", Cell(r.fpfh_seconds),
                   " | ", Cell(r.shot_seconds), " | ", Cell(r.fpfh_seconds / r.caoa_seconds), " | ",
                   paper.count(r.objects) ? paper.at(r.objects) : "-", " |\n");
    }
    md +=
        "\nCAOA (alignment): object/context extraction, CAPCM, retrieval, SEM (cached per CAD "
        "model after a warm-up run), OCAM and the refinement for all objects of the scene, "
        "without I/O; the median of three runs. FPFH / SHOT: one run each. The paper's figures "
        "include segmentation, on a Ryzen 5900X + RTX 3090.\n";
  }
  report.markdown_path = JoinPaths(options.docs_dir, "benchmark.md");
  report.csv_path = JoinPaths(options.docs_dir, "benchmark_table1.csv");
  report.chart_path = JoinPaths(options.docs_dir, "benchmark_table1.png");
  WriteFileAtomic(report.csv_path, Table1Csv(report.rows));
  WritePng(report.chart_path, Table1Chart(report.rows));
  WriteFileAtomic(report.markdown_path, md);
  return report;
}

}  // namespace caoa
