// On-disk storage of completion datasets (every DatasetKind) and the batch loader for training.
//
// A dataset `<name>` in a folder is a set of shards; shard i of N is two files, both written
// atomically, the manifest last (so a manifest whose binary file validates marks a whole shard):
//   <dir>/<name>.<i>-of-<N>.caoads          binary: header, sample records, index, footer
//   <dir>/<name>.<i>-of-<N>.manifest.json   kind, shard, seed, generator options and report, and
//                                           per sample: id, scene, split, offset, bytes, counts
//
// Binary layout (little-endian, as written by the x86-64 / ARM64 hosts caoa runs on):
//   header (24 bytes): magic "CAOADS01", u32 format version, u32 byte-order mark 0x01020304,
//                      u32 dataset kind, u32 zero
//   records, one per sample:
//     u32 record magic "SMPL", u32 record bytes (whole record, checksum included)
//     strings sample_id, scene_id, catid_cad, id_cad, split: each u32 length + bytes
//     i32 symmetry, i32 scannet_instance_id, u32 flags (bit 0: association_ambiguous), u32 zero
//     f64 x 16: scan_from_cad translation (3), rotation qw qx qy qz (4), scale (3), cad_bbox (3),
//               cad_center (3)
//     u32 object count, u32 context count, u32 target count
//     f32 xyz x (object, context, target counts)
//     u64 checksum of the record's preceding bytes
//   index: per sample u64 offset, u64 record bytes
//   footer (32 bytes): u64 index offset, u64 sample count, u64 checksum of the index,
//                      magic "CAOAEND1"
// Any inconsistency (bad magic, size or checksum, a manifest that disagrees with its binary file)
// throws InputError naming the file.
#pragma once

#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "caoa/dataset/sample.h"
#include "caoa/util/file.h"
#include "caoa/util/shard.h"

namespace caoa {

constexpr uint32_t kDatasetFormatVersion = 1;

// "<dir>/<name>.<i>-of-<N>.caoads" and "<dir>/<name>.<i>-of-<N>.manifest.json".
std::string ShardBinaryPath(const std::string& dir, const std::string& name, const Shard& shard);
std::string ShardManifestPath(const std::string& dir, const std::string& name, const Shard& shard);

struct ShardWriterOptions {
  std::string dir;   // Created when missing.
  std::string name;  // Dataset name: letters, digits, '_', '-' (no '.' or '/').
  Shard shard;
  DatasetKind kind = DatasetKind::kS2cCompletion;  // Every sample added must be of this kind.
  uint64_t seed = 0;  // The generator's seed, recorded in the manifest.
  // The generator's options as a JSON object, recorded verbatim; --resume compares it.
  std::string options_json = "{}";
  void Check() const;  // Throws InputError.
};

// Streams samples into the shard's binary file (a temporary file until Commit).
class DatasetShardWriter {
 public:
  explicit DatasetShardWriter(const ShardWriterOptions& options);
  DatasetShardWriter(const DatasetShardWriter&) = delete;
  DatasetShardWriter& operator=(const DatasetShardWriter&) = delete;

  // Throws caoa::Error on a wrong kind, a duplicate sample id or a non-finite coordinate.
  void Add(const CompletionSample& sample);
  // Writes index and footer, commits the binary file, then writes the manifest, which embeds
  // `report_json` (a JSON object: counts, metrics) under "report". Throws InputError on I/O
  // failure. Without Commit() nothing is left on disk.
  void Commit(const std::string& report_json = "{}");
  size_t num_samples() const { return entries_.size(); }

 private:
  struct Entry {
    std::string sample_id, scene_id, split, catid_cad, id_cad;
    uint64_t offset = 0;
    uint64_t bytes = 0;
    uint32_t num_object = 0, num_context = 0, num_target = 0;
  };

  ShardWriterOptions options_;
  std::unique_ptr<AtomicFileWriter> binary_;
  uint64_t offset_ = 0;
  std::vector<Entry> entries_;
  std::vector<std::string> sorted_ids_;  // For the duplicate check.
  bool committed_ = false;
};

// One sample's place in a dataset, from the manifest.
struct SampleEntry {
  std::string sample_id, scene_id, split, catid_cad, id_cad;
  int shard = 0;  // Position in DatasetReader::shards().
  uint64_t offset = 0;
  uint64_t bytes = 0;
  uint32_t num_object = 0, num_context = 0, num_target = 0;
};

struct ShardInfo {
  std::string binary_path;
  std::string manifest_path;
  Shard shard;
  DatasetKind kind = DatasetKind::kS2cCompletion;
  uint64_t seed = 0;
  std::string options_json;  // As given to the writer (re-serialised compactly).
  std::string report_json;   // As given to Commit (re-serialised compactly).
  uint64_t file_bytes = 0;
  size_t num_samples = 0;
};

// Random access to the samples of one or all shards. Read() is thread-safe (pread).
class DatasetReader {
 public:
  // Every shard <dir>/<name>.<i>-of-<N>.manifest.json; all N must be present, with one kind. A
  // kind's name with a dash ("sn-indoor") also finds the files named without it ("snindoor").
  static DatasetReader Open(const std::string& dir, const std::string& name);
  // A single shard, by its manifest path.
  static DatasetReader OpenShard(const std::string& manifest_path);

  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;
  ~DatasetReader();

  size_t size() const { return entries_.size(); }
  const SampleEntry& entry(size_t index) const { return entries_.at(index); }
  const std::vector<SampleEntry>& entries() const { return entries_; }
  const std::vector<ShardInfo>& shards() const { return shards_; }
  DatasetKind kind() const { return shards_.front().kind; }

  // Reads and verifies one record; throws InputError naming the binary file when it is corrupt.
  CompletionSample Read(size_t index) const;
  // Sample indices of a split in dataset order ("" = every sample).
  std::vector<size_t> IndicesOfSplit(const std::string& split) const;

 private:
  DatasetReader() = default;
  void AddShard(const std::string& manifest_path);

  std::vector<ShardInfo> shards_;
  std::vector<int> descriptors_;  // Open file of each shard.
  std::vector<SampleEntry> entries_;
};

// Whether `manifest_path` and its binary file form a complete, valid shard written with exactly
// these generator options (used by --resume). Never throws for missing or broken files.
bool IsCompleteShard(const std::string& manifest_path, const std::string& options_json);

struct LoaderOptions {
  int batch_size = 8;
  // Fixed sizes after resampling (ResampleIndices: a random subset or random repeats). Inputs are
  // object_points rows (flag +1) then context_points rows (flag -1); a sample without context
  // fills all rows with object points. context_points = 0 is the paper's normal setting.
  int object_points = 2048;
  int context_points = 2048;
  int target_points = 8192;
  std::string split = "train";  // "" = every sample.
  bool shuffle = true;          // Sample order differs per epoch (seeded).
  bool drop_last = false;       // Drop the last, smaller batch of an epoch.
  // Subtracts the centre of the object's box from inputs and targets (Batch::centers keeps it).
  bool center_on_object = false;
  // Turns synthetic samples (ShapeNet model frame, +Y up, canonical heading) into the scans'
  // convention (+Z up) with a random heading about +Z drawn from the sample seed, so that a
  // network trained on them meets S2C-Completion objects (+Z up, any heading) in their own frame.
  // S2C-Completion samples are left as they are.
  bool synthetic_to_scan_axes = false;
  uint64_t seed = 1;         // Order and resampling: DeriveSeed(seed, ..., epoch / sample).
  int prefetch_batches = 4;  // Batches prepared ahead on background threads (0 = inline).
  void Check() const;        // Throws InputError.
};

struct Batch {
  int size = 0;          // Samples in this batch.
  int input_points = 0;  // object_points + context_points.
  int target_points = 0;
  std::vector<float> inputs;    // size x input_points x 4 (x, y, z, flag), row-major.
  std::vector<float> targets;   // size x target_points x 3.
  std::vector<float> centers;   // size x 3: what center_on_object subtracted (else zeros).
  std::vector<size_t> indices;  // Dataset index of each sample.
};

// Fills one sample's fixed-size rows: inputs (input_points x 4), targets (target_points x 3) and
// the subtracted centre (3 floats). Deterministic in `sample_seed`. Throws caoa::Error when the
// sample has no object or no target points.
void ResampleForBatch(const CompletionSample& sample, const LoaderOptions& options,
                      uint64_t sample_seed, float* inputs, float* targets, float* center);

// Epoch-wise batches of one split, prepared ahead on background threads. Batch k of epoch e is
// the same whatever the prefetching (it depends only on the seed, e and k).
class BatchLoader {
 public:
  BatchLoader(const DatasetReader* reader, const LoaderOptions& options);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  size_t num_samples() const { return indices_.size(); }
  size_t batches_per_epoch() const;
  // Starts (or restarts) epoch `epoch`, dropping batches prepared for the previous one.
  void StartEpoch(int epoch);
  // The next batch of the current epoch; false when the epoch is over.
  bool Next(Batch* batch);

 private:
  Batch MakeBatch(const std::vector<size_t>& order, size_t batch_index, int epoch) const;
  void Refill();

  const DatasetReader* reader_;
  LoaderOptions options_;
  std::vector<size_t> indices_;  // The split's samples.
  std::vector<size_t> order_;    // This epoch's order.
  int epoch_ = 0;
  size_t next_to_schedule_ = 0;
  std::deque<std::future<Batch>> pending_;
};

}  // namespace caoa
