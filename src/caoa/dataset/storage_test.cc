#include "caoa/dataset/storage.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <set>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

Points RandomPoints(size_t count, Rng* rng, float scale = 1.0f) {
  Points points(count);
  for (Vector3f& p : points) {
    p = Vector3f(rng->Uniform(-1, 1), rng->Uniform(-1, 1), rng->Uniform(-1, 1)) * scale;
  }
  return points;
}

CompletionSample RandomSample(const std::string& id, size_t num_object, size_t num_context,
                              size_t num_target, uint64_t seed) {
  Rng rng(seed);
  CompletionSample sample;
  sample.sample_id = id;
  sample.scene_id = "scene0042_00";
  sample.catid_cad = "03001627";
  sample.id_cad = "abcdef0123456789abcdef0123456789";
  sample.symmetry = Symmetry::kRotate4;
  sample.split = rng.Bernoulli(0.5) ? "train" : "test";
  sample.object = RandomPoints(num_object, &rng);
  sample.context = RandomPoints(num_context, &rng, 2.0f);
  sample.target = RandomPoints(num_target, &rng);
  sample.scan_from_cad =
      Pose9::FromWxyz(Eigen::Vector3d(rng.Uniform(), 2.5, -1.0 / 3.0),
                      {rng.Uniform(), 0.3, -0.2, 0.9}, Eigen::Vector3d(0.7, 1.1, 0.9));
  sample.cad_bbox = Eigen::Vector3d(0.31, 0.42, 0.2 + rng.Uniform());
  sample.cad_center = Eigen::Vector3d(0.01, -0.2, 1e-7);
  sample.scannet_instance_id = static_cast<int>(seed % 50);
  sample.association_ambiguous = seed % 2 == 1;
  return sample;
}

bool SamePoints(const Points& a, const Points& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vector3f)) == 0);
}

void ExpectBitIdentical(const CompletionSample& a, const CompletionSample& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.sample_id, b.sample_id);
  EXPECT_EQ(a.scene_id, b.scene_id);
  EXPECT_EQ(a.catid_cad, b.catid_cad);
  EXPECT_EQ(a.id_cad, b.id_cad);
  EXPECT_EQ(a.symmetry, b.symmetry);
  EXPECT_EQ(a.split, b.split);
  EXPECT_TRUE(SamePoints(a.object, b.object)) << a.sample_id;
  EXPECT_TRUE(SamePoints(a.context, b.context)) << a.sample_id;
  EXPECT_TRUE(SamePoints(a.target, b.target)) << a.sample_id;
  EXPECT_EQ(a.scan_from_cad.translation, b.scan_from_cad.translation);
  EXPECT_EQ(a.scan_from_cad.RotationWxyz(), b.scan_from_cad.RotationWxyz());
  EXPECT_EQ(a.scan_from_cad.scale, b.scan_from_cad.scale);
  EXPECT_EQ(a.cad_bbox, b.cad_bbox);
  EXPECT_EQ(a.cad_center, b.cad_center);
  EXPECT_EQ(a.scannet_instance_id, b.scannet_instance_id);
  EXPECT_EQ(a.association_ambiguous, b.association_ambiguous);
}

ShardWriterOptions WriterOptions(const std::string& dir, Shard shard = {}) {
  ShardWriterOptions options;
  options.dir = dir;
  options.name = "unit";
  options.shard = shard;
  options.seed = 99;
  options.options_json = R"({"generator": "storage_test", "radius": 1.0})";
  return options;
}

std::vector<CompletionSample> WriteSamples(const std::string& dir, int count, Shard shard = {}) {
  DatasetShardWriter writer(WriterOptions(dir, shard));
  std::vector<CompletionSample> samples;
  for (int i = 0; i < count; ++i) {
    samples.push_back(RandomSample("s/" + std::to_string(shard.index) + "/" + std::to_string(i),
                                   5 + i, 3 * i, 40, 1000 * shard.index + i));
    writer.Add(samples.back());
  }
  writer.Commit(R"({"pairs": 3})");
  return samples;
}

// Expects `action` to throw an InputError whose path is `path`.
template <typename Action>
void ExpectInputErrorNaming(const std::string& path, Action action) {
  try {
    action();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
  }
}

std::string CorruptedCopy(std::string bytes, size_t position) {
  bytes.at(position) ^= 0x5a;
  return bytes;
}

TEST(Sample, InputFeaturesAreObjectPlusOneThenContextMinusOne) {
  CompletionSample sample;
  sample.object = {Vector3f(1, 2, 3), Vector3f(4, 5, 6)};
  sample.context = {Vector3f(7, 8, 9)};
  const std::vector<float> features = MakeInputFeatures(sample);
  const std::vector<float> expected = {1, 2, 3, 1, 4, 5, 6, 1, 7, 8, 9, -1};
  EXPECT_EQ(features, expected);
  sample.context.clear();
  EXPECT_EQ(MakeInputFeatures(sample).size(), 8u);
}

TEST(Sample, KindNamesRoundTrip) {
  for (DatasetKind kind : {DatasetKind::kS2cCompletion, DatasetKind::kSnIndoor, DatasetKind::kPcn,
                           DatasetKind::kShapeNet55, DatasetKind::kShapeNet34}) {
    EXPECT_EQ(ParseDatasetKind(DatasetKindName(kind)), kind);
  }
  EXPECT_THROW(ParseDatasetKind("scannet"), InputError);
}

TEST(Storage, RoundTripIsBitIdenticalAcrossShards) {
  ScopedTempDir dir;
  std::vector<CompletionSample> written;
  for (int shard = 0; shard < 2; ++shard) {
    for (const CompletionSample& sample : WriteSamples(dir.path(), 4 + shard, {shard, 2})) {
      written.push_back(sample);
    }
  }
  const DatasetReader reader = DatasetReader::Open(dir.path(), "unit");
  ASSERT_EQ(reader.size(), written.size());
  EXPECT_EQ(reader.kind(), DatasetKind::kS2cCompletion);
  ASSERT_EQ(reader.shards().size(), 2u);
  EXPECT_EQ(reader.shards()[0].seed, 99u);
  EXPECT_NE(reader.shards()[0].report_json.find("\"pairs\":3"), std::string::npos);
  for (size_t i = 0; i < reader.size(); ++i) {
    EXPECT_EQ(reader.entry(i).sample_id, written[i].sample_id);
    EXPECT_EQ(reader.entry(i).split, written[i].split);
    EXPECT_EQ(reader.entry(i).num_context, written[i].context.size());
    ExpectBitIdentical(reader.Read(i), written[i]);
  }
  // Random access in any order.
  ExpectBitIdentical(reader.Read(6), written[6]);
  ExpectBitIdentical(reader.Read(0), written[0]);
  size_t in_splits = reader.IndicesOfSplit("train").size() + reader.IndicesOfSplit("test").size();
  EXPECT_EQ(in_splits, reader.size());
  EXPECT_EQ(reader.IndicesOfSplit("").size(), reader.size());
}

TEST(Storage, SameSamplesGiveTheSameBytes) {
  ScopedTempDir a, b;
  WriteSamples(a.path(), 3);
  WriteSamples(b.path(), 3);
  const std::string name = "unit.0-of-1.caoads";
  EXPECT_EQ(ReadFileToString(a.File(name)), ReadFileToString(b.File(name)));
}

TEST(Storage, WriterRejectsDuplicatesWrongKindAndNonFinitePoints) {
  ScopedTempDir dir;
  DatasetShardWriter writer(WriterOptions(dir.path()));
  CompletionSample sample = RandomSample("a", 3, 0, 3, 1);
  writer.Add(sample);
  EXPECT_THROW(writer.Add(sample), Error);
  sample.sample_id = "b";
  sample.kind = DatasetKind::kPcn;
  EXPECT_THROW(writer.Add(sample), Error);
  sample.kind = DatasetKind::kS2cCompletion;
  sample.target[1].x() = std::nanf("");
  EXPECT_THROW(writer.Add(sample), Error);
  ShardWriterOptions bad = WriterOptions(dir.path());
  bad.name = "a/b";
  EXPECT_THROW(DatasetShardWriter{bad}, InputError);
}

TEST(Storage, NothingIsLeftWithoutCommit) {
  ScopedTempDir dir;
  {
    DatasetShardWriter writer(WriterOptions(dir.path()));
    writer.Add(RandomSample("a", 3, 0, 3, 1));
  }
  EXPECT_TRUE(ListFiles(dir.path()).empty());
  EXPECT_THROW(DatasetReader::Open(dir.path(), "unit"), InputError);
}

TEST(Storage, TruncatedBinaryFileThrowsInputErrorNamingIt) {
  ScopedTempDir dir;
  WriteSamples(dir.path(), 3);
  const std::string binary = dir.File("unit.0-of-1.caoads");
  const std::string bytes = ReadFileToString(binary);
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t{10}, size_t{0}}) {
    WriteTestFile(binary, bytes.substr(0, keep));
    ExpectInputErrorNaming(binary, [&] { DatasetReader::Open(dir.path(), "unit"); });
  }
}

TEST(Storage, CorruptRecordThrowsInputErrorOnRead) {
  ScopedTempDir dir;
  const auto samples = WriteSamples(dir.path(), 3);
  const std::string binary = dir.File("unit.0-of-1.caoads");
  const std::string bytes = ReadFileToString(binary);
  DatasetReader intact = DatasetReader::Open(dir.path(), "unit");
  const SampleEntry entry = intact.entry(1);
  // A flipped byte in a point array, in a string, and in the record header.
  for (uint64_t at : {entry.offset + entry.bytes - 20, entry.offset + 12, entry.offset}) {
    WriteTestFile(binary, CorruptedCopy(bytes, at));
    const DatasetReader reader = DatasetReader::Open(dir.path(), "unit");
    ExpectBitIdentical(reader.Read(0), samples[0]);
    ExpectInputErrorNaming(binary, [&] { reader.Read(1); });
  }
  // A damaged index or footer is found when opening.
  for (size_t from_end : {size_t{40}, size_t{8}}) {
    WriteTestFile(binary, CorruptedCopy(bytes, bytes.size() - from_end));
    ExpectInputErrorNaming(binary, [&] { DatasetReader::Open(dir.path(), "unit"); });
  }
}

TEST(Storage, BrokenOrMissingManifestThrowsInputError) {
  ScopedTempDir dir;
  WriteSamples(dir.path(), 2, {0, 2});
  // Shard 1 of 2 is missing.
  ExpectInputErrorNaming(dir.path(), [&] { DatasetReader::Open(dir.path(), "unit"); });
  WriteSamples(dir.path(), 2, {1, 2});
  EXPECT_EQ(DatasetReader::Open(dir.path(), "unit").size(), 4u);
  const std::string manifest = dir.File("unit.1-of-2.manifest.json");
  const std::string text = ReadFileToString(manifest);
  WriteTestFile(manifest, text.substr(0, text.size() / 2));
  ExpectInputErrorNaming(manifest, [&] { DatasetReader::Open(dir.path(), "unit"); });
  // A manifest whose offsets disagree with the binary file's index.
  std::string shifted = text;
  const size_t at = shifted.find("\"offset\": 24");
  ASSERT_NE(at, std::string::npos);
  shifted.replace(at, 12, "\"offset\": 25");
  WriteTestFile(manifest, shifted);
  ExpectInputErrorNaming(dir.File("unit.1-of-2.caoads"),
                         [&] { DatasetReader::Open(dir.path(), "unit"); });
  EXPECT_THROW(DatasetReader::Open(dir.path(), "other"), InputError);
}

TEST(Storage, CompleteShardIsRecognisedOnlyWithTheSameOptions) {
  ScopedTempDir dir;
  WriteSamples(dir.path(), 2);
  const std::string manifest = dir.File("unit.0-of-1.manifest.json");
  EXPECT_TRUE(IsCompleteShard(manifest, R"({"radius": 1.0, "generator": "storage_test"})"));
  EXPECT_FALSE(IsCompleteShard(manifest, R"({"radius": 2.0, "generator": "storage_test"})"));
  EXPECT_FALSE(IsCompleteShard(dir.File("missing.manifest.json"), "{}"));
  const std::string binary = dir.File("unit.0-of-1.caoads");
  const std::string bytes = ReadFileToString(binary);
  WriteTestFile(binary, bytes.substr(0, bytes.size() - 3));
  EXPECT_FALSE(IsCompleteShard(manifest, R"({"radius": 1.0, "generator": "storage_test"})"));
}

TEST(Loader, ResamplesToFixedSizesWithFlags) {
  CompletionSample sample = RandomSample("x", 10, 1000, 50, 3);
  LoaderOptions options;
  options.object_points = 64;
  options.context_points = 32;
  options.target_points = 128;
  std::vector<float> inputs(96 * 4), targets(128 * 3), centre(3);
  ResampleForBatch(sample, options, 7, inputs.data(), targets.data(), centre.data());
  const std::set<std::tuple<float, float, float>> object_set = [&] {
    std::set<std::tuple<float, float, float>> set;
    for (const Vector3f& p : sample.object) set.emplace(p.x(), p.y(), p.z());
    return set;
  }();
  std::set<std::tuple<float, float, float>> object_rows_seen;
  for (int row = 0; row < 96; ++row) {
    const float* r = &inputs[4 * row];
    const bool is_object_row = row < 64;
    EXPECT_EQ(r[3], is_object_row ? 1.0f : -1.0f) << row;
    EXPECT_EQ(object_set.count({r[0], r[1], r[2]}), is_object_row ? 1u : 0u) << row;
    if (is_object_row) object_rows_seen.emplace(r[0], r[1], r[2]);
  }
  // 64 draws from 10 points repeat every point (ResampleIndices keeps all when upsampling).
  EXPECT_EQ(object_rows_seen.size(), 10u);
  EXPECT_EQ(centre, std::vector<float>(3, 0.0f));

  // Same seed, same rows; another seed, other rows.
  std::vector<float> again(96 * 4), other(96 * 4), unused(128 * 3);
  ResampleForBatch(sample, options, 7, again.data(), unused.data(), centre.data());
  ResampleForBatch(sample, options, 8, other.data(), unused.data(), centre.data());
  EXPECT_EQ(inputs, again);
  EXPECT_NE(inputs, other);

  // Without context every row is an object row; centring subtracts the object box centre.
  sample.context.clear();
  options.center_on_object = true;
  ResampleForBatch(sample, options, 7, inputs.data(), targets.data(), centre.data());
  const Vector3f box_centre = Aabb::FromPoints(sample.object).Center();
  for (int row = 0; row < 96; ++row) EXPECT_EQ(inputs[4 * row + 3], 1.0f);
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(centre[k], box_centre[k]);
  EXPECT_THROW(ResampleForBatch(CompletionSample{}, options, 1, inputs.data(), targets.data(),
                                centre.data()),
               Error);
}

TEST(Loader, SyntheticSamplesAreTurnedToZUpWithARandomHeading) {
  // A flat, tall synthetic object: 2 high along the model frame's +Y (up), thin in x and z.
  CompletionSample sample;
  sample.kind = DatasetKind::kSnIndoor;
  sample.sample_id = "tall/0";
  Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    sample.object.emplace_back(rng.Uniform(-0.1, 0.1), rng.Uniform(0.0, 2.0), rng.Uniform(-0.1, 0.1));
  }
  sample.target = sample.object;
  LoaderOptions options;
  options.object_points = 200;
  options.context_points = 0;
  options.target_points = 200;
  options.synthetic_to_scan_axes = true;
  std::vector<float> inputs(200 * 4), targets(200 * 3), centre(3);
  auto extents = [&](const std::vector<float>& rows, int stride) {
    Eigen::Array3f low = Eigen::Array3f::Constant(1e9f), high = -low;
    for (size_t i = 0; i + stride <= rows.size(); i += stride) {
      const Eigen::Array3f p(rows[i], rows[i + 1], rows[i + 2]);
      low = low.min(p);
      high = high.max(p);
    }
    return Eigen::Array3f(high - low);
  };
  std::vector<float> headings_x;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    ResampleForBatch(sample, options, seed, inputs.data(), targets.data(), centre.data());
    const Eigen::Array3f extent = extents(inputs, 4);
    EXPECT_GT(extent.z(), 1.9f) << "model +Y must become +Z (seed " << seed << ")";
    EXPECT_LT(extent.x(), 0.3f);
    EXPECT_LT(extent.y(), 0.3f);
    EXPECT_GT(extents(targets, 3).z(), 1.9f);
    headings_x.push_back(inputs[0]);
  }
  // The heading depends on the seed: the same point lands elsewhere.
  EXPECT_NE(headings_x[0], headings_x[1]);
  // S2C-Completion samples (already +Z up in the scan frame) are left as they are.
  sample.kind = DatasetKind::kS2cCompletion;
  ResampleForBatch(sample, options, 1, inputs.data(), targets.data(), centre.data());
  EXPECT_GT(extents(inputs, 4).y(), 1.9f);
  EXPECT_LT(extents(inputs, 4).z(), 0.3f);
}

TEST(Loader, EpochVisitsEverySampleOnceDeterministically) {
  ScopedTempDir dir;
  WriteSamples(dir.path(), 11);
  const DatasetReader reader = DatasetReader::Open(dir.path(), "unit");
  LoaderOptions options;
  options.split = "";
  options.batch_size = 4;
  options.object_points = 16;
  options.context_points = 8;
  options.target_points = 32;
  auto run_epoch = [&](int prefetch, int epoch) {
    LoaderOptions o = options;
    o.prefetch_batches = prefetch;
    BatchLoader loader(&reader, o);
    loader.StartEpoch(epoch);
    std::vector<Batch> batches;
    Batch batch;
    while (loader.Next(&batch)) batches.push_back(batch);
    return batches;
  };
  const std::vector<Batch> inline_batches = run_epoch(0, 3);
  const std::vector<Batch> prefetched = run_epoch(4, 3);
  ASSERT_EQ(inline_batches.size(), 3u);
  ASSERT_EQ(prefetched.size(), 3u);
  std::multiset<size_t> seen;
  for (size_t b = 0; b < 3; ++b) {
    EXPECT_EQ(inline_batches[b].inputs, prefetched[b].inputs);
    EXPECT_EQ(inline_batches[b].targets, prefetched[b].targets);
    EXPECT_EQ(inline_batches[b].indices, prefetched[b].indices);
    EXPECT_EQ(inline_batches[b].inputs.size(), inline_batches[b].size * 24u * 4u);
    EXPECT_EQ(inline_batches[b].targets.size(), inline_batches[b].size * 32u * 3u);
    seen.insert(inline_batches[b].indices.begin(), inline_batches[b].indices.end());
  }
  EXPECT_EQ(inline_batches.back().size, 3);
  EXPECT_EQ(seen.size(), 11u);
  EXPECT_EQ(std::set<size_t>(seen.begin(), seen.end()).size(), 11u);
  // Another epoch: another order.
  const std::vector<Batch> next_epoch = run_epoch(2, 4);
  EXPECT_NE(next_epoch[0].indices, inline_batches[0].indices);
}

// Samples of realistic S2C-Completion size: the loader must outpace a training step.
TEST(Loader, ThroughputOfRealisticSamples) {
  ScopedTempDir dir;
  const int kSamples = 48;
  {
    DatasetShardWriter writer(WriterOptions(dir.path()));
    for (int i = 0; i < kSamples; ++i) {
      CompletionSample sample = RandomSample("r" + std::to_string(i), 4000, 25000, 16384, i);
      sample.split = "train";
      writer.Add(sample);
    }
    writer.Commit();
  }
  const DatasetReader reader = DatasetReader::Open(dir.path(), "unit");
  const double megabytes = FileSize(dir.File("unit.0-of-1.caoads")) / 1e6;

  Timer random_access;
  for (size_t i = 0; i < reader.size(); ++i) reader.Read((i * 7) % reader.size());
  const double read_per_s = reader.size() / random_access.ElapsedSeconds();

  LoaderOptions options;
  options.batch_size = 8;
  options.object_points = 2048;
  options.context_points = 2048;
  options.target_points = 8192;
  BatchLoader loader(&reader, options);
  Timer epoch;
  Batch batch;
  int loaded = 0;
  while (loader.Next(&batch)) loaded += batch.size;
  const double batched_per_s = loaded / epoch.ElapsedSeconds();
  std::printf(
      "[ loader   ] %d samples, %.1f MB: Read %.0f samples/s (%.0f MB/s), "
      "batches of 8 (2048+2048 -> 8192) %.0f samples/s\n",
      kSamples, megabytes, read_per_s, read_per_s * megabytes / kSamples, batched_per_s);
  EXPECT_EQ(loaded, kSamples);
  // Throughput is printed, never asserted (shared machines); see docs/datasets.md.
  (void)batched_per_s;
}

}  // namespace
}  // namespace caoa
