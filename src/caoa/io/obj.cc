#include "caoa/io/obj.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

// A token of the file as it may appear in an error message: bytes outside printable ASCII as
// \xNN and at most 40 characters, so that a binary or garbage file does not put raw bytes (or
// terminal control sequences) into the log.
std::string Printable(const std::string& token) {
  constexpr size_t kMaxChars = 40;
  std::string text;
  for (size_t i = 0; i < token.size() && i < kMaxChars; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      text += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\x%02x", c);
      text += escaped;
    }
  }
  if (token.size() > kMaxChars) text += "...";
  return text;
}

// Resolves an OBJ vertex reference ("7", "7/2", "7//3", "-1/4/4") to a 0-based index.
int ResolveIndex(const std::string& token, size_t vertex_count, const std::string& path,
                 size_t line_number) {
  const std::string first = token.substr(0, token.find('/'));
  const auto value = ParseInt(first);
  CAOA_CHECK_INPUT(value.has_value(), path,
                   "line " << line_number << ": bad face vertex '" << Printable(token) << "'");
  long long index = *value;
  if (index < 0) index += static_cast<long long>(vertex_count) + 1;  // Relative reference.
  CAOA_CHECK_INPUT(index >= 1 && index <= static_cast<long long>(vertex_count), path,
                   "line " << line_number << ": face references vertex " << *value << " but only "
                           << vertex_count << " are defined");
  return static_cast<int>(index - 1);
}

}  // namespace

TriangleMesh ParseObj(const std::string& contents, const std::string& path,
                      const ObjReadOptions& options) {
  CAOA_CHECK_INPUT(!contents.empty(), path, "empty file");
  TriangleMesh mesh;
  size_t pos = 0;
  size_t line_number = 0;
  while (pos < contents.size()) {
    size_t newline = contents.find('\n', pos);
    if (newline == std::string::npos) newline = contents.size();
    CAOA_CHECK_INPUT(newline - pos <= options.max_line_bytes, path,
                     "line " << line_number + 1 << " is " << newline - pos
                             << " bytes long, over the limit of " << options.max_line_bytes);
    const std::string line = contents.substr(pos, newline - pos);
    pos = newline + 1;
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> words = SplitWhitespace(line);
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    if (keyword == "v") {
      CAOA_CHECK_INPUT(words.size() >= 4, path,
                       "line " << line_number << ": vertex needs three coordinates");
      Vector3f v;
      for (int k = 0; k < 3; ++k) {
        const auto value = ParseDouble(words[k + 1]);
        CAOA_CHECK_INPUT(value.has_value(), path,
                         "line " << line_number << ": bad number '" << Printable(words[k + 1])
                                 << "'");
        CAOA_CHECK_INPUT(std::isfinite(*value), path,
                         "line " << line_number << ": non-finite coordinate");
        // Finite doubles beyond the float range (1e39) would become infinite vertices.
        CAOA_CHECK_INPUT(std::fabs(*value) <= std::numeric_limits<float>::max(), path,
                         "line " << line_number << ": coordinate " << Printable(words[k + 1])
                                 << " is out of the float range");
        v[k] = static_cast<float>(*value);
      }
      CAOA_CHECK_INPUT(mesh.vertices.size() < options.max_vertices, path,
                       "line " << line_number << ": more than " << options.max_vertices
                               << " vertices");
      mesh.vertices.push_back(v);
    } else if (keyword == "f") {
      CAOA_CHECK_INPUT(words.size() >= 4, path,
                       "line " << line_number << ": face has fewer than three vertices");
      std::vector<int> polygon;
      polygon.reserve(words.size() - 1);
      for (size_t k = 1; k < words.size(); ++k) {
        polygon.push_back(ResolveIndex(words[k], mesh.vertices.size(), path, line_number));
      }
      CAOA_CHECK_INPUT(mesh.faces.size() + polygon.size() - 2 <= options.max_triangles, path,
                       "line " << line_number << ": more than " << options.max_triangles
                               << " triangles");
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh.faces.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      }
    } else if (keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "g" ||
               keyword == "o" || keyword == "s" || keyword == "usemtl" || keyword == "mtllib" ||
               keyword == "l" || keyword == "p") {
      // Texture coordinates, normals, groups and materials carry no geometry caoa uses.
    } else {
      throw InputError(path, StrCat("line ", line_number, ": unknown OBJ keyword '", Printable(keyword), "'"));
    }
  }
  CAOA_CHECK_INPUT(!mesh.vertices.empty(), path, "no vertices");
  return mesh;
}

TriangleMesh ReadObj(const std::string& path, const ObjReadOptions& options) {
  return ParseObj(ReadFileToString(path, options.max_file_bytes), path, options);
}

void WriteObj(const std::string& path, const TriangleMesh& mesh,
              const std::string& header_comment) {
  std::string out;
  out.reserve(40 * mesh.vertices.size() + 30 * mesh.faces.size() + 64);
  if (!header_comment.empty()) out += "# " + header_comment + "\n";
  char buffer[128];
  for (const Vector3f& v : mesh.vertices) {
    std::snprintf(buffer, sizeof(buffer), "v %.7g %.7g %.7g\n", v.x(), v.y(), v.z());
    out += buffer;
  }
  const int n = static_cast<int>(mesh.vertices.size());
  for (const Vector3i& f : mesh.faces) {
    CAOA_CHECK((f.array() >= 0).all() && (f.array() < n).all()) << "face index out of range";
    std::snprintf(buffer, sizeof(buffer), "f %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1);
    out += buffer;
  }
  WriteFileAtomic(path, out);
}

}  // namespace caoa
