// caoa.dataset: the completion datasets (.caoads shards, dataset/storage.h) from Python.
// DatasetReader is a map-style dataset (len, [i] -> CompletionSample whose point sets are views of
// the sample, no copy); BatchLoader yields fixed-size NumPy batches (inputs, targets, centers,
// indices), seeded and prepared ahead on background threads, each array owning the buffer the C++
// loader filled (no copy). A PyTorch user wraps either: torch.from_numpy(batch["inputs"]) shares
// the memory too.
#include "caoa/dataset/sample.h"
#include "caoa/dataset/storage.h"
#include "caoa/pybind/common.h"

namespace caoa {
namespace python {

namespace {

py::dict EntryDict(const SampleEntry& e) {
  py::dict d;
  d["sample_id"] = e.sample_id;
  d["scene_id"] = e.scene_id;
  d["split"] = e.split;
  d["catid_cad"] = e.catid_cad;
  d["id_cad"] = e.id_cad;
  d["shard"] = e.shard;
  d["num_object"] = e.num_object;
  d["num_context"] = e.num_context;
  d["num_target"] = e.num_target;
  return d;
}

void BindSample(py::module_& m) {
  py::class_<CompletionSample>(
      m, "CompletionSample",
      "One completion sample: the partial object (flag +1), its context (flag -1) and the "
      "complete target, N x 3 float32 views of the sample (no copy); S2C samples are in the scan "
      "frame (metres), synthetic ones in the ShapeNet model frame.")
      .def_property_readonly("kind",
                             [](const CompletionSample& s) { return DatasetKindName(s.kind); })
      .def_readonly("sample_id", &CompletionSample::sample_id)
      .def_readonly("scene_id", &CompletionSample::scene_id)
      .def_readonly("catid_cad", &CompletionSample::catid_cad)
      .def_readonly("id_cad", &CompletionSample::id_cad)
      .def_readonly("symmetry", &CompletionSample::symmetry)
      .def_readonly("split", &CompletionSample::split)
      .def_property_readonly(
          "object",
          [](py::object self) { return PointsView(self.cast<CompletionSample&>().object, self); })
      .def_property_readonly(
          "context",
          [](py::object self) { return PointsView(self.cast<CompletionSample&>().context, self); })
      .def_property_readonly(
          "target",
          [](py::object self) { return PointsView(self.cast<CompletionSample&>().target, self); })
      .def_readonly("scan_from_cad", &CompletionSample::scan_from_cad)
      .def_readonly("cad_bbox", &CompletionSample::cad_bbox)
      .def_readonly("cad_center", &CompletionSample::cad_center)
      .def_readonly("scannet_instance_id", &CompletionSample::scannet_instance_id)
      .def_readonly("association_ambiguous", &CompletionSample::association_ambiguous)
      .def(
          "input_features",
          [](const CompletionSample& s) {
            std::vector<float> features = MakeInputFeatures(s);
            const py::ssize_t n = static_cast<py::ssize_t>(features.size() / 4);
            return MoveIntoArray(std::move(features), {n, 4});
          },
          "(x, y, z, +1) object rows then (x, y, z, -1) context rows: a new N x 4 array.")
      .def("__repr__", [](const CompletionSample& s) {
        return StrCat("CompletionSample(", s.sample_id, ", ", s.object.size(), " object / ",
                      s.context.size(), " context / ", s.target.size(), " target points)");
      });
}

void BindReader(py::module_& m) {
  py::class_<DatasetReader>(m, "DatasetReader",
                            "Random access to the samples of a dataset <dir>/<name>.<i>-of-<N>"
                            ".caoads (all shards) or of one shard; reads are thread-safe.")
      .def(py::init([](const Path& dir, const std::string& name) {
             py::gil_scoped_release release;
             return DatasetReader::Open(dir, name);
           }),
           py::arg("dir"), py::arg("name"))
      .def_static(
          "open_shard",
          [](const Path& manifest) {
            py::gil_scoped_release release;
            return DatasetReader::OpenShard(manifest);
          },
          py::arg("manifest_path"))
      .def("__len__", &DatasetReader::size)
      .def(
          "__getitem__",
          [](const DatasetReader& reader, py::ssize_t index) {
            const py::ssize_t n = static_cast<py::ssize_t>(reader.size());
            if (index < 0) index += n;
            if (index < 0 || index >= n) throw py::index_error(StrCat("sample ", index, " of ", n));
            py::gil_scoped_release release;
            return reader.Read(static_cast<size_t>(index));
          },
          py::arg("index"), "Reads and verifies one sample (caoa.InputError when corrupt).")
      .def_property_readonly("kind",
                             [](const DatasetReader& r) { return DatasetKindName(r.kind()); })
      .def(
          "entry", [](const DatasetReader& r, size_t i) { return EntryDict(r.entry(i)); },
          py::arg("index"), "The manifest's record of a sample (no read of its points).")
      .def_property_readonly(
          "entries",
          [](const DatasetReader& r) {
            py::list list;
            for (const SampleEntry& e : r.entries()) list.append(EntryDict(e));
            return list;
          },
          "Every sample's manifest record (a list of dicts, made on each access).")
      .def(
          "indices_of_split",
          [](const DatasetReader& r, const std::string& split) {
            std::vector<size_t> indices = r.IndicesOfSplit(split);
            std::vector<int64_t> values(indices.begin(), indices.end());
            const py::ssize_t n = static_cast<py::ssize_t>(values.size());
            return MoveIntoArray(std::move(values), {n});
          },
          py::arg("split"), "Sample indices of a split ('' = all), int64.")
      .def_property_readonly("num_shards", [](const DatasetReader& r) { return r.shards().size(); })
      .def("__repr__", [](const DatasetReader& r) {
        return StrCat("DatasetReader(", DatasetKindName(r.kind()), ", ", r.size(), " samples, ",
                      r.shards().size(), " shards)");
      });
}

// A BatchLoader that Python iterates: each iteration is the next epoch.
struct PyBatchLoader {
  std::unique_ptr<BatchLoader> loader;
  int next_epoch = 0;
  bool running = false;
};

py::dict BatchDict(Batch&& batch) {
  const py::ssize_t b = batch.size;
  py::dict d;
  d["inputs"] = MoveIntoArray(std::move(batch.inputs), {b, batch.input_points, 4});
  d["targets"] = MoveIntoArray(std::move(batch.targets), {b, batch.target_points, 3});
  d["centers"] = MoveIntoArray(std::move(batch.centers), {b, 3});
  std::vector<int64_t> indices(batch.indices.begin(), batch.indices.end());
  d["indices"] = MoveIntoArray(std::move(indices), {b});
  return d;
}

void BindLoader(py::module_& m) {
  py::class_<PyBatchLoader>(
      m, "BatchLoader",
      "Epoch-wise batches of a split: for batch in loader (each for-loop is the next epoch; "
      "loader.epoch(e) restarts at epoch e). A batch is a dict of NumPy arrays that own the "
      "buffers the C++ loader filled (no copy): inputs (B x N x 4 float32: x, y, z, flag), "
      "targets (B x T x 3), centers (B x 3), indices (B, int64). Options as `caoa train capcm`: "
      "batch_size=8, object_points=2048, context_points=2048, target_points=8192, split='train', "
      "shuffle=True, drop_last=False, center_on_object=False, synthetic_to_scan_axes=False, "
      "seed=1, prefetch_batches=4.")
      .def(py::init([](const DatasetReader* reader, py::kwargs kwargs) {
             LoaderOptions options;
             Kwargs r("BatchLoader", kwargs);
             r.Read("batch_size", &options.batch_size);
             r.Read("object_points", &options.object_points);
             r.Read("context_points", &options.context_points);
             r.Read("target_points", &options.target_points);
             r.Read("split", &options.split);
             r.Read("shuffle", &options.shuffle);
             r.Read("drop_last", &options.drop_last);
             r.Read("center_on_object", &options.center_on_object);
             r.Read("synthetic_to_scan_axes", &options.synthetic_to_scan_axes);
             r.Read("seed", &options.seed);
             r.Read("prefetch_batches", &options.prefetch_batches);
             r.Done();
             options.Check();
             auto loader = std::make_unique<PyBatchLoader>();
             loader->loader = std::make_unique<BatchLoader>(reader, options);
             return loader;
           }),
           py::arg("reader"), py::keep_alive<1, 2>())
      .def("__len__", [](const PyBatchLoader& l) { return l.loader->batches_per_epoch(); })
      .def_property_readonly("num_samples",
                             [](const PyBatchLoader& l) { return l.loader->num_samples(); })
      .def(
          "epoch",
          [](PyBatchLoader& l, int epoch) -> PyBatchLoader& {
            py::gil_scoped_release release;
            l.loader->StartEpoch(epoch);
            l.next_epoch = epoch + 1;
            l.running = true;
            return l;
          },
          py::arg("epoch"), py::return_value_policy::reference_internal,
          "Starts epoch `epoch` and returns the loader to iterate over it.")
      .def(
          "__iter__",
          [](PyBatchLoader& l) -> PyBatchLoader& {
            if (!l.running) {
              py::gil_scoped_release release;
              l.loader->StartEpoch(l.next_epoch++);
            }
            l.running = true;
            return l;
          },
          py::return_value_policy::reference_internal)
      .def("__next__", [](PyBatchLoader& l) {
        Batch batch;
        bool more = false;
        if (l.running) {
          py::gil_scoped_release release;
          more = l.loader->Next(&batch);
        }
        if (!more) {
          l.running = false;
          throw py::stop_iteration();
        }
        return BatchDict(std::move(batch));
      });
}

}  // namespace

void BindDataset(py::module_& m) {
  BindSample(m);
  BindReader(m);
  BindLoader(m);
}

}  // namespace python
}  // namespace caoa
