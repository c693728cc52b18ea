// End to end: a tiny simulated scene, tiny trained networks, `caoa align`'s job function, its
// outputs, the benchmark evaluator; and the failure cases (no instances, a three-point instance,
// a missing CAD model, a corrupt mask file) that must not stop the other objects and scans.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/sem.h"
#include "caoa/dataset/s2c_builder.h"
#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/io/instance_masks.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/box_check_job.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/pipeline/demo.h"
#include "caoa/pipeline/object_size.h"
#include "caoa/pipeline/pose_refinement.h"
#include "caoa/pipeline/segment_job.h"
#include "caoa/pipeline/viewer_script.h"
#include "caoa/render/color.h"
#include "caoa/render/image.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/testing/testing.h"
#include "caoa/testing/tiny_models.h"
#include "caoa/testing/tiny_world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/sha256.h"

namespace caoa {
namespace {

// One tiny world (two scenes) and tiny trained models for the whole binary.
class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Progress::SetEnabled(false);
    dir_ = new ScopedTempDir();
    TinyWorldOptions world;
    world.world_dir = dir_->File("world");
    world.dataset_dir = dir_->File("dataset");
    BuildTinyWorldAndDataset(world);
    TinyModelOptions models;
    models.dataset_dir = dir_->File("dataset");
    models.dataset_name = "tiny";
    models.library = dir_->File("world/shapenet");
    models.out_dir = dir_->File("models");
    TrainTinyModels(models);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static AlignJobOptions Job(const std::string& out) {
    AlignJobOptions job;
    job.scans = ListScanFolders(dir_->File("world/scans"));
    job.library = dir_->File("world/shapenet");
    job.models_dir = dir_->File("models");
    job.out_dir = out;
    job.aligner.num_threads = 1;
    job.aligner.cache_dir = JoinPaths(out, "cache");
    return job;
  }

  static ScopedTempDir* dir_;
};

ScopedTempDir* PipelineTest::dir_ = nullptr;

// `caoa demo`'s alignment half on any world folder: the ground-truth-mask row scored against the
// world's annotation, benchmark.json written, no segmenter row unless a segmenter is given.
TEST_F(PipelineTest, DemoJobAlignsAWorldFolderAndScoresIt) {
  ScopedTempDir out;
  DemoOptions options;
  options.work_dir = out.path();
  options.models_dir = dir_->File("models");
  options.num_threads = 1;
  const DemoResult result = RunDemoJob(options, dir_->File("world"));
  int annotated = 0;
  for (const ScanAnnotation& scan :
       ReadFullAnnotations(dir_->File("world/scan2cad/full_annotations.json"))) {
    annotated += static_cast<int>(scan.aligned_models.size());
  }
  EXPECT_EQ(result.benchmark.Total(), annotated);
  EXPECT_NE(result.table.find("CAOA, ground-truth masks"), std::string::npos) << result.table;
  EXPECT_EQ(result.table.find("segmenter"), std::string::npos) << result.table;
  EXPECT_TRUE(FileExists(result.render_path)) << result.render_path;
  if (*ViewerScriptText() != '\0') {
    EXPECT_TRUE(FileExists(result.viewer_path)) << result.viewer_path;
  } else {
    EXPECT_TRUE(result.viewer_path.empty());
    EXPECT_FALSE(result.viewer_note.empty());
  }
  EXPECT_EQ(ReadFileToString(out.File("benchmark.json")),
            BenchmarkResultToJson(result.benchmark, BenchmarkOptions()));
  options.work_dir.clear();
  EXPECT_THROW(RunDemoJob(options, dir_->File("world")), InputError);
}

// `caoa eval-boxes`' job: three variants of one scan, each scored box by box, in boxes.md.
TEST_F(PipelineTest, BoxCheckJobScoresThreeVariantsOfAScan) {
  ScopedTempDir out;
  const std::string scan = ListScanFolders(dir_->File("world/scans")).front();
  BoxCheckOptions options;
  options.scan = scan;
  options.annotation =
      dir_->File("world/s2c_completion/per_scene/s2c_v2_completion_" + Basename(scan) + ".json");
  options.library = dir_->File("world/shapenet");
  options.models_dir = dir_->File("models");
  options.out_dir = out.path();
  options.num_threads = 1;
  const BoxCheckReport report = RunBoxCheckJob(options);
  ASSERT_EQ(report.variants.size(), 3u);
  EXPECT_EQ(report.report_path, out.File("boxes.md"));
  const std::string markdown = ReadFileToString(report.report_path);
  for (const BoxCheckVariant& variant : report.variants) {
    EXPECT_GT(variant.boxes.with_instance, 0) << variant.name;
    EXPECT_NE(markdown.find("## " + variant.name + "\n\n" + variant.boxes.ToMarkdown()),
              std::string::npos)
        << markdown;
  }
  EXPECT_TRUE(DirectoryExists(out.File("variant_001/scans/" + Basename(scan))));
}

TEST_F(PipelineTest, AlignsTinyScenesWritesEveryOutputAndScoresThem) {
  ScopedTempDir out;
  const AlignJobReport report = RunAlignJob(Job(out.path()));
  EXPECT_TRUE(report.failures.empty()) << report.Summary();
  EXPECT_EQ(report.aligned_scans, 2);
  ASSERT_GT(report.objects_aligned, 0);

  const std::vector<ScanAnnotation> annotations =
      ReadFullAnnotations(dir_->File("world/scan2cad/full_annotations.json"));
  int total_rows = 0;
  for (const ScanAnnotation& scan : annotations) {
    const std::string scan_dir = out.File("scans/" + scan.id_scan);
    const Json alignment = ReadJsonFile(JoinPaths(scan_dir, "alignment.json"));
    const std::vector<PredictionRow> rows =
        ReadPredictionCsv(out.File("predictions/" + scan.id_scan + ".csv"));
    ASSERT_EQ(rows.size(), alignment["objects"].size());
    total_rows += static_cast<int>(rows.size());
    for (const Json& object : alignment["objects"]) {
      EXPECT_EQ(object["catid_cad"].get<std::string>().size(), 8u);
      EXPECT_EQ(object["scan_from_cad"]["rotation"].size(), 4u);
      const std::string completed =
          JoinPaths(scan_dir, "completed/instance_" +
                                  std::to_string(object["instance_id"].get<int>()) + ".ply");
      EXPECT_EQ(ReadPlyPointCloud(completed).size(), 256u);  // The tiny CAPCM's output size.
    }
    const Image render = ReadPng(JoinPaths(scan_dir, "render.png"));
    EXPECT_GT(render.width(), 1000);
    // The room fills its panel, in width or height: the first panel, 640 x 480 at (10, 70) below
    // the title (27 + 10 px) and the caption (18 + 5 px), see Compose.
    int min_x = 640, max_x = -1, min_y = 480, max_y = -1;
    for (int y = 0; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) {
        if (render.At(10 + x, 70 + y) == colors::kWhite) continue;
        min_x = std::min(min_x, x), max_x = std::max(max_x, x);
        min_y = std::min(min_y, y), max_y = std::max(max_y, y);
      }
    }
    EXPECT_TRUE(max_x - min_x > 0.85 * 640 || max_y - min_y > 0.85 * 480)
        << "room spans " << min_x << ".." << max_x << " x " << min_y << ".." << max_y;
    // Below the panels the per-object strip (150 px pictures), then the legend with a 14 x 14
    // swatch of each object's colour at its left edge.
    const int below_panels = 70 + 480 + 10;
    ASSERT_GT(render.height(), below_panels + 150);
    if (!alignment["objects"].empty()) {
      const auto swatch_at = [&](int x0, int y0) {
        for (int y = y0; y < y0 + 14; ++y) {
          for (int x = x0; x < x0 + 14; ++x) {
            if (render.At(x, y) != PaletteColor(0)) return false;
          }
        }
        return true;
      };
      bool swatch = false;
      for (int y = below_panels; y + 14 <= render.height() && !swatch; ++y) {
        for (int x = 0; x < 30 && !swatch; ++x) swatch = swatch_at(x, y);
      }
      EXPECT_TRUE(swatch) << "no legend swatch of object #0";
    }
    EXPECT_GT(ReadPlyMesh(JoinPaths(scan_dir, "aligned_cad.ply")).NumFaces(), 0u);
  }
  EXPECT_EQ(total_rows, report.objects_aligned);

  // The evaluator reads what `caoa align` wrote; every GT model is counted once.
  const BenchmarkResult result = EvaluateBenchmark(
      annotations, ReadCadAppearances(dir_->File("world/scan2cad/cad_appearances.json")),
      ReadPredictionFolder(out.File("predictions")));
  EXPECT_EQ(result.NumScans(), 2);
  EXPECT_EQ(result.num_predictions, total_rows);
  int annotated = 0;
  for (const ScanAnnotation& scan : annotations) annotated += scan.aligned_models.size();
  EXPECT_EQ(result.Total(), annotated);
  EXPECT_GE(result.InstanceAverage(), 0.0);

  // The same job again is deterministic, and --resume keeps finished scans.
  ScopedTempDir again;
  RunAlignJob(Job(again.path()));
  for (const ScanAnnotation& scan : annotations) {
    EXPECT_EQ(ReadFileToString(out.File("predictions/" + scan.id_scan + ".csv")),
              ReadFileToString(again.File("predictions/" + scan.id_scan + ".csv")));
  }
  AlignJobOptions resume = Job(again.path());
  resume.resume = true;
  EXPECT_EQ(RunAlignJob(resume).resumed_scans, 2);
}

// --resume keeps a scan only when its alignment.json records the settings of this run, with its
// counts; a scan aligned with other settings, or by an older caoa that recorded none, is aligned
// again (and then kept by the next run with the same settings).
TEST_F(PipelineTest, ResumeRedoesScansAlignedWithOtherSettingsAndKeepsCounts) {
  ScopedTempDir out;
  AlignJobOptions job = Job(out.path());
  job.outputs.write_render = false;
  job.aligner.fit_candidates = 1;
  const AlignJobReport first = RunAlignJob(job);
  ASSERT_TRUE(first.failures.empty()) << first.Summary();
  ASSERT_GT(first.objects_aligned, 0);

  job.resume = true;
  const AlignJobReport kept = RunAlignJob(job);
  EXPECT_EQ(kept.resumed_scans, 2);
  EXPECT_EQ(kept.objects_aligned, first.objects_aligned);
  EXPECT_EQ(kept.objects_skipped, first.objects_skipped);
  const Json summary = ReadJsonFile(out.File("summary.json"));
  EXPECT_EQ(summary["objects_aligned"].get<int>(), first.objects_aligned);
  int summary_objects = 0;
  for (const Json& scan : summary["scans"]) {
    EXPECT_EQ(scan["status"], "kept");
    summary_objects += scan["objects"].get<int>();
  }
  EXPECT_EQ(summary_objects, first.objects_aligned);

  AlignJobOptions other = job;
  other.aligner.refine_pose = false;
  const AlignJobReport redone = RunAlignJob(other);
  EXPECT_EQ(redone.resumed_scans, 0);
  EXPECT_EQ(redone.aligned_scans, 2);
  const std::string scan_id = Basename(job.scans[0]);
  const std::string json_path = out.File("scans/" + scan_id + "/alignment.json");
  Json alignment = ReadJsonFile(json_path);
  EXPECT_EQ(alignment["settings"]["refine"], false);
  EXPECT_EQ(alignment["settings"]["candidate_models"], "whole library");
  EXPECT_EQ(RunAlignJob(other).resumed_scans, 2);

  alignment.erase("settings");
  WriteJsonFile(json_path, alignment);
  EXPECT_EQ(RunAlignJob(other).resumed_scans, 1);
  EXPECT_TRUE(ReadJsonFile(json_path).contains("settings"));
}

// The library embedding caches are keyed on the mesh content: with every model's mesh file
// replaced by another model's of its synset (ids that now name other meshes), a run with the old
// cache writes the CSV of a fresh run without it.
TEST_F(PipelineTest, EmbeddingCachesFollowTheMeshContentNotTheModelId) {
  ScopedTempDir library, out;
  std::filesystem::copy(dir_->File("world/shapenet"), library.path(),
                        std::filesystem::copy_options::recursive);
  AlignJobOptions job = Job(out.File("before"));
  job.scans = {job.scans[0]};
  job.library = library.path();
  job.outputs.write_render = false;
  job.aligner.cache_dir = out.File("cache");
  ASSERT_TRUE(RunAlignJob(job).failures.empty());
  ASSERT_TRUE(FileExists(out.File("cache/retrieval_embeddings.bin")));

  // Rotate the mesh files within each synset.
  const CadPool pool(library.path());
  std::map<std::string, std::vector<std::string>> files_of_synset;
  for (const std::string& key : pool.KeysOfSynsets({"*"})) {
    files_of_synset[pool.Entry(key).synset].push_back(pool.Entry(key).obj_path);
  }
  int rotated = 0;
  for (const auto& [synset, files] : files_of_synset) {
    if (files.size() < 2) continue;
    const std::string first = ReadFileToString(files[0]);
    for (size_t i = 0; i + 1 < files.size(); ++i) {
      WriteTestFile(files[i], ReadFileToString(files[i + 1]));
    }
    WriteTestFile(files.back(), first);
    rotated += static_cast<int>(files.size());
  }
  ASSERT_GT(rotated, 0);

  job.out_dir = out.File("cached");
  ASSERT_TRUE(RunAlignJob(job).failures.empty());
  AlignJobOptions fresh = job;
  fresh.out_dir = out.File("fresh");
  fresh.aligner.cache_dir = "";
  ASSERT_TRUE(RunAlignJob(fresh).failures.empty());
  const std::string csv = "predictions/" + Basename(job.scans[0]) + ".csv";
  EXPECT_EQ(ReadFileToString(out.File("cached/" + csv)),
            ReadFileToString(out.File("fresh/" + csv)));
  // The cache now holds the embeddings of the new contents under the same ids.
  const EmbeddingCache cache = EmbeddingCache::Load(out.File("cache/retrieval_embeddings.bin"));
  const std::string key = pool.KeysOfSynsets({"*"}).front();
  EXPECT_TRUE(cache.Contains(key + "@" + Sha256OfFile(pool.Entry(key).obj_path)));
}

// --cad-appearances takes the annotations the counts derive from, as `caoa eval` does; a scan
// it lacks is aligned against the whole library, with a warning in the summary.
TEST_F(PipelineTest, CadAppearancesFromAnnotationsAndScansTheyLack) {
  const CadAppearances counts =
      ReadCadAppearances(dir_->File("world/scan2cad/cad_appearances.json"));
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(ReadCandidateAppearances(dir_->File("world/scan2cad/cad_appearances.json")), counts);
  EXPECT_EQ(ReadCandidateAppearances(dir_->File("world/scan2cad/full_annotations.json")), counts);
  EXPECT_EQ(ReadCandidateAppearances(dir_->File("world/s2c_completion/per_scene")), counts);
  // One per-scene file: the counts of its scan.
  const std::vector<std::string> per_scene =
      ListFiles(dir_->File("world/s2c_completion/per_scene"), ".json");
  ASSERT_FALSE(per_scene.empty());
  const CadAppearances one = ReadCandidateAppearances(per_scene.front());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.begin()->second, counts.at(one.begin()->first));

  ScopedTempDir out;
  CadAppearances first_only;
  first_only[counts.begin()->first] = counts.begin()->second;
  WriteCadAppearances(out.File("first_only.json"), first_only);
  WriteTestFile(out.File("empty.json"), "{}");
  for (const std::string name : {"first_only.json", "empty.json"}) {
    AlignJobOptions job = Job(out.File("align_" + name));
    job.cad_appearances = out.File(name);
    job.outputs.write_render = false;
    job.aligner.fit_candidates = 1;
    job.aligner.refine_pose = false;
    const AlignJobReport report = RunAlignJob(job);
    ASSERT_TRUE(report.failures.empty()) << report.Summary();
    const Json summary = ReadJsonFile(JoinPaths(job.out_dir, "summary.json"));
    for (const Json& scan : summary["scans"]) {
      const bool listed = first_only.count(scan["scan_id"]) > 0 && name == "first_only.json";
      EXPECT_EQ(scan.contains("warning"), !listed) << name << ": " << scan.dump();
      if (!listed) {
        EXPECT_NE(scan["warning"].get<std::string>().find("whole library"), std::string::npos);
      }
    }
  }
}

// A scan given as its _vh_clean_2.ply inside a ScanNet folder is read with the segs and the
// aggregation beside it, as the folder is; a PLY under another name is a mesh alone.
TEST_F(PipelineTest, APlyPathReadsTheScanNetFilesBesideIt) {
  const std::string folder = ListScanFolders(dir_->File("world/scans"))[0];
  const std::string id = Basename(folder);
  const ScanNetScene from_folder = ReadScanInput(folder);
  const ScanNetScene from_ply = ReadScanInput(JoinPaths(folder, id + "_vh_clean_2.ply"));
  EXPECT_EQ(from_ply.scene_id, id);
  ASSERT_FALSE(from_folder.instances.instances.empty());
  EXPECT_EQ(from_ply.segmentation.seg_indices, from_folder.segmentation.seg_indices);
  EXPECT_EQ(from_ply.instances.vertex_instance, from_folder.instances.vertex_instance);
  ScopedTempDir dir;
  std::filesystem::copy_file(JoinPaths(folder, id + "_vh_clean_2.ply"), dir.File("room.ply"));
  const ScanNetScene bare = ReadScanInput(dir.File("room.ply"));
  EXPECT_EQ(bare.scene_id, "room");
  EXPECT_TRUE(bare.segmentation.seg_indices.empty());
  EXPECT_TRUE(bare.instances.instances.empty());
}

std::string ShippedSegmenter() {
  return std::string(CAOA_SOURCE_DIR) + "/models/segmenter/segmenter.json";
}

// `caoa segment` goes on past a bad scan and reports it; --resume keeps the scans an earlier run
// wrote with the same model (their counts too) and segments the others; with another model file
// every scan is segmented again.
TEST_F(PipelineTest, SegmentJobGoesOnPastABadScanAndResumes) {
  ScopedTempDir dir;
  const std::vector<std::string> scans = ListScanFolders(dir_->File("world/scans"));
  CreateDirectories(dir.File("scene0999_00"));
  WriteTestFile(dir.File("scene0999_00/scene0999_00_vh_clean_2.ply"), "ply\nbroken\n");
  SegmentJobOptions job;
  job.scans = {scans[0], dir.File("scene0999_00"), scans[1]};
  job.segmenter = ShippedSegmenter();
  job.out_dir = dir.File("out");
  const SegmentJobReport first = RunSegmentJob(job);
  ASSERT_EQ(first.failures.size(), 1u) << first.Summary();
  EXPECT_EQ(first.failures[0].first, "scene0999_00");
  EXPECT_NE(first.failures[0].second.find("scene0999_00_vh_clean_2.ply"), std::string::npos);
  EXPECT_EQ(first.written_scans, 2);
  int listed = 0;
  for (const std::string& scan : scans) {
    const ScanNetScene scene = ReadScanInput(scan);
    listed += static_cast<int>(ReadInstancePredictions(dir.File("out/" + scene.scene_id + ".txt"),
                                                       scene.mesh.NumVertices())
                                   .size());
  }
  EXPECT_EQ(listed, first.instances);
  EXPECT_GT(listed, 0);

  job.resume = true;
  const SegmentJobReport resumed = RunSegmentJob(job);
  EXPECT_EQ(resumed.resumed_scans, 2);
  EXPECT_EQ(resumed.failures.size(), 1u);
  EXPECT_EQ(resumed.instances, first.instances);

  WriteTestFile(dir.File("same_forest_other_file.json"),
                ReadFileToString(ShippedSegmenter()) + "\n");
  job.segmenter = dir.File("same_forest_other_file.json");
  const SegmentJobReport again = RunSegmentJob(job);
  EXPECT_EQ(again.resumed_scans, 0);
  EXPECT_EQ(again.written_scans, 2);
  EXPECT_EQ(again.instances, first.instances);
}

TEST_F(PipelineTest, ModelsStayWithinTheScansAppearanceCounts) {
  // Each scan's cad_appearances with every count cut to one: several objects of one category
  // then compete for the listed models, and no model may be predicted more often than listed
  // (the benchmark skips the extra predictions).
  const CadAppearances full = ReadCadAppearances(dir_->File("world/scan2cad/cad_appearances.json"));
  CadAppearances single = full;
  for (auto& [scan, models] : single) {
    for (auto& [key, count] : models) count = 1;
  }
  ScopedTempDir out;
  WriteCadAppearances(out.File("single_appearances.json"), single);
  for (const int fit_candidates : {1, 3}) {
    AlignJobOptions job = Job(out.File("align_" + std::to_string(fit_candidates)));
    job.cad_appearances = out.File("single_appearances.json");
    job.aligner.fit_candidates = fit_candidates;
    job.outputs.write_render = false;
    const AlignJobReport report = RunAlignJob(job);
    ASSERT_TRUE(report.failures.empty()) << report.Summary();
    int objects = 0, contested_categories = 0;
    for (const auto& [scan, models] : single) {
      std::map<std::string, int> category_slots, used;
      for (const auto& [key, count] : models) ++category_slots[key.substr(0, key.find('_'))];
      std::map<std::string, int> category_objects;
      const std::vector<PredictionRow> rows =
          ReadPredictionCsv(JoinPaths(job.out_dir, "predictions/" + scan + ".csv"));
      for (const PredictionRow& row : rows) {
        ++used[row.catid_cad + "_" + row.id_cad];
        ++category_objects[row.catid_cad];
      }
      objects += static_cast<int>(rows.size());
      for (const auto& [category, count] : category_objects) {
        if (count >= 2 && count <= category_slots[category]) ++contested_categories;
      }
      for (const auto& [key, count] : used) {
        const std::string category = key.substr(0, key.find('_'));
        // Beyond the count only when the category has more objects than listed models.
        if (category_objects[category] <= category_slots[category]) {
          EXPECT_LE(count, 1) << scan << " " << key << " (fit candidates " << fit_candidates << ")";
        }
      }
    }
    EXPECT_GT(objects, 0);
    EXPECT_GT(contested_categories, 0) << "no category with two objects and two listed models";
    const Json alignment =
        ReadJsonFile(JoinPaths(job.out_dir, "scans/" + single.begin()->first + "/alignment.json"));
    for (const Json& object : alignment["objects"]) {
      EXPECT_LE(object["models_tried"].get<int>(), fit_candidates);
      EXPECT_GE(object["models_tried"].get<int>(), 1);
    }
  }
}

// Masks with a category ranking (what the built-in segmenter gives): the ground-truth masks, each
// ranked with a category the scan has no model of first and its own below the runner-up ratio.
// With the scan's candidate models the aligner takes the object's own category (the most
// probable one the scan has); without them, only the top category's models.
TEST_F(PipelineTest, RankedCategoriesAreRedrawnAmongTheScansModels) {
  const CadAppearances appearances =
      ReadCadAppearances(dir_->File("world/scan2cad/cad_appearances.json"));
  const CadPool library(dir_->File("world/shapenet"));
  std::set<std::string> library_synsets;
  for (const std::string& key : library.KeysOfSynsets({"*"})) {
    library_synsets.insert(library.Entry(key).synset);
  }
  std::map<std::string, std::set<std::string>> present;
  std::map<std::string, std::string> absent;  // A library synset the scan has no model of.
  for (const auto& [scan, models] : appearances) {
    for (const auto& [key, count] : models) present[scan].insert(key.substr(0, key.find('_')));
    for (const std::string& synset : library_synsets) {
      if (!present[scan].count(synset)) absent[scan] = synset;
    }
    ASSERT_FALSE(absent[scan].empty()) << scan << " has every category of the library";
  }
  // Scan -> instance -> its own synset (ground truth), for objects whose own synset is present.
  std::map<std::string, std::map<int, std::string>> own_synset;
  // 0.1 < 0.3 x 0.6: the object's own category is no runner-up of the absent one.
  const auto ranked_masks = [&](const ScanNetScene& scene) {
    ScanObjects objects = ObjectsFromAggregation(scene.instances);
    for (ScanObject& object : objects.objects) {
      const std::string own = object.candidate_synsets.front();
      if (present[scene.scene_id].count(own)) {
        own_synset[scene.scene_id][object.instance_id] = own;
      }
      object.ranking.synsets = {{absent[scene.scene_id], 0.6}, {own, 0.1}};
      object.ranking.none_probability = 0.05;
      object.candidate_synsets = object.ranking.Candidates();
    }
    return objects;
  };
  // Scan -> instance -> the synset of its aligned model.
  const auto aligned_synsets = [&](const AlignJobOptions& job) {
    const AlignJobReport report = RunAlignJob(job);
    EXPECT_TRUE(report.failures.empty()) << report.Summary();
    std::map<std::string, std::map<int, std::string>> synsets;
    for (const auto& [scan, models] : appearances) {
      const Json alignment =
          ReadJsonFile(JoinPaths(job.out_dir, "scans/" + scan + "/alignment.json"));
      for (const Json& object : alignment["objects"]) {
        synsets[scan][object["instance_id"].get<int>()] = object["catid_cad"].get<std::string>();
      }
    }
    return synsets;
  };
  ScopedTempDir out;
  AlignJobOptions job = Job(out.File("with_appearances"));
  job.masks = MaskSource::kSegmenter;
  job.segment = ranked_masks;
  job.outputs.write_render = false;
  job.cad_appearances = dir_->File("world/scan2cad/cad_appearances.json");
  const auto with_appearances = aligned_synsets(job);
  int objects = 0;
  for (const auto& [scan, instances] : own_synset) {
    for (const auto& [instance, synset] : instances) {
      ASSERT_TRUE(with_appearances.at(scan).count(instance)) << scan << " " << instance;
      EXPECT_EQ(with_appearances.at(scan).at(instance), synset) << scan << " " << instance;
      ++objects;
    }
  }
  EXPECT_GT(objects, 0);

  AlignJobOptions unrestricted = job;
  unrestricted.out_dir = out.File("without_appearances");
  unrestricted.aligner.cache_dir = JoinPaths(unrestricted.out_dir, "cache");
  unrestricted.cad_appearances.clear();
  objects = 0;
  for (const auto& [scan, instances] : aligned_synsets(unrestricted)) {
    for (const auto& [instance, synset] : instances) {
      EXPECT_EQ(synset, absent.at(scan)) << scan << " " << instance;
      ++objects;
    }
  }
  EXPECT_GT(objects, 0);
}

// A fallback (a cluster the segmenter takes for no CAD object) is aligned for a model slot the
// other objects leave unclaimed, after them; when every slot of its categories is claimed, when
// switched off, or without the scan's counts, it is skipped.
TEST_F(PipelineTest, FallbacksTakeOnlyUnclaimedModelSlots) {
  const std::string appearances_path = dir_->File("world/scan2cad/cad_appearances.json");
  const CadAppearances appearances = ReadCadAppearances(appearances_path);
  // Every ground-truth object ranked with its own category; the first object with a category of
  // the scan is the fallback, and with `claimed` a regular copy of it comes too.
  std::map<std::string, int> fallback_of_scan;
  const auto masks = [&](bool claimed) {
    return [&, claimed](const ScanNetScene& scene) {
      std::set<std::string> present;
      for (const auto& [key, count] : appearances.at(scene.scene_id)) {
        present.insert(key.substr(0, key.find('_')));
      }
      ScanObjects objects = ObjectsFromAggregation(scene.instances);
      ScanObjects ranked;
      bool fallback_chosen = false;
      for (ScanObject object : objects.objects) {
        const std::string own = object.candidate_synsets.front();
        object.ranking.synsets = {{own, 0.9}};
        if (!fallback_chosen && present.count(own)) {
          fallback_chosen = true;
          fallback_of_scan[scene.scene_id] = object.instance_id;
          if (claimed) {
            ScanObject copy = object;
            copy.instance_id += 1000;
            ranked.objects.push_back(copy);
          }
          object.fallback = true;
        }
        ranked.objects.push_back(object);
      }
      return ranked;
    };
  };
  // Scan -> (instance, fallback flag) of the aligned objects in output order, and the skip reason
  // of each scan's fallback.
  struct Outcome {
    std::map<std::string, std::vector<std::pair<int, bool>>> aligned;
    std::map<std::string, std::string> fallback_skipped;
  };
  ScopedTempDir out;
  const auto run = [&](const std::string& name, bool claimed, bool with_counts, bool fill) {
    AlignJobOptions job = Job(out.File(name));
    job.masks = MaskSource::kSegmenter;
    job.segment = masks(claimed);
    job.outputs.write_render = false;
    if (with_counts) job.cad_appearances = appearances_path;
    job.aligner.fill_unclaimed_models = fill;
    const AlignJobReport report = RunAlignJob(job);
    EXPECT_TRUE(report.failures.empty()) << report.Summary();
    Outcome outcome;
    for (const auto& [scan, models] : appearances) {
      const Json alignment =
          ReadJsonFile(JoinPaths(job.out_dir, "scans/" + scan + "/alignment.json"));
      for (const Json& object : alignment["objects"]) {
        outcome.aligned[scan].emplace_back(object["instance_id"].get<int>(),
                                           object["fallback"].get<bool>());
      }
      for (const Json& skipped : alignment["skipped"]) {
        if (skipped["instance_id"].get<int>() == fallback_of_scan[scan]) {
          outcome.fallback_skipped[scan] = skipped["reason"].get<std::string>();
        }
      }
    }
    return outcome;
  };

  Outcome unclaimed = run("unclaimed", false, true, true);
  int fallbacks_aligned = 0;
  for (const auto& [scan, aligned] : unclaimed.aligned) {
    bool seen_fallback = false;
    for (const auto& [instance, fallback] : aligned) {
      EXPECT_EQ(fallback, instance == fallback_of_scan[scan]) << scan << " " << instance;
      if (fallback) ++fallbacks_aligned;
      EXPECT_TRUE(fallback || !seen_fallback) << scan << ": fallbacks come after the others";
      seen_fallback = seen_fallback || fallback;
    }
  }
  EXPECT_GT(fallbacks_aligned, 0);

  Outcome claimed = run("claimed", true, true, true);
  for (const auto& [scan, instance] : fallback_of_scan) {
    for (const auto& [aligned, fallback] : claimed.aligned[scan]) {
      EXPECT_FALSE(fallback) << scan << " " << aligned;
    }
    EXPECT_NE(claimed.fallback_skipped[scan].find("no CAD object"), std::string::npos) << scan;
  }
  for (const auto& [with_counts, fill] : {std::pair(true, false), std::pair(false, true)}) {
    Outcome skipped = run(StrCat("off_", with_counts, fill), false, with_counts, fill);
    for (const auto& [scan, instance] : fallback_of_scan) {
      for (const auto& [aligned, fallback] : skipped.aligned[scan]) EXPECT_FALSE(fallback);
      EXPECT_NE(skipped.fallback_skipped[scan].find("no CAD object"), std::string::npos) << scan;
    }
  }
}

TEST_F(PipelineTest, AblationsAndShardsUseTheirOwnWeightsAndScans) {
  ScopedTempDir out;
  AlignJobOptions job = Job(out.path());
  job.aligner.use_completion = false;
  job.aligner.use_sem = false;
  job.shard = ParseShard("1/2");
  job.outputs.write_render = false;
  const AlignJobReport report = RunAlignJob(job);
  EXPECT_EQ(report.scans, 1);
  EXPECT_TRUE(FileExists(out.File("summary.1-of-2.json")));
  const std::vector<std::string> csvs = ListFiles(out.File("predictions"), ".csv");
  ASSERT_EQ(csvs.size(), 1u);
  // Without completion there are no completed point clouds.
  const std::string scan = Stem(csvs[0]);
  EXPECT_FALSE(DirectoryExists(out.File("scans/" + scan + "/completed")));

  // A configuration whose weights are missing is refused, naming the file.
  AlignJobOptions missing = Job(out.File("missing"));
  missing.aligner.use_completion = false;  // ocam_no_completion.pt (with SEM) is not there.
  try {
    RunAlignJob(missing);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("ocam_no_completion.pt"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(AlignerOptions().FilesIn("m").ocam, "m/ocam.pt");
}

// The aligner takes OCAM's backbone from the weights file: a models folder whose ocam.pt holds a
// sparse (MinkowskiFCNN) OCAM aligns the scans as the dense one does. (Its weights are freshly
// initialised, not trained: the test is of the loading and batching path, not of the poses.)
TEST_F(PipelineTest, AnOcamWithTheSparseBackboneIsPickedFromItsWeightsFile) {
  ScopedTempDir out;
  const std::string models = out.File("models");
  std::filesystem::copy(dir_->File("models"), models);
  OcamOptions sparse;
  sparse.backbone = "sparse";
  sparse.feature_dim = 32;
  sparse.head_hidden = 32;
  sparse.sem_dim = SymmetryEncoder::Load(JoinPaths(models, "sem.pt")).options().embedding_dim;
  AlignmentNet(sparse, 5).Save(JoinPaths(models, "ocam.pt"));
  AlignJobOptions job = Job(out.File("run"));
  job.models_dir = models;
  job.outputs.write_render = false;
  const AlignJobReport report = RunAlignJob(job);
  EXPECT_EQ(report.scans, 2);
  EXPECT_TRUE(report.failures.empty());
  EXPECT_GT(report.objects_aligned, 0);
  EXPECT_EQ(AlignmentNet::Load(JoinPaths(models, "ocam.pt")).options().backbone, "sparse");
}

TEST_F(PipelineTest, BadScansAndMasksAreReportedWhileTheOthersAreAligned) {
  ScopedTempDir out, predictions, library;
  const std::vector<std::string> scans = ListScanFolders(dir_->File("world/scans"));
  const ScanNetScene good = ReadScanInput(scans[0]);
  const ScanNetScene bad = ReadScanInput(scans[1]);
  const ScanObjects truth = ObjectsFromAggregation(good.instances);
  ASSERT_FALSE(truth.objects.empty());

  // Scan 0: its real instances as chairs/tables (NYU40 39 = any model) plus a three-point one.
  std::vector<PredictedInstance> instances;
  for (const ScanObject& object : truth.objects) {
    PredictedInstance instance;
    instance.mask_file = "masks/" + good.scene_id + "_" + std::to_string(instances.size()) + ".txt";
    instance.label_id = 39;
    instance.vertices = object.vertices;
    instances.push_back(instance);
  }
  PredictedInstance tiny;
  tiny.mask_file = "masks/" + good.scene_id + "_tiny.txt";
  tiny.label_id = 5;
  tiny.vertices = {0, 1, 2};
  instances.push_back(tiny);
  WriteInstancePredictions(predictions.File(good.scene_id + ".txt"), instances,
                           good.mesh.NumVertices());
  // Scan 1: a corrupt mask file (wrong line count).
  PredictedInstance broken;
  broken.mask_file = "masks/" + bad.scene_id + "_0.txt";
  broken.label_id = 5;
  broken.vertices = {0};
  WriteInstancePredictions(predictions.File(bad.scene_id + ".txt"), {broken},
                           bad.mesh.NumVertices());
  WriteTestFile(predictions.File(broken.mask_file), "1\n0\n");
  // A scan with no instances at all (its mesh as a bare PLY, an empty prediction list).
  WritePlyMesh(out.File("empty_room.ply"), good.mesh);
  WriteTestFile(predictions.File("empty_room.txt"), "");

  // A library copy in which one model's mesh file is unreadable (truncated to garbage).
  std::filesystem::copy(dir_->File("world/shapenet"), library.path(),
                        std::filesystem::copy_options::recursive);
  const std::vector<std::string> keys = CadPool(library.path()).KeysOfSynsets({"*"});
  ASSERT_GT(keys.size(), 2u);
  const CadLibraryEntry victim = CadPool(library.path()).Entry(keys[0]);
  WriteTestFile(victim.obj_path, "v 0 0\nf 1 2 3\n");

  AlignJobOptions job = Job(out.File("aligned"));
  job.scans = {scans[0], scans[1], out.File("empty_room.ply")};
  job.library = library.path();
  job.masks = MaskSource::kPredictions;
  job.predictions_dir = predictions.path();
  const AlignJobReport report = RunAlignJob(job);
  ASSERT_EQ(report.failures.size(), 1u) << report.Summary();
  EXPECT_EQ(report.failures[0].first, bad.scene_id);
  EXPECT_NE(report.failures[0].second.find(broken.mask_file), std::string::npos)
      << report.failures[0].second;
  EXPECT_EQ(report.aligned_scans, 2);

  const Json alignment =
      ReadJsonFile(out.File("aligned/scans/" + good.scene_id + "/alignment.json"));
  EXPECT_EQ(alignment["objects"].size(), truth.objects.size());
  bool tiny_reported = false;
  for (const Json& skipped : alignment["skipped"]) {
    tiny_reported |= skipped["reason"].get<std::string>().find("too few points") == 0;
  }
  EXPECT_TRUE(tiny_reported) << alignment["skipped"].dump();
  for (const Json& object : alignment["objects"]) {
    EXPECT_NE(object["catid_cad"].get<std::string>() + "_" + object["id_cad"].get<std::string>(),
              keys[0]);
  }
  const Json empty = ReadJsonFile(out.File("aligned/scans/empty_room/alignment.json"));
  EXPECT_TRUE(empty["objects"].empty());
  EXPECT_TRUE(ReadPredictionCsv(out.File("aligned/predictions/empty_room.csv")).empty());
  const Json summary = ReadJsonFile(out.File("aligned/summary.json"));
  EXPECT_EQ(summary["failed_scans"].get<int>(), 1);
}

// The pipeline's input-size limit: a scan over --max-scan-vertices is refused with its file and
// the limit named, and before its data is read (a header that declares too many vertices is
// enough, even when the data behind it is missing).
TEST(ReadScanInputTest, RefusesScansOverTheVertexLimit) {
  ScopedTempDir dir;
  TriangleMesh mesh;
  mesh.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0), Vector3f(1, 1, 0)};
  mesh.faces = {Vector3i(0, 1, 3), Vector3i(0, 3, 2)};
  const std::string ply = dir.File("room.ply");
  WritePlyMesh(ply, mesh);
  EXPECT_EQ(ReadScanInput(ply, 4).mesh.NumVertices(), 4u);
  EXPECT_EQ(ReadScanInput(ply).mesh.NumVertices(), 4u);  // The default limit.
  try {
    ReadScanInput(ply, 3);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(ply), std::string::npos) << message;
    EXPECT_NE(message.find("4 vertices, over the limit of 3 (--max-scan-vertices)"),
              std::string::npos)
        << message;
  }
  // A scene folder: the limit names its mesh.
  CreateDirectories(dir.File("scene0001_00"));
  const std::string scene_mesh = dir.File("scene0001_00/scene0001_00_vh_clean_2.ply");
  WritePlyMesh(scene_mesh, mesh);
  EXPECT_EQ(ReadScanInput(dir.File("scene0001_00/"), 4).mesh.NumVertices(), 4u);
  try {
    ReadScanInput(dir.File("scene0001_00"), 2);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(scene_mesh), std::string::npos) << error.what();
  }
  // Only a header (2 billion vertices, no data): the limit answers, not the reader.
  const std::string huge = dir.File("huge.ply");
  WriteTestFile(huge,
                "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                "property float x\nproperty float y\nproperty float z\nend_header\n");
  try {
    ReadScanInput(huge);
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("2000000000 vertices, over the limit of 3000000"),
              std::string::npos)
        << error.what();
  }
  // Within the limit, the same file is the reader's problem (truncated data).
  EXPECT_THROW(ReadScanInput(huge, 3000000000ull), InputError);
  // The option itself must be at least 1.
  AlignJobOptions job;
  job.scans = {ply};
  job.library = dir.path();
  job.models_dir = dir.path();
  job.out_dir = dir.File("out");
  EXPECT_NO_THROW(job.Check());
  job.max_scan_vertices = 0;
  EXPECT_THROW(job.Check(), InputError);
}

// A scan's alignment.json marks it complete for --resume; rewriting the scan's outputs first
// removes the old one, so that an interruption (here: the render cannot be written) leaves the scan
// incomplete instead of vouched for by the previous run.
TEST(SceneOutputsTest, AnInterruptedRewriteLeavesNoAlignmentJson) {
  ScopedTempDir dir;
  CadLibraryOptions library_options;
  library_options.models_per_large_category = 1;
  library_options.models_per_small_category = 1;
  WriteCadLibrary(dir.File("library"), GenerateCadLibrary(library_options));
  CadPool library(dir.File("library"));
  TriangleMesh scan;
  scan.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  scan.faces = {Vector3i(0, 1, 2)};
  SceneAlignment alignment;
  alignment.scan_id = "scene0001_00";
  SceneOutputOptions options;
  options.render_width = 64;
  const SceneOutputPaths paths =
      WriteSceneAlignment(dir.File("out"), alignment, scan, library, "caoa", options);
  ASSERT_TRUE(FileExists(paths.json));
  ASSERT_TRUE(FileExists(paths.render));
  std::filesystem::remove(paths.render);
  CreateDirectories(paths.render);  // The render's final name is taken: its rename fails.
  EXPECT_THROW(WriteSceneAlignment(dir.File("out"), alignment, scan, library, "caoa", options),
               Error);
  EXPECT_FALSE(FileExists(paths.json));
}

TEST(ScanObjectsTest, CategoryCandidatesFollowTheRankingTheSceneAndNone) {
  CategoryRanking ranking;
  ranking.synsets = {{"a", 0.5}, {"b", 0.2}, {"c", 0.1}, {"d", 0.05}};
  ranking.none_probability = 0.15;
  ranking.Check();
  using Synsets = std::vector<std::string>;
  EXPECT_EQ(ranking.Candidates(), (Synsets{"a", "b"}));  // c: 0.1 < 0.3 x 0.5.
  const std::set<std::string> without_a = {"b", "c", "d"};
  EXPECT_EQ(ranking.Candidates(&without_a), (Synsets{"b", "c"}));  // The best present one leads.
  const std::set<std::string> only_d = {"d"};
  EXPECT_TRUE(ranking.Candidates(&only_d).empty());  // 0.05 < the 0.15 of no CAD object.
  EXPECT_EQ(ranking.CandidatesAsObject(&only_d), (Synsets{"d"}));
  ranking.none_probability = 0.04;
  EXPECT_EQ(ranking.Candidates(&only_d), (Synsets{"d"}));
  ranking.runner_up_ratio = 1e-3;
  EXPECT_EQ(ranking.Candidates(), (Synsets{"a", "b", "c"}));  // Three at most.
  ranking.runner_up_ratio = 2.0;
  EXPECT_EQ(ranking.Candidates(), (Synsets{"a"}));
  EXPECT_DOUBLE_EQ(ranking.Probability("c"), 0.1);
  EXPECT_DOUBLE_EQ(ranking.Probability("z"), 0.0);
  CategoryRanking unsorted = ranking;
  std::swap(unsorted.synsets[0], unsorted.synsets[1]);
  EXPECT_THROW(unsorted.Check(), InputError);
  CategoryRanking bad_ratio = ranking;
  bad_ratio.runner_up_ratio = 0.0;
  EXPECT_THROW(bad_ratio.Check(), InputError);
}

TEST(ScanObjectsTest, LabelsAndClassIdsMapToCadSynsets) {
  EXPECT_EQ(SynsetsForLabel("Office Chair"), std::vector<std::string>{"03001627"});
  EXPECT_TRUE(SynsetsForLabel("pillow").empty());
  EXPECT_EQ(SynsetsForNyu40(39), std::vector<std::string>{"*"});
  EXPECT_TRUE(SynsetsForNyu40(1).empty());
  Points scan = {{0, 0, 0}, {0.1f, 0, 0}, {0.5f, 0, 0}, {3, 0, 0}};
  Points object, context;
  ExtractObjectAndContext(scan, {0, 1, 1}, 1.0f, &object, &context);
  EXPECT_EQ(object.size(), 2u);   // The duplicate index counts once.
  EXPECT_EQ(context.size(), 1u);  // 0.5 m is inside the grown box, 3 m is not.
  EXPECT_THROW(ExtractObjectAndContext(scan, {7}, 1.0f, &object, &context), Error);
}

// The real scene0000_00 given as its PLY is read with its segs and aggregation (the segmenter then
// sees the over-segmentation, as from the folder); a copy without the aggregation is a ScanNet
// test scan, read with its segs and segmented the same way.
TEST(RealScanTest, PlyPathAndATestScanWithoutAggregation) {
  CAOA_REQUIRE_REAL_DATA();
  Progress::SetEnabled(false);
  const std::string real = RealDataDir() + "/scannet/scene0000_00";
  const ScanNetScene from_ply = ReadScanInput(real + "/scene0000_00_vh_clean_2.ply");
  EXPECT_EQ(from_ply.scene_id, "scene0000_00");
  EXPECT_EQ(from_ply.aggregation.seg_groups.size(), 55u);
  EXPECT_NE(OverSegmentationOf(from_ply), nullptr);

  ScopedTempDir dir;
  CreateDirectories(dir.File("test_scans/scene0000_00"));
  for (const std::string name :
       {"scene0000_00_vh_clean_2.ply", "scene0000_00_vh_clean_2.0.010000.segs.json"}) {
    std::filesystem::copy_file(real + "/" + name, dir.File("test_scans/scene0000_00/" + name));
  }
  const ScanNetScene test_scan = ReadScanInput(dir.File("test_scans/scene0000_00"));
  EXPECT_TRUE(test_scan.instances.instances.empty());
  ASSERT_NE(OverSegmentationOf(test_scan), nullptr);

  SegmentJobOptions job;
  job.segmenter = ShippedSegmenter();
  job.scans = {real + "/scene0000_00_vh_clean_2.ply"};
  job.out_dir = dir.File("from_ply");
  const SegmentJobReport from_ply_report = RunSegmentJob(job);
  job.scans = {dir.File("test_scans/scene0000_00")};
  job.out_dir = dir.File("test_scan");
  const SegmentJobReport test_scan_report = RunSegmentJob(job);
  job.scans = {real};
  job.out_dir = dir.File("folder");
  const SegmentJobReport folder_report = RunSegmentJob(job);
  ASSERT_TRUE(test_scan_report.failures.empty()) << test_scan_report.Summary();
  ASSERT_TRUE(from_ply_report.failures.empty()) << from_ply_report.Summary();
  EXPECT_GT(folder_report.instances, 0);
  EXPECT_EQ(from_ply_report.instances, folder_report.instances);
  EXPECT_EQ(test_scan_report.instances, folder_report.instances);
}

// --cad-appearances from the real S2C-Completion folder derives the real cad_appearances.json
// (each scan's entry equals the CAD counts of its per-scene file: ../shared/data/real/README.md).
TEST(RealScanTest, CadAppearancesDerivedFromTheRealS2cFolderEqualTheRealFile) {
  CAOA_REQUIRE_REAL_DATA();
  const CadAppearances file =
      ReadCandidateAppearances(RealDataDir() + "/scan2cad/cad_appearances.json");
  EXPECT_EQ(file.size(), 1505u);
  EXPECT_EQ(ReadCandidateAppearances(RealDataDir() + "/s2c_completion/per_scene"), file);
}

// The size rule: a ShapeNet-normalised model (box diagonal 1) posed at its category's sizes is
// plausible, the segmenter failures of the real scan (a table 8.7 times its model, a trash bin
// 5.7 times, a chair 2.3 m tall) are not; on the real S2C-Completion annotation almost every model
// is plausible.
TEST(ObjectSizeTest, ImplausibleSizesForTheCategoryAreNamed) {
  const Vector3f unit_box = Vector3f(0.8f, 0.45f, 0.4f).normalized() * 0.5f;
  EXPECT_NEAR(PosedDiagonal(unit_box, Eigen::Vector3d::Ones()), 1.0, 1e-6);
  EXPECT_EQ(ImplausibleSizeReason("04379243", unit_box, Eigen::Vector3d::Constant(1.6)), "");
  EXPECT_EQ(ImplausibleSizeReason("03001627", unit_box, Eigen::Vector3d::Constant(1.1)), "");
  EXPECT_EQ(ImplausibleSizeReason("02747177", unit_box, Eigen::Vector3d::Constant(0.6)), "");
  const std::string table =
      ImplausibleSizeReason("04379243", unit_box, Eigen::Vector3d::Constant(8.7));
  EXPECT_NE(table.find("implausible size for a table"), std::string::npos) << table;
  EXPECT_NE(table.find("8.70 m, outside [0.32, 5.73] m"), std::string::npos) << table;
  EXPECT_NE(ImplausibleSizeReason("02747177", unit_box, Eigen::Vector3d::Constant(5.7)), "");
  EXPECT_NE(ImplausibleSizeReason("03001627", unit_box, Eigen::Vector3d(1.0, 5.0, 1.0)),
            "");  // 2.3 m tall.
  EXPECT_NE(ImplausibleSizeReason("03001627", unit_box, Eigen::Vector3d::Constant(0.2)), "");
  // Unknown synsets are "other"; the scale's sign (a mirrored pose) does not matter.
  EXPECT_EQ(ImplausibleSizeReason("03636649", unit_box, Eigen::Vector3d(-1.0, 1.0, 1.0)), "");

  CAOA_REQUIRE_REAL_DATA();
  int models = 0, implausible = 0;
  for (const ScanAnnotation& scan : ReadS2cFolder(RealDataDir() + "/s2c_completion/per_scene")) {
    for (const AlignedModel& model : scan.aligned_models) {
      ++models;
      implausible += !ImplausibleSizeReason(model.catid_cad, model.bbox.cast<float>(),
                                            model.world_from_cad.scale)
                          .empty();
    }
  }
  EXPECT_GT(models, 14000);
  EXPECT_LT(implausible, models / 1000) << implausible << " of " << models;  // 6 of 14,218.
}

}  // namespace
}  // namespace caoa

namespace caoa {
namespace {

TEST(PoseRefinementTest, RecoversTheHeadingOfAnUprightObjectFromAWrongGuess) {
  const CadModel chair = GenerateCadModel("chair", 5);
  const Points cad = SampleMeshPoints(chair.mesh, 2048, 1);
  Pose9 truth;
  truth.rotation = Eigen::Quaterniond(UprightRotation(1.9));
  truth.translation = Eigen::Vector3d(2.0, -1.0, 0.45);
  truth.scale = Eigen::Vector3d(0.9, 1.0, 0.8);
  // The observed half of the chair (x > its centre in the scan), and its full surface as the
  // "completion".
  const Points full = TransformedPoints(truth.Matrix(), SampleMeshPoints(chair.mesh, 4096, 2));
  Points observed;
  for (const Vector3f& p : full) {
    if (p.x() > 2.0f) observed.push_back(p);
  }
  Pose9 guess = truth;
  guess.rotation = Eigen::Quaterniond(UprightRotation(1.9 + M_PI / 2));  // 90 degrees off.
  guess.translation += Eigen::Vector3d(0.08, -0.05, 0.0);
  // The default coarse-to-fine search and the search at full resolution both find it.
  PoseRefinementOptions full_search;
  full_search.search_points = 0;
  for (const PoseRefinementOptions& options : {PoseRefinementOptions(), full_search}) {
    const RefinedPose refined = RefinePoseUpright(observed, full, cad, guess, options);
    EXPECT_LT(RotationErrorDegrees(refined.pose.rotation, truth.rotation), 5.0);
    EXPECT_LT((refined.pose.translation - truth.translation).norm(), 0.03);
    EXPECT_LT(refined.score, refined.network_score);
    EXPECT_EQ(refined.pose.scale, truth.scale);
  }
  const RefinedPose refined = RefinePoseUpright(observed, full, cad, guess);
  // Deterministic, and bad inputs are refused.
  const RefinedPose again = RefinePoseUpright(observed, full, cad, guess);
  EXPECT_EQ(again.pose.translation, refined.pose.translation);
  EXPECT_THROW(RefinePoseUpright({}, full, cad, guess), Error);
  Pose9 flat = guess;
  flat.scale.z() = 0.0;
  EXPECT_THROW(RefinePoseUpright(observed, full, cad, flat), Error);
  EXPECT_NEAR(HeadingOf(UprightRotation(0.7)), 0.7, 1e-9);
  PoseRefinementOptions no_finalists;
  no_finalists.search_finalists = 0;
  EXPECT_THROW(RefinePoseUpright(observed, full, cad, guess, no_finalists), Error);
  PoseRefinementOptions tiny_search;
  tiny_search.search_points = 8;
  EXPECT_THROW(RefinePoseUpright(observed, full, cad, guess, tiny_search), Error);
}

// The front prior (off by default) turns a pose whose front (CAD -Z) faces away from the facing
// point by 180 degrees when the turned pose fits within the tolerance, and only then.
TEST(PoseRefinementTest, FrontPriorTurnsAPoseFacingAwayWithinItsTolerance) {
  const CadModel cabinet = GenerateCadModel("cabinet", 3);
  const Points cad = SampleMeshPoints(cabinet.mesh, 2048, 1);
  Pose9 truth;
  truth.rotation = Eigen::Quaterniond(UprightRotation(0.4));
  truth.translation = Eigen::Vector3d(1.0, 2.0, 0.5);
  truth.scale = Eigen::Vector3d(0.8, 1.0, 0.6);
  const Points full = TransformedPoints(truth.Matrix(), SampleMeshPoints(cabinet.mesh, 4096, 2));
  const Eigen::Vector3d front = UprightRotation(0.4) * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d ahead = truth.translation + 3.0 * front;
  const Eigen::Vector3d behind = truth.translation - 3.0 * front;
  const auto front_of = [](const RefinedPose& r) {
    return (r.pose.RotationMatrix() * Eigen::Vector3d(0, 0, -1)).eval();
  };
  const RefinedPose plain = RefinePoseUpright(full, full, cad, truth);
  ASSERT_GT(front_of(plain).dot(front), 0.99);
  PoseRefinementOptions prior;
  prior.front_prior_tolerance = 10.0f;  // Any turned fit is close enough.
  // Facing the point already, or the prior off: the pose of the plain refinement.
  const RefinedPose facing = RefinePoseUpright(full, full, cad, truth, prior, &ahead);
  EXPECT_EQ(facing.pose.rotation.coeffs(), plain.pose.rotation.coeffs());
  const RefinedPose off =
      RefinePoseUpright(full, full, cad, truth, PoseRefinementOptions(), &behind);
  EXPECT_EQ(off.pose.rotation.coeffs(), plain.pose.rotation.coeffs());
  // Facing away: turned, with its own fit score.
  const RefinedPose turned = RefinePoseUpright(full, full, cad, truth, prior, &behind);
  EXPECT_LT(front_of(turned).dot(front), -0.99);
  EXPECT_GE(turned.score, plain.score);
  // A tolerance below the turned pose's loss keeps the pose.
  if (turned.score > plain.score * 1.001) {
    prior.front_prior_tolerance = 0.5f * static_cast<float>(turned.score / plain.score - 1.0);
    const RefinedPose kept = RefinePoseUpright(full, full, cad, truth, prior, &behind);
    EXPECT_EQ(kept.pose.rotation.coeffs(), plain.pose.rotation.coeffs());
  }
  prior.front_prior_tolerance = -1.0f;
  EXPECT_THROW(RefinePoseUpright(full, full, cad, truth, prior, &behind), Error);
}

}  // namespace
}  // namespace caoa
