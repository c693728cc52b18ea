#include "caoa/dataset/storage.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "caoa/geometry/sampling.h"
#include "caoa/io/json.h"
#include "caoa/util/binary_io.h"
#include "caoa/util/check.h"
#include "caoa/util/manifest.h"
#include "caoa/util/random.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

static_assert(sizeof(Vector3f) == 3 * sizeof(float), "Points must be packed xyz floats");

constexpr char kHeaderMagic[8] = {'C', 'A', 'O', 'A', 'D', 'S', '0', '1'};
constexpr char kFooterMagic[8] = {'C', 'A', 'O', 'A', 'E', 'N', 'D', '1'};
constexpr uint32_t kByteOrderMark = 0x01020304u;
constexpr uint32_t kRecordMagic = 0x4c504d53u;  // "SMPL" read as little-endian bytes.
constexpr size_t kHeaderBytes = 24;
constexpr size_t kFooterBytes = 32;
constexpr size_t kIndexEntryBytes = 16;
constexpr uint32_t kMaxStringBytes = 1u << 16;
constexpr uint32_t kAmbiguousFlag = 1u;
constexpr const char* kManifestFormat = "caoa-completion-dataset";

bool IsValidDatasetName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

std::string ShardStem(const std::string& name, const Shard& shard) {
  return name + "." + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
}

bool AllFinite(const Points& points) {
  for (const Vector3f& point : points) {
    if (!point.allFinite()) return false;
  }
  return true;
}

std::string EncodeRecord(const CompletionSample& sample) {
  ByteWriter out;
  out.Put<uint32_t>(kRecordMagic);
  out.Put<uint32_t>(0);  // Record size, patched below.
  out.PutString(sample.sample_id, kMaxStringBytes);
  out.PutString(sample.scene_id, kMaxStringBytes);
  out.PutString(sample.catid_cad, kMaxStringBytes);
  out.PutString(sample.id_cad, kMaxStringBytes);
  out.PutString(sample.split, kMaxStringBytes);
  out.Put<int32_t>(static_cast<int32_t>(sample.symmetry));
  out.Put<int32_t>(sample.scannet_instance_id);
  out.Put<uint32_t>(sample.association_ambiguous ? kAmbiguousFlag : 0u);
  out.Put<uint32_t>(0);
  const std::array<double, 4> wxyz = sample.scan_from_cad.RotationWxyz();
  for (int i = 0; i < 3; ++i) out.Put<double>(sample.scan_from_cad.translation[i]);
  for (double value : wxyz) out.Put<double>(value);
  for (int i = 0; i < 3; ++i) out.Put<double>(sample.scan_from_cad.scale[i]);
  for (int i = 0; i < 3; ++i) out.Put<double>(sample.cad_bbox[i]);
  for (int i = 0; i < 3; ++i) out.Put<double>(sample.cad_center[i]);
  out.Put<uint32_t>(static_cast<uint32_t>(sample.object.size()));
  out.Put<uint32_t>(static_cast<uint32_t>(sample.context.size()));
  out.Put<uint32_t>(static_cast<uint32_t>(sample.target.size()));
  out.PutArray(sample.object);
  out.PutArray(sample.context);
  out.PutArray(sample.target);
  std::string& bytes = out.bytes();
  const uint32_t record_bytes = static_cast<uint32_t>(bytes.size() + sizeof(uint64_t));
  CAOA_CHECK_EQ(static_cast<size_t>(record_bytes), bytes.size() + sizeof(uint64_t))
      << "record over 4 GiB";
  std::memcpy(&bytes[4], &record_bytes, sizeof(record_bytes));
  out.Put<uint64_t>(WordChecksum(bytes.data(), bytes.size()));
  return std::move(out.bytes());
}

CompletionSample DecodeRecord(const std::string& bytes, DatasetKind kind, const std::string& path,
                              const SampleEntry& entry) {
  ByteReader in(bytes.data(), bytes.size(), path, "record of sample '" + entry.sample_id + "'");
  if (bytes.size() < 16) in.Fail("record too short");
  uint64_t stored_checksum;
  std::memcpy(&stored_checksum, bytes.data() + bytes.size() - 8, 8);
  if (in.Get<uint32_t>() != kRecordMagic) in.Fail("bad record magic (wrong offset or corrupt)");
  if (in.Get<uint32_t>() != bytes.size()) in.Fail("record size disagrees with the index");
  if (WordChecksum(bytes.data(), bytes.size() - 8) != stored_checksum) in.Fail("checksum mismatch");
  CompletionSample sample;
  sample.kind = kind;
  sample.sample_id = in.GetString(kMaxStringBytes);
  sample.scene_id = in.GetString(kMaxStringBytes);
  sample.catid_cad = in.GetString(kMaxStringBytes);
  sample.id_cad = in.GetString(kMaxStringBytes);
  sample.split = in.GetString(kMaxStringBytes);
  const int32_t symmetry = in.Get<int32_t>();
  if (symmetry < 0 || symmetry > static_cast<int32_t>(Symmetry::kRotateInf)) {
    in.Fail("bad symmetry " + std::to_string(symmetry));
  }
  sample.symmetry = static_cast<Symmetry>(symmetry);
  sample.scannet_instance_id = in.Get<int32_t>();
  sample.association_ambiguous = (in.Get<uint32_t>() & kAmbiguousFlag) != 0;
  in.Get<uint32_t>();
  double pose[16];
  for (double& value : pose) value = in.Get<double>();
  sample.scan_from_cad.translation = Eigen::Vector3d(pose[0], pose[1], pose[2]);
  // Stored normalised: set directly so that the round trip is bit-exact.
  sample.scan_from_cad.rotation = Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]);
  sample.scan_from_cad.scale = Eigen::Vector3d(pose[7], pose[8], pose[9]);
  sample.cad_bbox = Eigen::Vector3d(pose[10], pose[11], pose[12]);
  sample.cad_center = Eigen::Vector3d(pose[13], pose[14], pose[15]);
  const uint32_t num_object = in.Get<uint32_t>();
  const uint32_t num_context = in.Get<uint32_t>();
  const uint32_t num_target = in.Get<uint32_t>();
  if (num_object != entry.num_object || num_context != entry.num_context ||
      num_target != entry.num_target) {
    in.Fail("point counts disagree with the manifest");
  }
  sample.object = in.GetArray<Vector3f>(num_object);
  sample.context = in.GetArray<Vector3f>(num_context);
  sample.target = in.GetArray<Vector3f>(num_target);
  if (in.position() + 8 != bytes.size()) in.Fail("unexpected bytes after the point arrays");
  if (sample.sample_id != entry.sample_id) in.Fail("sample id disagrees with the manifest");
  return sample;
}

// pread() until `size` bytes arrived; throws InputError on a short read.
void ReadExactly(int descriptor, uint64_t offset, size_t size, char* out, const std::string& path) {
  size_t done = 0;
  while (done < size) {
    const ssize_t got = ::pread(descriptor, out + done, size - done, offset + done);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      throw InputError(path, "short read at byte " + std::to_string(offset + done) +
                                 (got < 0 ? std::string(": ") + std::strerror(errno) : ""));
    }
    done += static_cast<size_t>(got);
  }
}

Json ParseJsonObjectText(const std::string& text, const std::string& what) {
  const Json json = ParseJsonText(text, what);
  CAOA_CHECK_INPUT(json.is_object(), what, "expected a JSON object");
  return json;
}

uint32_t RequireCount(const Json& object, const char* key, const std::string& path,
                      const std::string& where) {
  const long long value =
      RequireInteger(RequireField(object, key, path, where), path, where + "." + key);
  CAOA_CHECK_INPUT(value >= 0 && value <= 0xffffffffll, path,
                   where << "." << key << ": out of range");
  return static_cast<uint32_t>(value);
}

uint64_t RequireOffset(const Json& object, const char* key, const std::string& path,
                       const std::string& where) {
  const long long value =
      RequireInteger(RequireField(object, key, path, where), path, where + "." + key);
  CAOA_CHECK_INPUT(value >= 0, path, where << "." << key << ": negative");
  return static_cast<uint64_t>(value);
}

// An optional string field ("" when absent); InputError when present but not a string.
std::string OptionalString(const Json& object, const char* key, const std::string& path,
                           const std::string& where) {
  if (!object.contains(key)) return "";
  return RequireString(object[key], path, where + "." + key);
}

// Parses "<name>.<i>-of-<N>.manifest.json"; false when the file name does not have that form.
bool ParseManifestName(const std::string& file_name, const std::string& name, Shard* shard) {
  const std::string prefix = name + ".";
  const std::string suffix = ".manifest.json";
  if (!StartsWith(file_name, prefix) || !EndsWith(file_name, suffix)) return false;
  const std::string middle =
      file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
  const size_t of = middle.find("-of-");
  if (of == std::string::npos) return false;
  const auto index = ParseInt(middle.substr(0, of));
  const auto count = ParseInt(middle.substr(of + 4));
  if (!index || !count || *count < 1 || *index < 0 || *index >= *count) return false;
  shard->index = static_cast<int>(*index);
  shard->count = static_cast<int>(*count);
  return true;
}

// The manifest's format and version, which decide whether the rest can be read at all.
void CheckManifestFormat(const Json& manifest, const std::string& path) {
  CAOA_CHECK_INPUT(manifest.is_object(), path, "expected a JSON object");
  CAOA_CHECK_INPUT(OptionalString(manifest, "format", path, "") == kManifestFormat, path,
                   "not a caoa dataset manifest (format != " << kManifestFormat << ")");
  const long long version =
      RequireInteger(RequireField(manifest, "version", path, ""), path, "version");
  CAOA_CHECK_INPUT(
      version == kDatasetFormatVersion, path,
      "format version " << version << " (this build reads " << kDatasetFormatVersion << ")");
}

// The shard's description in its manifest at `path`, every field checked; the per-sample list
// is checked against the binary file by MatchIndexToManifest.
ShardInfo ParseShardManifest(const Json& manifest, const std::string& path) {
  CheckManifestFormat(manifest, path);
  ShardInfo info;
  info.manifest_path = path;
  try {
    info.kind =
        ParseDatasetKind(RequireString(RequireField(manifest, "kind", path, ""), path, "kind"));
    info.shard =
        ParseShard(RequireString(RequireField(manifest, "shard", path, ""), path, "shard"));
  } catch (const InputError& error) {
    throw InputError(path, error.reason());
  }
  const Json& seed = RequireField(manifest, "seed", path, "");
  CAOA_CHECK_INPUT(seed.is_number_unsigned(), path, "seed: expected an unsigned integer");
  info.seed = seed.get<uint64_t>();
  const std::string binary_name =
      RequireString(RequireField(manifest, "binary", path, ""), path, "binary");
  CAOA_CHECK_INPUT(!binary_name.empty() && binary_name.find('/') == std::string::npos, path,
                   "binary: expected a file name beside the manifest");
  info.binary_path = JoinPaths(Dirname(path), binary_name);
  info.file_bytes = RequireOffset(manifest, "file_bytes", path, "");
  info.options_json = RequireField(manifest, "options", path, "").dump();
  info.report_json = RequireField(manifest, "report", path, "").dump();
  const Json& samples = RequireField(manifest, "samples", path, "");
  CAOA_CHECK_INPUT(samples.is_array(), path, "samples: expected an array");
  info.num_samples = samples.size();
  CAOA_CHECK_INPUT(RequireOffset(manifest, "num_samples", path, "") == info.num_samples, path,
                   "num_samples disagrees with the sample list");
  return info;
}

uint64_t IndexBytes(const ShardInfo& info) { return kIndexEntryBytes * info.num_samples; }

// Opens the shard's binary file read-only after checking that its size is the manifest's.
int OpenShardBinary(const ShardInfo& info) {
  const std::string& binary = info.binary_path;
  CAOA_CHECK_INPUT(FileExists(binary), binary,
                   "dataset binary file not found (manifest " << info.manifest_path << ")");
  const uint64_t actual_bytes = FileSize(binary);
  CAOA_CHECK_INPUT(actual_bytes == info.file_bytes, binary,
                   "file has " << actual_bytes << " bytes, its manifest says " << info.file_bytes
                               << " (truncated or replaced?)");
  CAOA_CHECK_INPUT(actual_bytes >= kHeaderBytes + kFooterBytes + IndexBytes(info), binary,
                   "file too short for " << info.num_samples << " samples");
  const int descriptor = ::open(binary.c_str(), O_RDONLY | O_CLOEXEC);
  CAOA_CHECK_INPUT(descriptor >= 0, binary, "cannot open: " << std::strerror(errno));
  return descriptor;
}

// Magic, format version, byte order and dataset kind of the binary file's header.
void CheckShardHeader(int descriptor, const ShardInfo& info) {
  const std::string& binary = info.binary_path;
  std::string header(kHeaderBytes, '\0');
  ReadExactly(descriptor, 0, header.size(), header.data(), binary);
  ByteReader header_in(header.data(), header.size(), binary, "header");
  CAOA_CHECK_INPUT(std::memcmp(header.data(), kHeaderMagic, 8) == 0, binary,
                   "not a caoa dataset file (bad magic)");
  header_in.Get<uint64_t>();  // The magic, checked above.
  const uint32_t file_version = header_in.Get<uint32_t>();
  CAOA_CHECK_INPUT(file_version == kDatasetFormatVersion, binary,
                   "format version " << file_version);
  CAOA_CHECK_INPUT(header_in.Get<uint32_t>() == kByteOrderMark, binary,
                   "written with another byte order");
  CAOA_CHECK_INPUT(header_in.Get<uint32_t>() == static_cast<uint32_t>(info.kind), binary,
                   "dataset kind disagrees with the manifest");
}

// The index at the end of the binary file (one offset and size per record), verified against
// the footer behind it; `index_offset` is where the index starts (= where the records end).
std::string ReadShardIndex(int descriptor, const ShardInfo& info, uint64_t* index_offset) {
  const std::string& binary = info.binary_path;
  const uint64_t index_bytes = IndexBytes(info);
  std::string tail(index_bytes + kFooterBytes, '\0');
  ReadExactly(descriptor, info.file_bytes - tail.size(), tail.size(), tail.data(), binary);
  ByteReader footer(tail.data() + index_bytes, kFooterBytes, binary, "footer");
  *index_offset = footer.Get<uint64_t>();
  const uint64_t footer_samples = footer.Get<uint64_t>();
  const uint64_t index_checksum = footer.Get<uint64_t>();
  CAOA_CHECK_INPUT(std::memcmp(tail.data() + index_bytes + 24, kFooterMagic, 8) == 0, binary,
                   "bad footer magic (truncated or corrupt)");
  CAOA_CHECK_INPUT(
      footer_samples == info.num_samples, binary,
      "holds " << footer_samples << " samples, its manifest lists " << info.num_samples);
  CAOA_CHECK_INPUT(*index_offset == info.file_bytes - tail.size(), binary, "bad index offset");
  CAOA_CHECK_INPUT(WordChecksum(tail.data(), index_bytes) == index_checksum, binary,
                   "index checksum mismatch (corrupt)");
  tail.resize(index_bytes);
  return tail;
}

// Sample `i` of the manifest's list (`where` names it in errors).
SampleEntry ParseSampleEntry(const Json& item, const std::string& path, const std::string& where) {
  CAOA_CHECK_INPUT(item.is_object(), path, where << ": expected an object");
  SampleEntry entry;
  entry.sample_id = RequireString(RequireField(item, "id", path, where), path, where + ".id");
  entry.scene_id = OptionalString(item, "scene", path, where);
  entry.split = OptionalString(item, "split", path, where);
  entry.catid_cad = OptionalString(item, "catid_cad", path, where);
  entry.id_cad = OptionalString(item, "id_cad", path, where);
  entry.offset = RequireOffset(item, "offset", path, where);
  entry.bytes = RequireOffset(item, "bytes", path, where);
  entry.num_object = RequireCount(item, "object", path, where);
  entry.num_context = RequireCount(item, "context", path, where);
  entry.num_target = RequireCount(item, "target", path, where);
  return entry;
}

// The manifest's samples, each checked against its index entry: the records must follow each
// other without gap or overlap from the header up to the index.
std::vector<SampleEntry> MatchIndexToManifest(const Json& samples, const std::string& index_bytes,
                                              uint64_t index_offset, const ShardInfo& info,
                                              int shard_position) {
  const std::string& path = info.manifest_path;
  const std::string& binary = info.binary_path;
  ByteReader index(index_bytes.data(), index_bytes.size(), binary, "index");
  std::vector<SampleEntry> entries;
  uint64_t expected_offset = kHeaderBytes;
  for (size_t i = 0; i < samples.size(); ++i) {
    const std::string where = "samples[" + std::to_string(i) + "]";
    SampleEntry entry = ParseSampleEntry(samples[i], path, where);
    entry.shard = shard_position;
    const uint64_t offset = index.Get<uint64_t>();
    const uint64_t bytes = index.Get<uint64_t>();
    CAOA_CHECK_INPUT(
        offset == entry.offset && bytes == entry.bytes, binary,
        where << " ('" << entry.sample_id << "'): index disagrees with the manifest " << path);
    // Records are contiguous: any gap or overlap means a damaged index.
    CAOA_CHECK_INPUT(offset == expected_offset, binary, where << ": record not contiguous");
    expected_offset = offset + bytes;
    CAOA_CHECK_INPUT(expected_offset <= index_offset, binary, where << ": record past the index");
    entries.push_back(std::move(entry));
  }
  CAOA_CHECK_INPUT(expected_offset == index_offset, binary, "bytes between records and index");
  return entries;
}

}  // namespace

std::string ShardBinaryPath(const std::string& dir, const std::string& name, const Shard& shard) {
  return JoinPaths(dir, ShardStem(name, shard) + ".caoads");
}

std::string ShardManifestPath(const std::string& dir, const std::string& name, const Shard& shard) {
  return JoinPaths(dir, ShardStem(name, shard) + ".manifest.json");
}

// ---------------------------------------------------------------------------------------------
// Writer.

void ShardWriterOptions::Check() const {
  CAOA_CHECK_INPUT(!dir.empty(), "dataset output folder", "required");
  CAOA_CHECK_INPUT(IsValidDatasetName(name), "dataset name",
                   "'" << name << "': use letters, digits, '_' and '-'");
  CAOA_CHECK_INPUT(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count, "shard",
                   shard.ToString() << " is not a valid shard");
  ParseJsonObjectText(options_json, "dataset generator options");
}

DatasetShardWriter::DatasetShardWriter(const ShardWriterOptions& options) : options_(options) {
  options_.Check();
  CreateDirectories(options_.dir);
  // A stale manifest must never describe the binary file this writer is about to replace.
  std::remove(ShardManifestPath(options_.dir, options_.name, options_.shard).c_str());
  binary_ = std::make_unique<AtomicFileWriter>(
      ShardBinaryPath(options_.dir, options_.name, options_.shard));
  ByteWriter header;
  for (char c : kHeaderMagic) header.Put<char>(c);
  header.Put<uint32_t>(kDatasetFormatVersion);
  header.Put<uint32_t>(kByteOrderMark);
  header.Put<uint32_t>(static_cast<uint32_t>(options_.kind));
  header.Put<uint32_t>(0);
  CAOA_CHECK_EQ(header.bytes().size(), kHeaderBytes);
  binary_->Write(header.bytes());
  offset_ = kHeaderBytes;
}

void DatasetShardWriter::Add(const CompletionSample& sample) {
  CAOA_CHECK(!committed_) << "Add after Commit";
  CAOA_CHECK(sample.kind == options_.kind)
      << "sample '" << sample.sample_id << "' is of kind " << DatasetKindName(sample.kind)
      << ", the shard holds " << DatasetKindName(options_.kind);
  CAOA_CHECK(!sample.sample_id.empty()) << "sample without an id";
  CAOA_CHECK(AllFinite(sample.object) && AllFinite(sample.context) && AllFinite(sample.target))
      << "sample '" << sample.sample_id << "' has a non-finite coordinate";
  const auto at = std::lower_bound(sorted_ids_.begin(), sorted_ids_.end(), sample.sample_id);
  CAOA_CHECK(at == sorted_ids_.end() || *at != sample.sample_id)
      << "duplicate sample id '" << sample.sample_id << "'";
  sorted_ids_.insert(at, sample.sample_id);

  const std::string record = EncodeRecord(sample);
  binary_->Write(record);
  Entry entry;
  entry.sample_id = sample.sample_id;
  entry.scene_id = sample.scene_id;
  entry.split = sample.split;
  entry.catid_cad = sample.catid_cad;
  entry.id_cad = sample.id_cad;
  entry.offset = offset_;
  entry.bytes = record.size();
  entry.num_object = static_cast<uint32_t>(sample.object.size());
  entry.num_context = static_cast<uint32_t>(sample.context.size());
  entry.num_target = static_cast<uint32_t>(sample.target.size());
  entries_.push_back(std::move(entry));
  offset_ += record.size();
}

void DatasetShardWriter::Commit(const std::string& report_json) {
  CAOA_CHECK(!committed_) << "Commit called twice";
  const Json report = ParseJsonObjectText(report_json, "dataset report");
  ByteWriter index;
  for (const Entry& entry : entries_) {
    index.Put<uint64_t>(entry.offset);
    index.Put<uint64_t>(entry.bytes);
  }
  ByteWriter footer;
  footer.Put<uint64_t>(offset_);
  footer.Put<uint64_t>(entries_.size());
  footer.Put<uint64_t>(WordChecksum(index.bytes().data(), index.bytes().size()));
  for (char c : kFooterMagic) footer.Put<char>(c);
  binary_->Write(index.bytes());
  binary_->Write(footer.bytes());
  const uint64_t file_bytes = offset_ + index.bytes().size() + footer.bytes().size();
  binary_->Commit();

  Json manifest;
  manifest["format"] = kManifestFormat;
  manifest["version"] = kDatasetFormatVersion;
  manifest["name"] = options_.name;
  manifest["kind"] = DatasetKindName(options_.kind);
  manifest["shard"] = options_.shard.ToString();
  manifest["seed"] = options_.seed;
  manifest["binary"] = Basename(binary_->path());
  manifest["file_bytes"] = file_bytes;
  manifest["num_samples"] = entries_.size();
  manifest["options"] = ParseJsonObjectText(options_.options_json, "dataset generator options");
  manifest["report"] = report;
  Json samples = Json::array();
  for (const Entry& entry : entries_) {
    samples.push_back({{"id", entry.sample_id},
                       {"scene", entry.scene_id},
                       {"split", entry.split},
                       {"catid_cad", entry.catid_cad},
                       {"id_cad", entry.id_cad},
                       {"offset", entry.offset},
                       {"bytes", entry.bytes},
                       {"object", entry.num_object},
                       {"context", entry.num_context},
                       {"target", entry.num_target}});
  }
  manifest["samples"] = std::move(samples);
  WriteManifest(ShardManifestPath(options_.dir, options_.name, options_.shard), manifest);
  committed_ = true;
}

// ---------------------------------------------------------------------------------------------
// Reader.

DatasetReader::DatasetReader(DatasetReader&& other) noexcept
    : shards_(std::move(other.shards_)),
      descriptors_(std::move(other.descriptors_)),
      entries_(std::move(other.entries_)) {
  other.descriptors_.clear();
}

DatasetReader& DatasetReader::operator=(DatasetReader&& other) noexcept {
  if (this != &other) {
    for (int descriptor : descriptors_) ::close(descriptor);
    shards_ = std::move(other.shards_);
    descriptors_ = std::move(other.descriptors_);
    entries_ = std::move(other.entries_);
    other.descriptors_.clear();
  }
  return *this;
}

DatasetReader::~DatasetReader() {
  for (int descriptor : descriptors_) ::close(descriptor);
}

namespace {

bool AnyShardOf(const std::string& dir, const std::string& name) {
  Shard shard;
  for (const std::string& path : ListFiles(dir, ".manifest.json")) {
    if (ParseManifestName(Basename(path), name, &shard)) return true;
  }
  return false;
}

// The names of the datasets in a folder, for error messages.
std::string DatasetNamesIn(const std::string& dir) {
  std::set<std::string> names;
  for (const std::string& path : ListFiles(dir, ".manifest.json")) {
    const std::string file = Basename(path);
    const size_t dot = file.find('.');
    if (dot != std::string::npos && dot > 0) names.insert(file.substr(0, dot));
  }
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text.empty() ? "none" : text;
}

}  // namespace

DatasetReader DatasetReader::Open(const std::string& dir, const std::string& requested_name) {
  CAOA_CHECK_INPUT(DirectoryExists(dir), dir, "dataset folder not found");
  // `caoa dataset sn-indoor` names its files after the kind without the dash ("snindoor"): the
  // kind's own name finds them too.
  std::string name = requested_name;
  std::string without_dashes;
  for (char c : requested_name) {
    if (c != '-') without_dashes += c;
  }
  if (!AnyShardOf(dir, name) && without_dashes != name && AnyShardOf(dir, without_dashes)) {
    name = without_dashes;
  }
  std::map<int, std::string> manifests;
  int count = 0;
  for (const std::string& path : ListFiles(dir, ".manifest.json")) {
    Shard shard;
    if (!ParseManifestName(Basename(path), name, &shard)) continue;
    CAOA_CHECK_INPUT(count == 0 || count == shard.count, path,
                     "shard count " << shard.count << " differs from another shard's " << count
                                    << " (files of two runs mixed?)");
    count = shard.count;
    manifests[shard.index] = path;
  }
  CAOA_CHECK_INPUT(count > 0, dir,
                   "no dataset '" << name << "' (" << name << ".<i>-of-<N>.manifest.json); "
                                  << "datasets in the folder: " << DatasetNamesIn(dir));
  for (int i = 0; i < count; ++i) {
    CAOA_CHECK_INPUT(
        manifests.count(i), dir,
        "dataset '" << name << "': shard " << i << "/" << count << " is missing (not built yet?)");
  }
  DatasetReader reader;
  for (const auto& [index, path] : manifests) reader.AddShard(path);
  for (size_t s = 1; s < reader.shards_.size(); ++s) {
    CAOA_CHECK_INPUT(reader.shards_[s].kind == reader.shards_[0].kind,
                     reader.shards_[s].manifest_path, "dataset kind differs from shard 0's");
  }
  return reader;
}

DatasetReader DatasetReader::OpenShard(const std::string& manifest_path) {
  DatasetReader reader;
  reader.AddShard(manifest_path);
  return reader;
}

void DatasetReader::AddShard(const std::string& manifest_path) {
  const Json manifest = ReadJsonFile(manifest_path);
  ShardInfo info = ParseShardManifest(manifest, manifest_path);
  const int descriptor = OpenShardBinary(info);
  descriptors_.push_back(descriptor);  // Closed by the destructor, also when a check throws.
  CheckShardHeader(descriptor, info);
  uint64_t index_offset = 0;
  const std::string index = ReadShardIndex(descriptor, info, &index_offset);
  const std::vector<SampleEntry> entries = MatchIndexToManifest(
      manifest.at("samples"), index, index_offset, info, static_cast<int>(shards_.size()));
  entries_.insert(entries_.end(), entries.begin(), entries.end());
  shards_.push_back(std::move(info));
}

CompletionSample DatasetReader::Read(size_t index) const {
  CAOA_CHECK_LT(index, entries_.size());
  const SampleEntry& entry = entries_[index];
  const ShardInfo& shard = shards_[entry.shard];
  std::string bytes(entry.bytes, '\0');
  ReadExactly(descriptors_[entry.shard], entry.offset, bytes.size(), bytes.data(),
              shard.binary_path);
  return DecodeRecord(bytes, shard.kind, shard.binary_path, entry);
}

std::vector<size_t> DatasetReader::IndicesOfSplit(const std::string& split) const {
  std::vector<size_t> indices;
  for (size_t i = 0; i < entries_.size(); ++i) {
    if (split.empty() || entries_[i].split == split) indices.push_back(i);
  }
  return indices;
}

bool IsCompleteShard(const std::string& manifest_path, const std::string& options_json) {
  try {
    if (!FileExists(manifest_path)) return false;
    const DatasetReader reader = DatasetReader::OpenShard(manifest_path);
    return ParseJsonText(reader.shards().front().options_json, manifest_path) ==
           ParseJsonText(options_json, "options");
  } catch (const Error&) {
    return false;
  }
}

// ---------------------------------------------------------------------------------------------
// Batch loader.

void LoaderOptions::Check() const {
  CAOA_CHECK_INPUT(batch_size >= 1, "batch_size", "must be >= 1");
  CAOA_CHECK_INPUT(object_points >= 1, "object_points", "must be >= 1");
  CAOA_CHECK_INPUT(context_points >= 0, "context_points", "must be >= 0");
  CAOA_CHECK_INPUT(target_points >= 1, "target_points", "must be >= 1");
  CAOA_CHECK_INPUT(prefetch_batches >= 0, "prefetch_batches", "must be >= 0");
  CAOA_CHECK_INPUT(split.empty() || split == "train" || split == "test", "split",
                   "'" << split << "': expected train, test or empty");
}

namespace {

// The sample's three point sets rotated by R_z(heading) * R_x(+90 deg): the model frame's +Y up
// becomes +Z up; the heading is uniform in [0, 2 pi).
CompletionSample TurnedToScanAxes(const CompletionSample& sample, Rng* rng) {
  const float heading = static_cast<float>(2.0 * M_PI * rng->Uniform());
  const Eigen::Matrix3f rotation =
      (Eigen::AngleAxisf(heading, Vector3f::UnitZ()) *
       Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Vector3f::UnitX()))
          .toRotationMatrix();
  CompletionSample turned = sample;
  for (Points* points : {&turned.object, &turned.context, &turned.target}) {
    for (Vector3f& p : *points) p = rotation * p;
  }
  return turned;
}

}  // namespace

void ResampleForBatch(const CompletionSample& sample, const LoaderOptions& options,
                      uint64_t sample_seed, float* inputs, float* targets, float* center) {
  CAOA_CHECK(!sample.object.empty()) << "sample '" << sample.sample_id << "' has no object";
  CAOA_CHECK(!sample.target.empty()) << "sample '" << sample.sample_id << "' has no target";
  Rng rng(sample_seed);
  if (options.synthetic_to_scan_axes && sample.kind != DatasetKind::kS2cCompletion) {
    const CompletionSample turned = TurnedToScanAxes(sample, &rng);
    LoaderOptions as_is = options;
    as_is.synthetic_to_scan_axes = false;
    ResampleForBatch(turned, as_is, rng.NextU64(), inputs, targets, center);
    return;
  }
  const Vector3f offset =
      options.center_on_object ? Aabb::FromPoints(sample.object).Center() : Vector3f::Zero();
  const size_t input_points = options.object_points + options.context_points;
  const bool has_context = options.context_points > 0 && !sample.context.empty();
  const size_t object_rows = has_context ? options.object_points : input_points;
  auto write_rows = [&](const Points& points, const std::vector<int>& picks, float flag,
                        float* rows) {
    for (size_t i = 0; i < picks.size(); ++i) {
      const Vector3f p = points[picks[i]] - offset;
      rows[4 * i + 0] = p.x();
      rows[4 * i + 1] = p.y();
      rows[4 * i + 2] = p.z();
      rows[4 * i + 3] = flag;
    }
  };
  write_rows(sample.object, ResampleIndices(sample.object.size(), object_rows, &rng), +1.0f,
             inputs);
  if (has_context) {
    write_rows(sample.context, ResampleIndices(sample.context.size(), options.context_points, &rng),
               -1.0f, inputs + 4 * object_rows);
  }
  const std::vector<int> target_picks =
      ResampleIndices(sample.target.size(), options.target_points, &rng);
  for (size_t i = 0; i < target_picks.size(); ++i) {
    const Vector3f p = sample.target[target_picks[i]] - offset;
    targets[3 * i + 0] = p.x();
    targets[3 * i + 1] = p.y();
    targets[3 * i + 2] = p.z();
  }
  for (int i = 0; i < 3; ++i) center[i] = offset[i];
}

BatchLoader::BatchLoader(const DatasetReader* reader, const LoaderOptions& options)
    : reader_(reader), options_(options) {
  CAOA_CHECK(reader_ != nullptr);
  options_.Check();
  indices_ = reader_->IndicesOfSplit(options_.split);
  CAOA_CHECK_INPUT(!indices_.empty(), reader_->shards().front().manifest_path,
                   "no samples in split '" << options_.split << "'");
  StartEpoch(0);
}

BatchLoader::~BatchLoader() {
  for (std::future<Batch>& batch : pending_) {
    if (batch.valid()) batch.wait();
  }
}

size_t BatchLoader::batches_per_epoch() const {
  const size_t size = options_.batch_size;
  return options_.drop_last ? indices_.size() / size : (indices_.size() + size - 1) / size;
}

void BatchLoader::StartEpoch(int epoch) {
  for (std::future<Batch>& batch : pending_) {
    if (batch.valid()) batch.wait();
  }
  pending_.clear();
  epoch_ = epoch;
  next_to_schedule_ = 0;
  order_ = indices_;
  if (options_.shuffle) {
    Rng rng(DeriveSeed(options_.seed, "loader-shuffle", static_cast<uint64_t>(epoch)));
    Shuffle(&order_, &rng);
  }
  Refill();
}

Batch BatchLoader::MakeBatch(const std::vector<size_t>& order, size_t batch_index,
                             int epoch) const {
  const size_t first = batch_index * options_.batch_size;
  const size_t last = std::min(order.size(), first + options_.batch_size);
  Batch batch;
  batch.size = static_cast<int>(last - first);
  batch.input_points = options_.object_points + options_.context_points;
  batch.target_points = options_.target_points;
  batch.inputs.resize(static_cast<size_t>(batch.size) * batch.input_points * 4);
  batch.targets.resize(static_cast<size_t>(batch.size) * batch.target_points * 3);
  batch.centers.resize(static_cast<size_t>(batch.size) * 3);
  const std::string tag = "loader-resample-epoch-" + std::to_string(epoch);
  for (size_t k = first; k < last; ++k) {
    const size_t row = k - first;
    const size_t index = order[k];
    batch.indices.push_back(index);
    ResampleForBatch(reader_->Read(index), options_, DeriveSeed(options_.seed, tag, index),
                     batch.inputs.data() + row * batch.input_points * 4,
                     batch.targets.data() + row * batch.target_points * 3,
                     batch.centers.data() + row * 3);
  }
  return batch;
}

void BatchLoader::Refill() {
  const size_t wanted = options_.prefetch_batches;
  while (pending_.size() < wanted && next_to_schedule_ < batches_per_epoch()) {
    // The task owns a copy of its part of the order, so that StartEpoch may reshuffle.
    const size_t first = next_to_schedule_++ * options_.batch_size;
    const size_t last = std::min(order_.size(), first + options_.batch_size);
    std::vector<size_t> part(order_.begin() + first, order_.begin() + last);
    const int epoch = epoch_;
    pending_.push_back(std::async(std::launch::async, [this, part = std::move(part), epoch] {
      return MakeBatch(part, 0, epoch);
    }));
  }
}

bool BatchLoader::Next(Batch* batch) {
  CAOA_CHECK(batch != nullptr);
  if (options_.prefetch_batches == 0) {
    if (next_to_schedule_ >= batches_per_epoch()) return false;
    *batch = MakeBatch(order_, next_to_schedule_++, epoch_);
    return true;
  }
  if (pending_.empty()) return false;
  std::future<Batch> front = std::move(pending_.front());
  pending_.pop_front();
  *batch = front.get();  // Rethrows an exception of the task (a corrupt record).
  Refill();
  return true;
}

}  // namespace caoa
