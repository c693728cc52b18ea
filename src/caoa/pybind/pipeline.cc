// caoa.pipeline: `caoa align` from Python. align() runs the same job as the command (RunAlignJob:
// the same options, checks, outputs under `out`) with the GIL released, and returns every scan's
// per-object results as objects: model, symmetry, poses, scores, completion points (a view of the
// result, no copy).
#include <atomic>

#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/segmenter_masks.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/pybind/common.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/shard.h"

namespace caoa {
namespace python {

namespace {

// The options of `caoa align`, by flag name (dashes as underscores), onto the job's options; the
// same mapping as RunAlign (exe/align_command.cc), then the same AlignJobOptions::Check().
struct AlignKwargs {
  AlignJobOptions job;
  bool quiet = false;
};

AlignKwargs ReadAlignKwargs(const py::kwargs& kwargs) {
  AlignKwargs result;
  AlignJobOptions& job = result.job;
  job.models_dir = DefaultModelsDir();
  Kwargs r("align", kwargs);
  std::string masks = "gt", method = "caoa", shard = "0/1", cache_dir;
  std::string segmenter = DefaultSegmenterPath();
  double runner_up_ratio = kDefaultRunnerUpRatio;
  bool no_render = false;
  r.Read("models", &job.models_dir);
  r.Read("masks", &masks);
  r.Read("segmenter", &segmenter);
  r.Read("runner_up_ratio", &runner_up_ratio);
  r.Read("predictions", &job.predictions_dir);
  r.Read("min_confidence", &job.min_confidence);
  r.Read("cad_appearances", &job.cad_appearances);
  r.Read("method", &method);
  r.ReadNegated("no_completion", &job.aligner.use_completion);
  r.ReadNegated("no_context", &job.aligner.use_context);
  r.ReadNegated("no_sem", &job.aligner.use_sem);
  r.ReadNegated("no_refine", &job.aligner.refine_pose);
  r.Read("fit_candidates", &job.aligner.fit_candidates);
  r.ReadNegated("no_count_assignment", &job.aligner.respect_candidate_counts);
  r.ReadNegated("no_fallbacks", &job.aligner.fill_unclaimed_models);
  r.ReadNegated("no_size_check", &job.aligner.reject_implausible_sizes);
  r.Read("context_radius", &job.aligner.context_radius_m);
  r.Read("min_points", &job.aligner.min_object_points);
  r.Read("threads", &job.aligner.num_threads);
  r.Read("cache_dir", &cache_dir);
  r.Read("shard", &shard);
  r.Read("resume", &job.resume);
  r.Read("max_scan_vertices", &job.max_scan_vertices);
  r.Read("no_render", &no_render);
  r.Read("quiet", &result.quiet);
  r.Done();
  job.masks = ParseMaskSource(masks);
  if (job.masks == MaskSource::kSegmenter) {
    job.segment = LoadSegmenterMasks(segmenter, runner_up_ratio);
    job.mask_settings = SegmenterSettings(segmenter, runner_up_ratio);
  }
  job.aligner.method = ParseAlignMethod(method);
  job.aligner.cache_dir = cache_dir;
  job.outputs.write_render = !no_render;
  job.shard = ParseShard(shard);
  return result;
}

// One scan's result as Python holds it: the objects moved out of the SceneAlignment.
struct ScanResult {
  std::string scan_id;
  py::list objects;
  py::list skipped;
  py::dict seconds;
  std::string alignment_json, predictions_csv;
};

struct AlignResult {
  std::vector<ScanResult> scans;
  AlignJobReport report;
};

ScanResult ToPython(SceneAlignment&& alignment, const std::string& out_dir) {
  ScanResult scan;
  scan.scan_id = alignment.scan_id;
  for (ObjectAlignment& object : alignment.objects) scan.objects.append(std::move(object));
  for (const SkippedObject& s : alignment.skipped) {
    py::dict d;
    d["instance_id"] = s.instance_id;
    d["label"] = s.label;
    d["reason"] = s.reason;
    scan.skipped.append(d);
  }
  const StageSeconds& t = alignment.seconds;
  for (const auto& [name, value] :
       std::vector<std::pair<const char*, double>>{{"extraction", t.extraction},
                                                   {"completion", t.completion},
                                                   {"retrieval", t.retrieval},
                                                   {"symmetry", t.symmetry},
                                                   {"alignment", t.alignment},
                                                   {"refinement", t.refinement},
                                                   {"total", t.total}}) {
    scan.seconds[name] = value;
  }
  scan.alignment_json = JoinPaths(out_dir, "scans/" + scan.scan_id + "/alignment.json");
  scan.predictions_csv = JoinPaths(out_dir, "predictions/" + scan.scan_id + ".csv");
  return scan;
}

void BindObjects(py::module_& m) {
  py::class_<ObjectAlignment>(
      m, "ObjectAlignment",
      "One aligned object of a scan (row i of the scan's prediction CSV is objects[i]): the "
      "retrieved model, its symmetry, the poses (scan_from_cad: CAD frame -> raw scan frame; "
      "benchmark_pose: the Scan2CAD convention, what the CSV holds), scores and the CAPCM "
      "completion (an N x 3 float32 view of the result, no copy; empty without completion).")
      .def_readonly("instance_id", &ObjectAlignment::instance_id)
      .def_readonly("label", &ObjectAlignment::label)
      .def_readonly("catid_cad", &ObjectAlignment::catid_cad)
      .def_readonly("id_cad", &ObjectAlignment::id_cad)
      .def_property_readonly("key",
                             [](const ObjectAlignment& o) { return o.catid_cad + "_" + o.id_cad; })
      .def_readonly("symmetry", &ObjectAlignment::symmetry)
      .def_readonly("retrieval_similarity", &ObjectAlignment::retrieval_similarity)
      .def_readonly("confidence", &ObjectAlignment::confidence)
      .def_readonly("scan_from_cad", &ObjectAlignment::scan_from_cad)
      .def_readonly("benchmark_pose", &ObjectAlignment::benchmark_pose)
      .def_readonly("network_pose", &ObjectAlignment::network_pose,
                    "OCAM's own pose, before the refinement.")
      .def_readonly("cad_center", &ObjectAlignment::cad_center)
      .def_readonly("num_object_points", &ObjectAlignment::num_object_points)
      .def_readonly("num_context_points", &ObjectAlignment::num_context_points)
      .def_property_readonly(
          "completed",
          [](py::object self) { return PointsView(self.cast<ObjectAlignment&>().completed, self); })
      .def_readonly("registration_fitness", &ObjectAlignment::registration_fitness)
      .def_readonly("refinement_score", &ObjectAlignment::refinement_score,
                    "Trimmed Chamfer distance of the returned pose (metres; 0 unrefined).")
      .def_readonly("models_tried", &ObjectAlignment::models_tried)
      .def_readonly("fallback", &ObjectAlignment::fallback)
      .def("__repr__", [](const ObjectAlignment& o) {
        return StrCat("ObjectAlignment(#", o.instance_id, " ", o.label, " -> ", o.catid_cad, "_",
                      o.id_cad, ")");
      });
  py::class_<ScanResult>(m, "ScanAlignment", "The result of one scan.")
      .def_readonly("scan_id", &ScanResult::scan_id)
      .def_readonly("objects", &ScanResult::objects, "ObjectAlignment list.")
      .def_readonly("skipped", &ScanResult::skipped,
                    "Masks not aligned: dicts of instance_id, label, reason.")
      .def_readonly("seconds", &ScanResult::seconds, "Stage timings.")
      .def_readonly("alignment_json", &ScanResult::alignment_json)
      .def_readonly("predictions_csv", &ScanResult::predictions_csv)
      .def("__repr__", [](const ScanResult& s) {
        return StrCat("ScanAlignment(", s.scan_id, ", ", py::len(s.objects), " objects)");
      });
  py::class_<AlignResult>(m, "AlignResult",
                          "What align() returns: scans (ScanAlignment, in the job's order; scans "
                          "kept by resume=True or failed have none), failures and the counts.")
      .def_readonly("scans", &AlignResult::scans)
      .def_property_readonly(
          "failures", [](const AlignResult& r) { return r.report.failures; },
          "(scan, reason) pairs: the scans that failed (the others went on).")
      .def_property_readonly("objects_aligned",
                             [](const AlignResult& r) { return r.report.objects_aligned; })
      .def_property_readonly("objects_skipped",
                             [](const AlignResult& r) { return r.report.objects_skipped; })
      .def_property_readonly("resumed_scans",
                             [](const AlignResult& r) { return r.report.resumed_scans; })
      .def_property_readonly("seconds", [](const AlignResult& r) { return r.report.seconds; })
      .def_property_readonly("alignment_seconds",
                             [](const AlignResult& r) { return r.report.alignment_seconds; })
      .def_property_readonly("summary_path",
                             [](const AlignResult& r) { return r.report.summary_path; })
      .def("summary", [](const AlignResult& r) { return r.report.Summary(); })
      .def("__getitem__",
           [](const AlignResult& r, const std::string& scan_id) {
             for (const ScanResult& s : r.scans) {
               if (s.scan_id == scan_id) return s;
             }
             throw py::key_error(scan_id);
           })
      .def("__repr__", [](const AlignResult& r) { return r.report.Summary(); });
}

}  // namespace

void BindPipeline(py::module_& m) {
  BindObjects(m);
  m.def("default_models_dir", &DefaultModelsDir,
        "The shipped weights: $CAOA_MODELS when set, else an installed "
        "<prefix>/share/caoa/models/caoa beside this module, else the source tree's models/caoa "
        "(docs/install.md); caoa.InputError naming every place searched when none exists.");
  m.def(
      "align",
      [](const py::object& scans, const Path& library, const Path& out, py::kwargs kwargs) {
        AlignKwargs options = ReadAlignKwargs(kwargs);
        std::vector<std::string> arguments;
        if (py::isinstance<py::str>(scans) || py::hasattr(scans, "__fspath__")) {
          arguments.push_back(scans.cast<Path>());
        } else {
          for (const Path& path : scans.cast<std::vector<Path>>()) arguments.push_back(path);
        }
        AlignJobOptions& job = options.job;
        job.library = library;
        job.out_dir = out;
        if (job.aligner.cache_dir.empty() && !out.value.empty()) {
          job.aligner.cache_dir = JoinPaths(out, "cache");
        }
        std::vector<SceneAlignment> alignments;
        job.on_scan_aligned = [&alignments](SceneAlignment&& a) {
          alignments.push_back(std::move(a));
        };
        AlignResult result;
        {
          py::gil_scoped_release release;
          // quiet: no progress lines for this call (the module never turns them off otherwise).
          if (options.quiet) Progress::SetEnabled(false);
          try {
            job.scans = ExpandScanPaths(arguments);
            result.report = RunAlignJob(job);  // Checks the options as `caoa align` does.
          } catch (...) {
            Progress::SetEnabled(true);
            throw;
          }
          Progress::SetEnabled(true);
        }
        for (SceneAlignment& a : alignments) result.scans.push_back(ToPython(std::move(a), out));
        return result;
      },
      py::arg("scans"), py::arg("library"), py::arg("out"),
      "Aligns CAD models of `library` (ShapeNet layout) to the objects of `scans` (a scene folder, "
      "a PLY file, a folder of scene folders, or a list of them), writing what `caoa align` writes "
      "under `out`. Keyword options are the flags of `caoa align`, dashes as underscores: models, "
      "masks='gt'|'predicted'|'segmenter', segmenter, runner_up_ratio, predictions, "
      "min_confidence, cad_appearances, method='caoa'|'fpfh'|'shot', no_completion, no_context, "
      "no_sem, no_refine, fit_candidates, no_count_assignment, no_fallbacks, no_size_check, "
      "context_radius, min_points, threads, cache_dir, shard='i/N', resume, max_scan_vertices, "
      "no_render, quiet; an unknown one raises TypeError, a bad value caoa.InputError (the same "
      "checks as the command). The GIL is released while it runs.");
}

}  // namespace python
}  // namespace caoa
