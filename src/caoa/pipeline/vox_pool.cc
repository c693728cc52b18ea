#include "caoa/pipeline/vox_pool.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

#include "caoa/geometry/chamfer.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/cad_labels.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/obj.h"
#include "caoa/io/scan2cad.h"
#include "caoa/render/image.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/sha256.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

constexpr char kRecordFileName[] = "caoa_vox_import.json";
constexpr char kVariant[] = "scan2cad_vox32";

Json VectorJson(const Vector3f& v) { return Json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d ReadVector(const Json& json, const std::string& path, const std::string& key) {
  const Json& value = RequireField(json, key.c_str(), path, "record");
  return RequireVector<3>(value, path, "record." + key);
}

// The settings a model's record must repeat for --resume to keep it.
Json MeshSettings(const VoxMeshOptions& mesh, const std::string& frame_source) {
  return {{"level_voxels", mesh.level_voxels},
          {"project_to_surface", mesh.project_to_surface},
          {"frame", frame_source}};
}

std::string RecordPath(const std::string& root, const VoxPoolEntry& entry) {
  return JoinPaths(Dirname(CadModelFolder(root, entry.synset, entry.model_id)), kRecordFileName);
}

// The index entry of a model from its record (box of the written mesh, category by synset;
// labels are applied afterwards).
CadLibraryEntry IndexEntryFromRecord(const VoxPoolEntry& entry, const std::string& root,
                                     const std::string& record_path) {
  const Json record = ReadJsonFile(record_path);
  CadLibraryEntry index_entry;
  index_entry.synset = entry.synset;
  index_entry.model_id = entry.model_id;
  index_entry.category = CadCategoryOfSynset(entry.synset);
  index_entry.variant = kVariant;
  index_entry.split = "test";
  index_entry.obj_path =
      JoinPaths(CadModelFolder(root, entry.synset, entry.model_id), "model_normalized.obj");
  index_entry.has_box = true;
  index_entry.bbox_half_extent = ReadVector(record, record_path, "bbox").cast<float>();
  index_entry.bbox_center = ReadVector(record, record_path, "center").cast<float>();
  return index_entry;
}

// Whether the model's record exists and was made from the same source with the same settings.
bool IsUpToDate(const std::string& record_path, const std::string& source_sha256,
                const Json& settings) {
  if (!FileExists(record_path)) return false;
  try {
    const Json record = ReadJsonFile(record_path);
    return record.value("source_sha256", "") == source_sha256 &&
           record.value("settings", Json()) == settings;
  } catch (const InputError&) {
    return false;  // A broken record is redone.
  }
}

VoxModelFrame FrameOf(const VoxGrid& grid, const TriangleMesh& grid_mesh,
                      const std::map<std::string, CadBox>& boxes, const std::string& key) {
  const auto box = boxes.find(key);
  if (box == boxes.end()) return ModelFrameFromUnitDiagonal(grid_mesh);
  return ModelFrameFromBox(grid, box->second.center, box->second.half_extent);
}

// Meshes one model and writes its files, the record (with `settings`, MeshSettings) last.
void ImportOne(const VoxImportOptions& options, const VoxPoolEntry& entry,
               const std::map<std::string, CadBox>& boxes, const std::string& source_bytes,
               const std::string& source_sha256, const Json& settings) {
  const VoxGrid grid = ParseVox(source_bytes, entry.vox_path);
  CadModel model;
  model.synset = entry.synset;
  model.model_id = entry.model_id;
  model.mesh = GridMeshFromVox(grid, options.mesh, entry.vox_path);
  TransformMesh(FrameOf(grid, model.mesh, boxes, entry.Key()).ModelFromGrid(), &model.mesh);
  ComputeModelBox(&model);
  WriteCadModelFiles(options.out, model,
                     "caoa: isosurface of Scan2CAD's " + entry.synset + "/" + entry.model_id +
                         ".vox (caoa library import-vox)");
  const Json record = {{"synset", entry.synset},
                       {"model_id", entry.model_id},
                       {"source", entry.vox_path},
                       {"source_sha256", source_sha256},
                       {"settings", settings},
                       {"vertices", model.mesh.NumVertices()},
                       {"faces", model.mesh.NumFaces()},
                       {"bbox", VectorJson(model.bbox_half_extent)},
                       {"center", VectorJson(model.bbox_center)}};
  WriteJsonFile(RecordPath(options.out, entry), record, 1);
}

// The index, labelled from `labels`, when every pool model has a record.
bool WriteIndexWhenComplete(const VoxImportOptions& options, const std::vector<VoxPoolEntry>& pool,
                            const std::set<std::string>& failed_keys, const CadLabelTable& labels,
                            VoxImportReport* report) {
  std::vector<CadLibraryEntry> entries;
  for (const VoxPoolEntry& entry : pool) {
    const std::string record = RecordPath(options.out, entry);
    if (!FileExists(record)) {
      if (failed_keys.count(entry.Key()) > 0) {
        continue;  // Broken source: left out of the index (reported).
      }
      return false;
    }
    entries.push_back(IndexEntryFromRecord(entry, options.out, record));
  }
  report->labels = ApplyCadLabels(labels, &entries);
  WriteCadLibraryIndex(options.out, entries);
  report->indexed = entries.size();
  return true;
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

// Vertices some face uses (a real OBJ may hold others: they must not widen its box).
Aabb BoxOfUsedVertices(const TriangleMesh& mesh) {
  Aabb box;
  for (const Vector3i& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) box.Extend(mesh.vertices[face[k]]);
  }
  return box;
}

}  // namespace

std::map<std::string, CadBox> ReadCadBoxes(const std::string& annotations) {
  return CadBoxesOf(ReadScanAnnotations(annotations), annotations);
}

std::map<std::string, CadBox> CadBoxesOf(const std::vector<ScanAnnotation>& scans,
                                         const std::string& source) {
  std::map<std::string, CadBox> boxes;
  size_t disagreeing = 0;
  for (const ScanAnnotation& scan : scans) {
    for (const AlignedModel& model : scan.aligned_models) {
      CadBox box;
      box.center = model.center;
      box.half_extent = model.bbox;
      const auto [it, inserted] = boxes.emplace(model.Key(), box);
      if (inserted) continue;
      const double difference =
          std::max((it->second.center - box.center).cwiseAbs().maxCoeff(),
                   (it->second.half_extent - box.half_extent).cwiseAbs().maxCoeff());
      if (difference > 1e-5) ++disagreeing;
    }
  }
  if (disagreeing > 0) {
    LOG(WARNING)
        << source << ": " << disagreeing
        << " model appearances have a box that differs from the model's first by more than "
           "1e-5 (the first is kept)";
  }
  return boxes;
}

std::vector<VoxPoolEntry> ListVoxPool(const std::string& vox_root, const std::string& index_csv) {
  CAOA_CHECK_INPUT(DirectoryExists(vox_root), vox_root,
                   "vox pool folder not found (scripts/unpack_cad_pool.sh unpacks it)");
  const std::string root =
      DirectoryExists(JoinPaths(vox_root, "dim32")) ? JoinPaths(vox_root, "dim32") : vox_root;
  std::vector<VoxPoolEntry> pool;
  if (index_csv.empty()) {
    for (const std::string& synset_dir : ListDirectories(root)) {
      for (const std::string& file : ListFiles(synset_dir, ".vox")) {
        pool.push_back({Basename(synset_dir), Stem(file), file});
      }
    }
    CAOA_CHECK_INPUT(!pool.empty(), vox_root, "no <synset>/<id>.vox files below it");
    return pool;
  }
  const std::vector<std::string> lines = Split(ReadFileToString(index_csv), '\n');
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string line = Trim(lines[i]);
    if (line.empty() || line[0] == '#') continue;  // Scan2CAD's header is "# catid-cad, id-cad".
    const std::vector<std::string> fields = Split(line, ',');
    CAOA_CHECK_INPUT(fields.size() == 2, index_csv,
                     "line " << i + 1 << ": expected \"catid,id\", got \"" << line << "\"");
    VoxPoolEntry entry{Trim(fields[0]), Trim(fields[1]), ""};
    entry.vox_path = JoinPaths(JoinPaths(root, entry.synset), entry.model_id + ".vox");
    CAOA_CHECK_INPUT(FileExists(entry.vox_path), index_csv,
                     "line " << i + 1 << ": " << entry.vox_path << " not found");
    pool.push_back(std::move(entry));
  }
  CAOA_CHECK_INPUT(!pool.empty(), index_csv, "lists no model");
  return pool;
}

void VoxImportOptions::Check() const {
  CAOA_CHECK_INPUT(!vox_root.empty(), "--vox", "the folder of .vox files is required");
  CAOA_CHECK_INPUT(!out.empty(), "--out", "the library folder to write is required");
  CAOA_CHECK_INPUT(
      !annotations.empty(), "--annotations",
      "the Scan2CAD / S2C annotations (each model's box, hence its frame) are required");
  mesh.Check();
}

std::string VoxImportReport::Summary() const {
  std::ostringstream out;
  out << "vox pool: " << pool_models << " models, this shard " << shard_models << ": " << meshed
      << " meshed, " << kept << " kept, " << failed.size() << " failed, " << estimated_frames
      << " without an annotated box (frame estimated) in " << Fixed(seconds, 1) << " s";
  out << (index_written
              ? "; index written (" + std::to_string(indexed) + " models)\n" + labels.Summary()
              : "; index not written yet (other shards' models missing)");
  return out.str();
}

VoxImportReport ImportVoxPool(const VoxImportOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<VoxPoolEntry> pool = ListVoxPool(options.vox_root, options.index_csv);
  const std::vector<ScanAnnotation> scans = ReadScanAnnotations(options.annotations);
  const std::map<std::string, CadBox> boxes = CadBoxesOf(scans, options.annotations);
  const CadLabelTable labels = MakeCadLabelTable(
      scans, options.scannet_meta.empty() ? std::map<std::string, std::string>()
                                          : ReadScanNetSceneSplits(options.scannet_meta));
  EnsureWritableFolder(options.out);
  VoxImportReport report;
  report.pool_models = pool.size();
  std::vector<size_t> mine;
  for (size_t k = 0; k < pool.size(); ++k) {
    if (options.shard.Owns(k)) mine.push_back(k);
  }
  report.shard_models = mine.size();
  Progress::SetEnabled(!options.quiet);
  Progress progress("import-vox " + options.shard.ToString(), mine.size());
  std::set<std::string> failed_keys;
  for (size_t k : mine) {
    const VoxPoolEntry& entry = pool[k];
    const bool estimated = boxes.count(entry.Key()) == 0;
    report.estimated_frames += estimated ? 1 : 0;
    try {
      const std::string bytes = ReadFileToString(entry.vox_path);
      const std::string sha256 = Sha256Hex(bytes);
      const Json settings =
          MeshSettings(options.mesh, estimated ? "unit_diagonal" : "annotation_box");
      if (options.resume && IsUpToDate(RecordPath(options.out, entry), sha256, settings)) {
        ++report.kept;
      } else {
        ImportOne(options, entry, boxes, bytes, sha256, settings);
        ++report.meshed;
      }
    } catch (const InputError& error) {
      LOG(WARNING) << "CAD model " << entry.Key() << " skipped: " << error.what();
      report.failed.push_back(entry.Key() + ": " + error.what());
      failed_keys.insert(entry.Key());
    }
    progress.Advance();
  }
  progress.Finish();
  report.index_written = WriteIndexWhenComplete(options, pool, failed_keys, labels, &report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

void VoxMeshErrorOptions::Check() const {
  CAOA_CHECK_INPUT(!vox_root.empty(), "--vox", "the folder of .vox files is required");
  CAOA_CHECK_INPUT(!mesh_roots.empty(), "--meshes", "at least one folder of real meshes");
  CAOA_CHECK_INPUT(!out.empty(), "--out", "the report folder is required");
  CAOA_CHECK_INPUT(samples >= 100, "--samples", "at least 100 samples, got " << samples);
  mesh.Check();
}

std::vector<VoxMeshError> MeasureVoxMeshErrors(const VoxMeshErrorOptions& options) {
  options.Check();
  std::map<std::string, VoxPoolEntry> pool;
  for (const VoxPoolEntry& entry : ListVoxPool(options.vox_root, options.index_csv)) {
    pool.emplace(entry.Key(), entry);
  }
  const std::map<std::string, CadBox> boxes = options.annotations.empty()
                                                  ? std::map<std::string, CadBox>()
                                                  : ReadCadBoxes(options.annotations);
  std::vector<VoxMeshError> errors;
  for (const std::string& root : options.mesh_roots) {
    for (const CadLibraryEntry& real : ListCadLibrary(root)) {
      const auto source = pool.find(real.Key());
      if (source == pool.end()) continue;
      const TriangleMesh real_mesh = ReadObj(real.obj_path);
      CAOA_CHECK_INPUT(!real_mesh.empty(), real.obj_path, "mesh has no faces");
      const Aabb real_box = BoxOfUsedVertices(real_mesh);
      VoxMeshError error;
      error.key = real.Key();
      error.real_mesh = real.obj_path;
      const VoxGrid grid = ReadVox(source->second.vox_path);
      VoxModelFrame frame;
      const auto box = boxes.find(real.Key());
      if (box != boxes.end()) {
        error.box_source = "annotation";
        frame = ModelFrameFromBox(grid, box->second.center, box->second.half_extent);
      } else {
        error.box_source = "real mesh";
        frame = ModelFrameFromBox(grid, real_box.Center().cast<double>(),
                                  (0.5f * real_box.Extent()).cast<double>());
      }
      const TriangleMesh vox_mesh =
          ModelMeshFromVox(grid, frame, options.mesh, source->second.vox_path);
      Rng rng(options.seed);
      const Points vox_points = SampleSurfaceUniform(vox_mesh, options.samples, &rng);
      const Points real_points = SampleSurfaceUniform(real_mesh, options.samples, &rng);
      const ChamferDistances chamfer = ComputeChamfer(vox_points, real_points);
      error.diagonal = real_box.Extent().cast<double>().norm();
      error.chamfer_l1 = chamfer.l1;
      error.vox_to_real = chamfer.a_to_b_l1;
      error.real_to_vox = chamfer.b_to_a_l1;
      const Aabb vox_box = Aabb::FromPoints(vox_mesh.vertices);
      error.box_error = std::max((vox_box.min - real_box.min).cwiseAbs().maxCoeff(),
                                 (vox_box.max - real_box.max).cwiseAbs().maxCoeff());
      error.faces = vox_mesh.NumFaces();
      errors.push_back(error);
    }
  }
  CAOA_CHECK_INPUT(!errors.empty(), options.mesh_roots.front(),
                   "no real mesh of a pool model below the mesh folders");
  std::sort(errors.begin(), errors.end(),
            [](const VoxMeshError& a, const VoxMeshError& b) { return a.key < b.key; });
  return errors;
}

void WriteVoxMeshErrors(const VoxMeshErrorOptions& options,
                        const std::vector<VoxMeshError>& errors) {
  CreateDirectories(options.out);
  Json json = Json::array();
  std::ostringstream md;
  md << "| model | box from | faces | Chamfer-L1 | % of diagonal | vox -> real | real -> vox | box "
        "error | % of diagonal |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const VoxMeshError& e : errors) {
    json.push_back({{"model", e.key},
                    {"real_mesh", e.real_mesh},
                    {"box_source", e.box_source},
                    {"faces", e.faces},
                    {"diagonal", e.diagonal},
                    {"chamfer_l1", e.chamfer_l1},
                    {"vox_to_real", e.vox_to_real},
                    {"real_to_vox", e.real_to_vox},
                    {"box_error", e.box_error}});
    md << "| " << e.key << " | " << e.box_source << " | " << e.faces << " | "
       << Fixed(e.chamfer_l1, 5) << " | " << Fixed(100.0 * e.chamfer_l1 / e.diagonal, 2) << " | "
       << Fixed(e.vox_to_real, 5) << " | " << Fixed(e.real_to_vox, 5) << " | "
       << Fixed(e.box_error, 5) << " | " << Fixed(100.0 * e.box_error / e.diagonal, 2) << " |\n";
  }
  WriteJsonFile(JoinPaths(options.out, "mesh_error.json"), json, 1);
  WriteFileAtomic(JoinPaths(options.out, "mesh_error.md"), md.str());
}

namespace {

// A mesh in the ShapeNet frame (+Y up) seen from the front left, a little above.
Image RenderModel(const TriangleMesh& mesh, const Aabb& frame_box, Rgb color, int size) {
  RenderScene scene;
  scene.AddMesh(mesh, color);
  FramingOptions framing;
  framing.up = Eigen::Vector3f::UnitY();
  // Azimuth measured from +Z (the ShapeNet back) towards +X: 215 degrees looks at the front left.
  return scene.Render(AutoFrame(frame_box, 215.0f, 20.0f, size, size, framing));
}

}  // namespace

void WriteVoxMeshPicture(const VoxMeshErrorOptions& options,
                         const std::vector<VoxMeshError>& errors, const std::string& png_path,
                         int cell_pixels) {
  std::map<std::string, VoxPoolEntry> pool;
  for (const VoxPoolEntry& entry : ListVoxPool(options.vox_root, options.index_csv)) {
    pool.emplace(entry.Key(), entry);
  }
  std::vector<Image> cells;
  std::vector<std::string> captions;
  for (const VoxMeshError& error : errors) {
    const TriangleMesh real_mesh = ReadObj(error.real_mesh);
    const Aabb real_box = BoxOfUsedVertices(real_mesh);
    const VoxGrid grid = ReadVox(pool.at(error.key).vox_path);
    // The picture shows shape, so both meshes are framed by the real mesh's box.
    const VoxModelFrame frame = ModelFrameFromBox(grid, real_box.Center().cast<double>(),
                                                  (0.5f * real_box.Extent()).cast<double>());
    const TriangleMesh vox_mesh =
        ModelMeshFromVox(grid, frame, options.mesh, pool.at(error.key).vox_path);
    cells.push_back(RenderModel(real_mesh, real_box, colors::kLightGray, cell_pixels));
    cells.push_back(RenderModel(vox_mesh, real_box, Rgb(120, 160, 230), cell_pixels));
    captions.push_back(error.key.substr(0, 17) + " real");
    captions.push_back("vox " + Fixed(100.0 * error.chamfer_l1 / error.diagonal, 2) + "%");
  }
  MontageOptions montage;
  montage.columns = 8;
  montage.caption_scale = 1;
  montage.title =
      "real ShapeNet mesh (grey) | pool isosurface (blue), Chamfer-L1 in % of the diagonal";
  montage.title_scale = 2;
  WritePng(png_path, Compose(cells, captions, montage));
}

}  // namespace caoa
