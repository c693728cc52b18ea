// caoa.eval: the Scan2CAD benchmark (scored as the public evaluator scores it): `evaluate` on a
// folder of prediction CSVs with the options of `caoa eval`, `evaluate_benchmark` on objects in
// memory, and the errors of one prediction against one ground-truth model.
#include "caoa/eval/eval_job.h"
#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/categories.h"
#include "caoa/pybind/common.h"

namespace caoa {
namespace python {

namespace {

// The thresholds and --strict of `caoa eval`, by their flag names.
void ReadBenchmarkOptions(Kwargs* kwargs, BenchmarkOptions* options) {
  kwargs->Read("max_translation", &options->max_translation_m);
  kwargs->Read("max_rotation", &options->max_rotation_deg);
  kwargs->Read("max_scale", &options->max_scale_percent);
  kwargs->Read("strict", &options->strict);
}

py::dict CountsDict(const ClassCounts& counts) {
  py::dict d;
  d["aligned"] = counts.aligned;
  d["total"] = counts.total;
  d["accuracy"] = counts.Accuracy();
  return d;
}

void BindResult(py::module_& m) {
  py::class_<AlignmentErrors>(m, "AlignmentErrors")
      .def_readonly("translation_m", &AlignmentErrors::translation_m)
      .def_readonly("rotation_deg", &AlignmentErrors::rotation_deg)
      .def_readonly("scale_percent", &AlignmentErrors::scale_percent)
      .def(
          "passes",
          [](const AlignmentErrors& errors, py::kwargs kwargs) {
            BenchmarkOptions options;
            Kwargs reader("passes", kwargs);
            ReadBenchmarkOptions(&reader, &options);
            reader.Done();
            options.Check();
            return errors.Passes(options);
          },
          "Within all three thresholds (max_translation=0.2, max_rotation=20, max_scale=20).")
      .def("__repr__", [](const AlignmentErrors& e) {
        return StrCat("AlignmentErrors(translation_m=", e.translation_m,
                      ", rotation_deg=", e.rotation_deg, ", scale_percent=", e.scale_percent, ")");
      });
  py::class_<BenchmarkResult>(m, "BenchmarkResult",
                              "The benchmark's numbers: instance and class averages, counts per "
                              "class and per scan, what happened to every ground-truth model.")
      .def_property_readonly("instance_average", &BenchmarkResult::InstanceAverage,
                             "Aligned / total ground-truth models ('Avg' in the CAOA paper).")
      .def_property_readonly("class_average", &BenchmarkResult::ClassAverage)
      .def_property_readonly("aligned", &BenchmarkResult::Aligned)
      .def_property_readonly("total", &BenchmarkResult::Total)
      .def_property_readonly("num_scans", &BenchmarkResult::NumScans)
      .def_readonly("num_predictions", &BenchmarkResult::num_predictions)
      .def_readonly("num_predictions_skipped", &BenchmarkResult::num_predictions_skipped)
      .def_readonly("warnings", &BenchmarkResult::warnings)
      .def_property_readonly(
          "per_class",
          [](const BenchmarkResult& r) {
            py::dict d;
            for (const auto& [c, counts] : r.per_class)
              d[BenchmarkClassName(c)] = CountsDict(counts);
            return d;
          },
          "{class name: {'aligned', 'total', 'accuracy'}}.")
      .def_property_readonly(
          "per_scan",
          [](const BenchmarkResult& r) {
            py::dict d;
            for (const auto& [scan, counts] : r.per_scan) d[py::str(scan)] = CountsDict(counts);
            return d;
          },
          "{scan id: {'aligned', 'total', 'accuracy'}}.")
      .def_property_readonly(
          "outcomes",
          [](const BenchmarkResult& r) {
            py::list list;
            for (const GroundTruthOutcome& o : r.outcomes) {
              py::dict d;
              d["id_scan"] = o.id_scan;
              d["model_index"] = o.model_index;
              d["catid_cad"] = o.catid_cad;
              d["id_cad"] = o.id_cad;
              d["aligned"] = o.aligned;
              d["prediction_index"] = o.prediction_index;
              list.append(d);
            }
            return list;
          },
          "Every ground-truth model: id_scan, model_index, catid_cad, id_cad, aligned, "
          "prediction_index (CSV row without the header, -1 when none matched).")
      .def(
          "table",
          [](const BenchmarkResult& r, const std::string& label, bool paper) {
            return FormatBenchmarkTable({{label, r}},
                                        paper ? TableLayout::kPaper : TableLayout::kNineClasses);
          },
          py::arg("label") = "predictions", py::arg("paper") = false,
          "The Markdown table caoa eval prints (paper=True: the CAOA paper's Table 1 columns).")
      .def("__repr__", [](const BenchmarkResult& r) {
        return StrCat("BenchmarkResult(", r.Aligned(), " of ", r.Total(), " aligned, ",
                      r.NumScans(), " scans)");
      });
}

}  // namespace

void BindEval(py::module_& m) {
  BindResult(m);
  m.def(
      "evaluate",
      [](const Path& annotations, const Path& predictions, py::kwargs kwargs) {
        EvalJobOptions options;
        options.annotations = annotations;
        options.predictions = predictions;
        Kwargs reader("evaluate", kwargs);
        reader.Read("appearances", &options.appearances);
        reader.Read("output_json", &options.output_json);
        reader.Read("label", &options.label);
        ReadBenchmarkOptions(&reader, &options.benchmark);
        reader.Done();
        py::gil_scoped_release release;
        return EvaluatePredictions(options);  // Checks the options as `caoa eval` does.
      },
      py::arg("annotations"), py::arg("predictions"),
      "The Scan2CAD benchmark on a folder of <scan>.csv, as `caoa eval` (same options: "
      "appearances='', output_json='', label, max_translation=0.2, max_rotation=20, "
      "max_scale=20, strict=False); prints nothing, returns a BenchmarkResult. caoa.InputError for "
      "bad options or files, naming them.");
  m.def(
      "evaluate_benchmark",
      [](const std::vector<ScanAnnotation>& annotations, const CadAppearances& appearances,
         const std::map<std::string, std::vector<PredictionRow>>& predictions, py::kwargs kwargs) {
        BenchmarkOptions options;
        Kwargs reader("evaluate_benchmark", kwargs);
        ReadBenchmarkOptions(&reader, &options);
        reader.Done();
        options.Check();
        py::gil_scoped_release release;
        return EvaluateBenchmark(annotations, appearances, predictions, options);
      },
      py::arg("annotations"), py::arg("appearances"), py::arg("predictions"),
      "The benchmark on objects in memory: ScanAnnotations, {scan: {key: count}}, {scan: "
      "[PredictionRow]} (rows in file order; the options of evaluate).");
  m.def("compute_alignment_errors", &ComputeAlignmentErrors, py::arg("predicted"),
        py::arg("ground_truth"), py::arg("symmetry"),
        "Translation (m), symmetry-aware rotation (degrees) and scale (%) errors of a predicted "
        "benchmark pose against a ground-truth one, as the benchmark computes them; symmetry is "
        "the predicted model's.");
  m.def("ground_truth_as_predictions", &GroundTruthAsPredictions, py::arg("scan"),
        "A scan's annotated models as prediction rows (what caoa gt-to-csv writes).");
}

}  // namespace python
}  // namespace caoa
