#include "caoa/pipeline/cad_pool_index.h"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "caoa/io/json.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/util/binary_io.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

constexpr char kPointsMagic[8] = {'C', 'A', 'O', 'A', 'P', 'T', 'S', '1'};
constexpr uint32_t kMaxKeyBytes = 256;

std::string NowUtc() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return text;
}

}  // namespace

std::string CadPoolIndexDir(const std::string& library_root) {
  return JoinPaths(library_root, kCadPoolIndexFolder);
}

IndexedMeshFile StatMeshFile(const std::string& path) {
  struct stat info;
  CAOA_CHECK_INPUT(stat(path.c_str(), &info) == 0, path, "cannot stat: " << std::strerror(errno));
  IndexedMeshFile file;
  file.size = static_cast<uint64_t>(info.st_size);
  file.mtime_ns = static_cast<int64_t>(info.st_mtim.tv_sec) * 1000000000LL + info.st_mtim.tv_nsec;
  return file;
}

IndexedPoints::IndexedPoints(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  CAOA_CHECK_INPUT(in_.good(), path, "cannot open the index's points");
  // The header and the offset table: magic, u32 count, u32 models, then per model its key and
  // u64 offset, then u64 checksum of the table.
  char magic[8];
  uint32_t count = 0, models = 0;
  in_.read(magic, 8);
  in_.read(reinterpret_cast<char*>(&count), 4);
  in_.read(reinterpret_cast<char*>(&models), 4);
  CAOA_CHECK_INPUT(in_.good() && std::memcmp(magic, kPointsMagic, 8) == 0, path,
                   "not a caoa points index (magic CAOAPTS1)");
  CAOA_CHECK_INPUT(count > 0 && count <= (1u << 20) && models <= (1u << 24), path,
                   "implausible header: " << count << " points x " << models << " models");
  count_ = static_cast<int>(count);
  ByteWriter table;
  for (uint32_t m = 0; m < models; ++m) {
    uint32_t length = 0;
    in_.read(reinterpret_cast<char*>(&length), 4);
    CAOA_CHECK_INPUT(in_.good() && length > 0 && length <= kMaxKeyBytes, path,
                     "offset table entry " << m << ": bad key length");
    std::string key(length, '\0');
    uint64_t offset = 0;
    in_.read(key.data(), length);
    in_.read(reinterpret_cast<char*>(&offset), 8);
    CAOA_CHECK_INPUT(in_.good(), path, "truncated offset table");
    table.PutString(key);
    table.Put(offset);
    offsets_[key] = offset;
  }
  uint64_t checksum = 0;
  in_.read(reinterpret_cast<char*>(&checksum), 8);
  CAOA_CHECK_INPUT(
      in_.good() && checksum == WordChecksum(table.bytes().data(), table.bytes().size()), path,
      "offset table checksum mismatch");
}

Points IndexedPoints::Read(const std::string& key) {
  const auto it = offsets_.find(key);
  CAOA_CHECK(it != offsets_.end()) << key << " is not in " << path_;
  std::string block(static_cast<size_t>(count_) * 3 * sizeof(float) + 8, '\0');
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(it->second));
  in_.read(block.data(), static_cast<std::streamsize>(block.size()));
  CAOA_CHECK_INPUT(in_.good(), path_, "truncated points of " << key);
  uint64_t checksum = 0;
  const size_t data_bytes = block.size() - 8;
  std::memcpy(&checksum, block.data() + data_bytes, 8);
  CAOA_CHECK_INPUT(checksum == WordChecksum(block.data(), data_bytes), path_,
                   "checksum mismatch in the points of " << key);
  Points points(static_cast<size_t>(count_));
  for (int i = 0; i < count_; ++i) {
    std::memcpy(points[i].data(), block.data() + 12 * static_cast<size_t>(i), 12);
    CAOA_CHECK_INPUT(points[i].allFinite(), path_, "non-finite point in " << key);
  }
  return points;
}

void IndexedPoints::Write(const std::string& path, int count,
                          const std::map<std::string, Points>& points) {
  ByteWriter header, table, blocks;
  header.PutBytes(kPointsMagic, 8);
  header.Put(static_cast<uint32_t>(count));
  header.Put(static_cast<uint32_t>(points.size()));
  // Offsets are absolute: header + table (keys, offsets, checksum) come first.
  size_t table_bytes = 0;
  for (const auto& [key, unused] : points) table_bytes += 4 + key.size() + 8;
  const uint64_t blocks_start = header.bytes().size() + table_bytes + 8;
  for (const auto& [key, model_points] : points) {
    CAOA_CHECK(static_cast<int>(model_points.size()) == count && !key.empty() &&
               key.size() <= kMaxKeyBytes)
        << key << ": " << model_points.size() << " points where " << count << " are indexed";
    table.PutString(key);
    table.Put(static_cast<uint64_t>(blocks_start + blocks.bytes().size()));
    const size_t at = blocks.bytes().size();
    for (const Vector3f& p : model_points) blocks.PutBytes(p.data(), 12);
    blocks.Put(WordChecksum(blocks.bytes().data() + at, blocks.bytes().size() - at));
  }
  std::string bytes = header.bytes();
  bytes += table.bytes();
  const uint64_t checksum = WordChecksum(table.bytes().data(), table.bytes().size());
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  bytes += blocks.bytes();
  WriteFileAtomic(path, bytes);
}

bool ReadCadPoolIndex(const std::string& dir, CadPoolIndexInfo* info,
                      std::map<std::string, IndexedMeshFile>* mesh_files) {
  const std::string info_path = JoinPaths(dir, "index.json");
  if (!FileExists(info_path)) return false;
  const Json json = ReadJsonFile(info_path);
  try {
    info->version = json.at("version").get<int>();
    CAOA_CHECK_INPUT(info->version == kCadPoolIndexVersion, info_path,
                     "index version " << info->version << " (this caoa reads "
                                      << kCadPoolIndexVersion
                                      << "): rebuild it with `caoa library index`");
    info->models = json.at("models").get<int>();
    info->point_counts = json.at("point_counts").get<std::vector<int>>();
    info->retrieval_tag = json.at("retrieval_tag").get<std::string>();
    info->sem_tag = json.value("sem_tag", std::string());
    info->created_utc = json.value("created_utc", std::string());
    info->build_seconds = json.value("build_seconds", 0.0);
  } catch (const Json::exception& error) {
    throw InputError(info_path, std::string("malformed index: ") + error.what());
  }
  const std::string files_path = JoinPaths(dir, "mesh_files.json");
  const Json files = ReadJsonFile(files_path);
  CAOA_CHECK_INPUT(files.is_object(), files_path, "not an object of model keys");
  mesh_files->clear();
  for (const auto& [key, value] : files.items()) {
    CAOA_CHECK_INPUT(value.is_array() && value.size() == 3 && value[0].is_number_unsigned() &&
                         value[1].is_number_integer() && value[2].is_string() &&
                         value[2].get<std::string>().size() == 64,
                     files_path, key << ": expected [size, mtime_ns, sha256]");
    IndexedMeshFile file;
    file.size = value[0].get<uint64_t>();
    file.mtime_ns = value[1].get<int64_t>();
    file.sha256 = value[2].get<std::string>();
    mesh_files->emplace(key, file);
  }
  return true;
}

void WriteCadPoolIndexInfo(const std::string& dir, const CadPoolIndexInfo& info) {
  Json json;
  json["version"] = info.version;
  json["models"] = info.models;
  json["point_counts"] = info.point_counts;
  json["retrieval_tag"] = info.retrieval_tag;
  json["sem_tag"] = info.sem_tag;
  json["created_utc"] = info.created_utc;
  json["build_seconds"] = info.build_seconds;
  WriteJsonFile(JoinPaths(dir, "index.json"), json);
}

void WriteIndexedMeshFiles(const std::string& dir,
                           const std::map<std::string, IndexedMeshFile>& mesh_files) {
  Json json = Json::object();
  for (const auto& [key, file] : mesh_files) {
    json[key] = Json::array({file.size, file.mtime_ns, file.sha256});
  }
  WriteJsonFile(JoinPaths(dir, "mesh_files.json"), json, -1);
}

void CadPoolIndexOptions::Check() const {
  CAOA_CHECK_INPUT(!library.empty() && DirectoryExists(library),
                   library.empty() ? "--library" : library, "not a CAD library folder");
  CAOA_CHECK_INPUT(!models_dir.empty() && DirectoryExists(models_dir),
                   models_dir.empty() ? "--models" : models_dir, "not a weights folder");
  CAOA_CHECK_INPUT(num_threads >= 0, "--threads", "must be >= 0");
}

CadPoolIndexReport BuildCadPoolIndex(const CadPoolIndexOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  CadPoolIndexReport report;
  report.index_dir = CadPoolIndexDir(options.library);
  CreateDirectories(report.index_dir);
  // A rebuild that stops half-way must not leave the old index.json over new files.
  std::remove(JoinPaths(report.index_dir, "index.json").c_str());
  AlignerOptions aligner_options;
  aligner_options.num_threads = options.num_threads;
  SceneAligner aligner(options.library, options.models_dir, aligner_options);
  report.info = aligner.WriteLibraryIndex(report.index_dir, &report.unreadable);
  report.info.created_utc = NowUtc();
  report.info.build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteCadPoolIndexInfo(report.index_dir, report.info);
  return report;
}

}  // namespace caoa
