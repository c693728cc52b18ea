#include "caoa/io/ply.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

size_t TypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool ParseType(const std::string& name, PlyType* type) {
  static const std::map<std::string, PlyType> kTypes = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},     {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},   {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16}, {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},   {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  const auto it = kTypes.find(name);
  if (it == kTypes.end()) return false;
  *type = it->second;
  return true;
}

const char* TypeName(PlyType type) {
  switch (type) {
    case PlyType::kInt8: return "char";
    case PlyType::kUint8: return "uchar";
    case PlyType::kInt16: return "short";
    case PlyType::kUint16: return "ushort";
    case PlyType::kInt32: return "int";
    case PlyType::kUint32: return "uint";
    case PlyType::kFloat32: return "float";
    case PlyType::kFloat64: return "double";
  }
  return "?";
}

bool IsIntegerType(PlyType type) { return type != PlyType::kFloat32 && type != PlyType::kFloat64; }

// Decodes one binary value of `type` at `data` (bounds already checked).
double DecodeBinary(const char* data, PlyType type, bool swap) {
  unsigned char bytes[8];
  const size_t size = TypeSize(type);
  std::memcpy(bytes, data, size);
  if (swap) {
    for (size_t i = 0; i < size / 2; ++i) std::swap(bytes[i], bytes[size - 1 - i]);
  }
  switch (type) {
    case PlyType::kInt8: { int8_t v; std::memcpy(&v, bytes, 1); return v; }
    case PlyType::kUint8: { uint8_t v; std::memcpy(&v, bytes, 1); return v; }
    case PlyType::kInt16: { int16_t v; std::memcpy(&v, bytes, 2); return v; }
    case PlyType::kUint16: { uint16_t v; std::memcpy(&v, bytes, 2); return v; }
    case PlyType::kInt32: { int32_t v; std::memcpy(&v, bytes, 4); return v; }
    case PlyType::kUint32: { uint32_t v; std::memcpy(&v, bytes, 4); return v; }
    case PlyType::kFloat32: { float v; std::memcpy(&v, bytes, 4); return v; }
    case PlyType::kFloat64: { double v; std::memcpy(&v, bytes, 8); return v; }
  }
  return 0.0;
}

void EncodeBinary(double value, PlyType type, std::string* out) {
  char bytes[8];
  switch (type) {
    case PlyType::kInt8: { int8_t v = static_cast<int8_t>(value); std::memcpy(bytes, &v, 1); break; }
    case PlyType::kUint8: { uint8_t v = static_cast<uint8_t>(value); std::memcpy(bytes, &v, 1); break; }
    case PlyType::kInt16: { int16_t v = static_cast<int16_t>(value); std::memcpy(bytes, &v, 2); break; }
    case PlyType::kUint16: { uint16_t v = static_cast<uint16_t>(value); std::memcpy(bytes, &v, 2); break; }
    case PlyType::kInt32: { int32_t v = static_cast<int32_t>(value); std::memcpy(bytes, &v, 4); break; }
    case PlyType::kUint32: { uint32_t v = static_cast<uint32_t>(value); std::memcpy(bytes, &v, 4); break; }
    case PlyType::kFloat32: { float v = static_cast<float>(value); std::memcpy(bytes, &v, 4); break; }
    case PlyType::kFloat64: { std::memcpy(bytes, &value, 8); break; }
  }
  out->append(bytes, TypeSize(type));
}

// Header parsing. Returns the byte offset of the data section.
size_t ParseHeader(const std::string& contents, const std::string& path, PlyData* ply,
                   const PlyReadOptions& options) {
  CAOA_CHECK_INPUT(StartsWith(contents, "ply\n") || StartsWith(contents, "ply\r\n"), path,
                   "not a PLY file (missing 'ply' magic line)");
  size_t pos = 0;
  bool have_format = false;
  int line_number = 0;
  while (true) {
    const size_t newline = contents.find('\n', pos);
    CAOA_CHECK_INPUT(newline != std::string::npos, path, "truncated header (no end_header)");
    CAOA_CHECK_INPUT(newline - pos < 4096, path, "header line " << line_number + 1 << " too long");
    std::string line = contents.substr(pos, newline - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = newline + 1;
    ++line_number;
    if (line_number == 1) continue;  // "ply"
    const std::vector<std::string> words = SplitWhitespace(line);
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") {
      ply->comments.push_back(line.size() > keyword.size() + 1 ? line.substr(keyword.size() + 1)
                                                              : "");
    } else if (keyword == "format") {
      CAOA_CHECK_INPUT(words.size() == 3, path, "malformed format line '" << line << "'");
      if (words[1] == "ascii") {
        ply->format = PlyFormat::kAscii;
      } else if (words[1] == "binary_little_endian") {
        ply->format = PlyFormat::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        ply->format = PlyFormat::kBinaryBigEndian;
      } else {
        throw InputError(path, "unknown PLY format '" + words[1] + "'");
      }
      have_format = true;
    } else if (keyword == "element") {
      CAOA_CHECK_INPUT(words.size() == 3, path, "malformed element line '" << line << "'");
      const auto count = ParseInt(words[2]);
      CAOA_CHECK_INPUT(count && *count >= 0, path, "bad element count in '" << line << "'");
      CAOA_CHECK_INPUT(static_cast<uint64_t>(*count) <= options.max_element_count, path,
                       "element '" << words[1] << "' has " << *count << " rows, over the limit of "
                                   << options.max_element_count);
      PlyElement element;
      element.name = words[1];
      element.count = static_cast<size_t>(*count);
      ply->elements.push_back(std::move(element));
    } else if (keyword == "property") {
      CAOA_CHECK_INPUT(!ply->elements.empty(), path, "property before any element");
      PlyProperty property;
      if (words.size() == 5 && words[1] == "list") {
        property.is_list = true;
        CAOA_CHECK_INPUT(ParseType(words[2], &property.count_type) &&
                             IsIntegerType(property.count_type),
                         path, "bad list count type in '" << line << "'");
        CAOA_CHECK_INPUT(ParseType(words[3], &property.type), path,
                         "unknown type in '" << line << "'");
        property.name = words[4];
      } else {
        CAOA_CHECK_INPUT(words.size() == 3, path, "malformed property line '" << line << "'");
        CAOA_CHECK_INPUT(ParseType(words[1], &property.type), path,
                         "unknown type '" << words[1] << "'");
        property.name = words[2];
      }
      ply->elements.back().properties.push_back(property);
    } else {
      throw InputError(path, "unknown header keyword '" + keyword + "' on line " +
                                 std::to_string(line_number));
    }
  }
  CAOA_CHECK_INPUT(have_format, path, "header has no format line");
  for (const PlyElement& element : ply->elements) {
    // Rows without properties take no bytes: nothing bounds their count but the header.
    CAOA_CHECK_INPUT(element.count == 0 || !element.properties.empty(), path,
                     "element '" << element.name << "' has " << element.count
                                 << " rows but no properties");
  }
  return pos;
}

void AllocateColumns(PlyElement* element) {
  const size_t n = element->properties.size();
  element->scalars.assign(n, {});
  element->list_offsets.assign(n, {});
  element->list_values.assign(n, {});
  for (size_t p = 0; p < n; ++p) {
    if (element->properties[p].is_list) {
      element->list_offsets[p].reserve(element->count + 1);
      element->list_offsets[p].push_back(0);
    } else {
      element->scalars[p].reserve(element->count);
    }
  }
}

// Counts the values an element's columns will hold (one per scalar and one list offset per row)
// against options.max_total_values, before they are allocated. Counts are <= max_element_count
// and a header line has < 4096 bytes, so the sum cannot overflow.
void CountColumns(const PlyElement& element, const std::string& path,
                  const PlyReadOptions& options, uint64_t* values) {
  *values += static_cast<uint64_t>(element.count) * element.properties.size();
  CAOA_CHECK_INPUT(*values <= options.max_total_values, path,
                   "element '" << element.name << "' brings the values in memory over the limit of "
                               << options.max_total_values);
}

// Counts list items against options.max_total_values.
void CountListItems(size_t count, const PlyElement& element, size_t row, const std::string& path,
                    const PlyReadOptions& options, uint64_t* values) {
  *values += count;
  CAOA_CHECK_INPUT(*values <= options.max_total_values, path,
                   "'" << element.name << "' row " << row << ": over the limit of "
                       << options.max_total_values << " values in memory");
}

void ParseBinaryBody(const std::string& contents, size_t pos, const std::string& path,
                     const PlyReadOptions& options, PlyData* ply) {
  uint64_t values = 0;
  const bool swap = ply->format == PlyFormat::kBinaryBigEndian;  // Hosts are little endian.
  const char* data = contents.data();
  const size_t end = contents.size();
  for (PlyElement& element : ply->elements) {
    size_t min_row_bytes = 0;
    for (const PlyProperty& p : element.properties) {
      min_row_bytes += TypeSize(p.is_list ? p.count_type : p.type);
    }
    const size_t remaining = end - pos;
    CAOA_CHECK_INPUT(min_row_bytes == 0 || element.count <= remaining / min_row_bytes, path,
                     "header declares " << element.count << " '" << element.name
                                        << "' rows (at least " << min_row_bytes
                                        << " bytes each) but only " << remaining
                                        << " bytes remain: truncated file or wrong count");
    CountColumns(element, path, options, &values);
    AllocateColumns(&element);
    for (size_t row = 0; row < element.count; ++row) {
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (!property.is_list) {
          const size_t size = TypeSize(property.type);
          CAOA_CHECK_INPUT(pos + size <= end, path,
                           "truncated in '" << element.name << "' row " << row);
          element.scalars[p].push_back(DecodeBinary(data + pos, property.type, swap));
          pos += size;
          continue;
        }
        const size_t count_size = TypeSize(property.count_type);
        CAOA_CHECK_INPUT(pos + count_size <= end, path,
                         "truncated in '" << element.name << "' row " << row);
        const double count_value = DecodeBinary(data + pos, property.count_type, swap);
        pos += count_size;
        CAOA_CHECK_INPUT(count_value >= 0, path,
                         "negative list length in '" << element.name << "' row " << row);
        const size_t count = static_cast<size_t>(count_value);
        const size_t size = TypeSize(property.type);
        CAOA_CHECK_INPUT(count <= (end - pos) / size, path,
                         "list of " << count << " items in '" << element.name << "' row " << row
                                    << " runs past the end of the file");
        CountListItems(count, element, row, path, options, &values);
        for (size_t i = 0; i < count; ++i) {
          element.list_values[p].push_back(DecodeBinary(data + pos, property.type, swap));
          pos += size;
        }
        element.list_offsets[p].push_back(element.list_values[p].size());
      }
    }
  }
  CAOA_CHECK_INPUT(pos == end, path,
                   (end - pos) << " bytes of data after the last element: the header counts "
                                  "disagree with the data");
}

// Reads the next whitespace-separated number; false at end of data.
bool NextAsciiNumber(const std::string& contents, size_t* pos, double* value, bool* malformed) {
  const size_t end = contents.size();
  size_t i = *pos;
  while (i < end && std::isspace(static_cast<unsigned char>(contents[i]))) ++i;
  if (i >= end) {
    *pos = i;
    return false;
  }
  const char* first = contents.data() + i;
  const char* last = contents.data() + end;
  size_t token_end = i;
  while (token_end < end && !std::isspace(static_cast<unsigned char>(contents[token_end]))) {
    ++token_end;
  }
  const auto result = std::from_chars(first, contents.data() + token_end, *value);
  *malformed = result.ec != std::errc() || result.ptr != contents.data() + token_end;
  if (*malformed) {
    // from_chars rejects "nan"/"inf" spellings with a sign or case it does not know; try strtod.
    const std::string token(first, contents.data() + token_end);
    const auto parsed = ParseDouble(token);
    if (parsed) {
      *value = *parsed;
      *malformed = false;
    }
  }
  (void)last;
  *pos = token_end;
  return true;
}

void ParseAsciiBody(const std::string& contents, size_t pos, const std::string& path,
                    const PlyReadOptions& options, PlyData* ply) {
  uint64_t values = 0;
  for (PlyElement& element : ply->elements) {
    const size_t remaining = contents.size() - pos;
    const size_t per_row = std::max<size_t>(1, element.properties.size());
    // Each value takes at least one character plus a separator.
    CAOA_CHECK_INPUT(element.count <= remaining / per_row + 1, path,
                     "header declares " << element.count << " '" << element.name
                                        << "' rows but only " << remaining
                                        << " bytes remain: truncated file or wrong count");
    CountColumns(element, path, options, &values);
    AllocateColumns(&element);
    for (size_t row = 0; row < element.count; ++row) {
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        double value = 0.0;
        bool malformed = false;
        CAOA_CHECK_INPUT(NextAsciiNumber(contents, &pos, &value, &malformed), path,
                         "file ends in '" << element.name << "' row " << row << " of "
                                          << element.count);
        CAOA_CHECK_INPUT(!malformed, path,
                         "unparsable number in '" << element.name << "' row " << row);
        if (!property.is_list) {
          element.scalars[p].push_back(value);
          continue;
        }
        CAOA_CHECK_INPUT(value >= 0 && value == std::floor(value) &&
                             value <= static_cast<double>(contents.size() - pos),
                         path, "bad list length in '" << element.name << "' row " << row);
        const size_t count = static_cast<size_t>(value);
        CountListItems(count, element, row, path, options, &values);
        for (size_t i = 0; i < count; ++i) {
          CAOA_CHECK_INPUT(NextAsciiNumber(contents, &pos, &value, &malformed), path,
                           "file ends inside a list in '" << element.name << "' row " << row);
          CAOA_CHECK_INPUT(!malformed, path,
                           "unparsable number in '" << element.name << "' row " << row);
          element.list_values[p].push_back(value);
        }
        element.list_offsets[p].push_back(element.list_values[p].size());
      }
    }
  }
  double value = 0.0;
  bool malformed = false;
  CAOA_CHECK_INPUT(!NextAsciiNumber(contents, &pos, &value, &malformed), path,
                   "data after the last element: the header counts disagree with the data");
}

}  // namespace

int PlyElement::FindProperty(const std::string& property_name) const {
  for (size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property_name) return static_cast<int>(i);
  }
  return -1;
}

const PlyElement* PlyData::FindElement(const std::string& element_name) const {
  for (const PlyElement& element : elements) {
    if (element.name == element_name) return &element;
  }
  return nullptr;
}

PlyData ParsePly(const std::string& contents, const std::string& path,
                 const PlyReadOptions& options) {
  CAOA_CHECK_INPUT(!contents.empty(), path, "empty file");
  PlyData ply;
  const size_t data_start = ParseHeader(contents, path, &ply, options);
  if (ply.format == PlyFormat::kAscii) {
    ParseAsciiBody(contents, data_start, path, options, &ply);
  } else {
    ParseBinaryBody(contents, data_start, path, options, &ply);
  }
  return ply;
}

PlyData ReadPly(const std::string& path, const PlyReadOptions& options) {
  return ParsePly(ReadFileToString(path, options.max_file_bytes), path, options);
}

namespace {

void ReadVertices(const PlyData& ply, const std::string& path, Points* positions, Points* colors,
                  Points* normals, VertexAttributes* extra) {
  const PlyElement* vertex = ply.FindElement("vertex");
  CAOA_CHECK_INPUT(vertex != nullptr, path, "no 'vertex' element");
  const int x = vertex->FindProperty("x");
  const int y = vertex->FindProperty("y");
  const int z = vertex->FindProperty("z");
  CAOA_CHECK_INPUT(x >= 0 && y >= 0 && z >= 0, path, "vertex element lacks x, y or z");
  for (int p : {x, y, z}) {
    CAOA_CHECK_INPUT(!vertex->properties[p].is_list, path, "vertex coordinate is a list");
  }
  const size_t n = vertex->count;
  positions->resize(n);
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  for (size_t i = 0; i < n; ++i) {
    for (int p : {x, y, z}) {
      const double value = vertex->scalars[p][i];
      CAOA_CHECK_INPUT(std::isfinite(value), path,
                       "vertex " << i << " has a non-finite coordinate (NaN or infinity)");
      // A double beyond the float range would become an infinite coordinate.
      CAOA_CHECK_INPUT(std::fabs(value) <= kFloatMax, path,
                       "vertex " << i << " has a coordinate " << value
                                 << " out of the float range");
    }
    (*positions)[i] = Vector3f(vertex->scalars[x][i], vertex->scalars[y][i], vertex->scalars[z][i]);
  }
  const int r = vertex->FindProperty("red");
  const int g = vertex->FindProperty("green");
  const int b = vertex->FindProperty("blue");
  if (colors) colors->clear();
  if (colors && r >= 0 && g >= 0 && b >= 0) {
    for (int p : {r, g, b}) {
      CAOA_CHECK_INPUT(!vertex->properties[p].is_list, path,
                       "vertex colour '" << vertex->properties[p].name << "' is a list");
    }
    // Integer colours are 0..255; float colours are already 0..1.
    const double divisor = IsIntegerType(vertex->properties[r].type) ? 255.0 : 1.0;
    colors->resize(n);
    for (size_t i = 0; i < n; ++i) {
      (*colors)[i] = Vector3f(vertex->scalars[r][i] / divisor, vertex->scalars[g][i] / divisor,
                              vertex->scalars[b][i] / divisor);
    }
  }
  const int nx = vertex->FindProperty("nx");
  const int ny = vertex->FindProperty("ny");
  const int nz = vertex->FindProperty("nz");
  if (normals) normals->clear();
  if (normals && nx >= 0 && ny >= 0 && nz >= 0) {
    for (int p : {nx, ny, nz}) {
      CAOA_CHECK_INPUT(!vertex->properties[p].is_list, path,
                       "vertex normal '" << vertex->properties[p].name << "' is a list");
    }
    normals->resize(n);
    for (size_t i = 0; i < n; ++i) {
      (*normals)[i] = Vector3f(vertex->scalars[nx][i], vertex->scalars[ny][i],
                               vertex->scalars[nz][i]);
    }
  }
  if (extra) {
    extra->clear();
    static const char* kKnown[] = {"x", "y", "z", "red", "green", "blue", "nx", "ny", "nz"};
    for (size_t p = 0; p < vertex->properties.size(); ++p) {
      const PlyProperty& property = vertex->properties[p];
      if (property.is_list) continue;
      bool known = false;
      for (const char* name : kKnown) known = known || property.name == name;
      if (!known) (*extra)[property.name] = vertex->scalars[p];
    }
  }
}

}  // namespace

TriangleMesh PlyToMesh(const PlyData& ply, const std::string& path, VertexAttributes* extra) {
  TriangleMesh mesh;
  ReadVertices(ply, path, &mesh.vertices, &mesh.vertex_colors, nullptr, extra);
  const PlyElement* face = ply.FindElement("face");
  if (face == nullptr) return mesh;
  int indices = face->FindProperty("vertex_indices");
  if (indices < 0) indices = face->FindProperty("vertex_index");
  CAOA_CHECK_INPUT(indices >= 0 && face->properties[indices].is_list, path,
                   "face element lacks a vertex_indices list");
  const auto& offsets = face->list_offsets[indices];
  const auto& values = face->list_values[indices];
  const double n = static_cast<double>(mesh.vertices.size());
  mesh.faces.reserve(face->count);
  for (size_t f = 0; f < face->count; ++f) {
    const uint64_t begin = offsets[f];
    const uint64_t count = offsets[f + 1] - begin;
    CAOA_CHECK_INPUT(count >= 3, path, "face " << f << " has " << count << " vertices (< 3)");
    for (uint64_t k = 0; k < count; ++k) {
      const double v = values[begin + k];
      CAOA_CHECK_INPUT(v >= 0 && v < n && v == std::floor(v), path,
                       "face " << f << " indexes vertex " << v << " of " << n);
    }
    for (uint64_t k = 1; k + 1 < count; ++k) {  // Fan triangulation.
      mesh.faces.emplace_back(static_cast<int>(values[begin]), static_cast<int>(values[begin + k]),
                              static_cast<int>(values[begin + k + 1]));
    }
  }
  return mesh;
}

TriangleMesh ReadPlyMesh(const std::string& path, VertexAttributes* extra,
                         const PlyReadOptions& options) {
  return PlyToMesh(ReadPly(path, options), path, extra);
}

PointCloud ReadPlyPointCloud(const std::string& path, VertexAttributes* extra,
                             const PlyReadOptions& options) {
  const PlyData ply = ReadPly(path, options);
  PointCloud cloud;
  ReadVertices(ply, path, &cloud.points, &cloud.colors, &cloud.normals, extra);
  return cloud;
}

namespace {

void WritePly(const std::string& path, const Points& positions, const Points& colors,
              const Points& normals, const std::vector<Vector3i>* faces,
              const std::vector<PlyExtraProperty>& extra, const PlyWriteOptions& options) {
  const size_t n = positions.size();
  CAOA_CHECK(colors.empty() || colors.size() == n) << "colour count mismatch";
  CAOA_CHECK(normals.empty() || normals.size() == n) << "normal count mismatch";
  for (const PlyExtraProperty& property : extra) {
    CAOA_CHECK(property.values.size() == n) << "extra property '" << property.name << "' has "
                                            << property.values.size() << " values for " << n;
  }
  std::string out;
  out += "ply\n";
  switch (options.format) {
    case PlyFormat::kAscii: out += "format ascii 1.0\n"; break;
    case PlyFormat::kBinaryLittleEndian: out += "format binary_little_endian 1.0\n"; break;
    case PlyFormat::kBinaryBigEndian: out += "format binary_big_endian 1.0\n"; break;
  }
  if (!options.comment.empty()) out += "comment " + options.comment + "\n";
  out += "element vertex " + std::to_string(n) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (!normals.empty()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!colors.empty()) {
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (options.write_alpha) out += "property uchar alpha\n";
  }
  for (const PlyExtraProperty& property : extra) {
    out += std::string("property ") + TypeName(property.type) + " " + property.name + "\n";
  }
  if (faces) {
    out += "element face " + std::to_string(faces->size()) + "\n";
    out += "property list uchar int vertex_indices\n";
  }
  out += "end_header\n";

  auto to_byte = [](float c) {
    return static_cast<double>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
  };
  const bool ascii = options.format == PlyFormat::kAscii;
  const bool swap = options.format == PlyFormat::kBinaryBigEndian;
  auto emit = [&](double value, PlyType type, bool last) {
    if (ascii) {
      char buffer[64];
      if (IsIntegerType(type)) {
        std::snprintf(buffer, sizeof(buffer), "%lld", static_cast<long long>(value));
      } else {
        std::snprintf(buffer, sizeof(buffer), "%.9g", value);
      }
      out += buffer;
      out += last ? '\n' : ' ';
    } else {
      const size_t before = out.size();
      EncodeBinary(value, type, &out);
      if (swap) std::reverse(out.begin() + before, out.end());
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const bool has_more_after_xyz = !normals.empty() || !colors.empty() || !extra.empty();
    emit(positions[i].x(), PlyType::kFloat32, false);
    emit(positions[i].y(), PlyType::kFloat32, false);
    emit(positions[i].z(), PlyType::kFloat32, !has_more_after_xyz);
    if (!normals.empty()) {
      const bool more = !colors.empty() || !extra.empty();
      emit(normals[i].x(), PlyType::kFloat32, false);
      emit(normals[i].y(), PlyType::kFloat32, false);
      emit(normals[i].z(), PlyType::kFloat32, !more);
    }
    if (!colors.empty()) {
      const bool more = !extra.empty();
      emit(to_byte(colors[i].x()), PlyType::kUint8, false);
      emit(to_byte(colors[i].y()), PlyType::kUint8, false);
      emit(to_byte(colors[i].z()), PlyType::kUint8, !options.write_alpha && !more);
      if (options.write_alpha) emit(255, PlyType::kUint8, !more);
    }
    for (size_t e = 0; e < extra.size(); ++e) {
      emit(extra[e].values[i], extra[e].type, e + 1 == extra.size());
    }
  }
  if (faces) {
    for (const Vector3i& f : *faces) {
      CAOA_CHECK((f.array() >= 0).all() && (f.array() < static_cast<int>(n)).all())
          << "face index out of range";
      emit(3, PlyType::kUint8, false);
      emit(f[0], PlyType::kInt32, false);
      emit(f[1], PlyType::kInt32, false);
      emit(f[2], PlyType::kInt32, true);
    }
  }
  WriteFileAtomic(path, out);
}

}  // namespace

void WritePlyMesh(const std::string& path, const TriangleMesh& mesh,
                  const std::vector<PlyExtraProperty>& extra, const PlyWriteOptions& options) {
  WritePly(path, mesh.vertices, mesh.vertex_colors, {}, &mesh.faces, extra, options);
}

void WritePlyPointCloud(const std::string& path, const PointCloud& cloud,
                        const std::vector<PlyExtraProperty>& extra,
                        const PlyWriteOptions& options) {
  WritePly(path, cloud.points, cloud.colors, cloud.normals, nullptr, extra, options);
}

}  // namespace caoa
