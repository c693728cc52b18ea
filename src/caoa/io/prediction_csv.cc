#include "caoa/io/prediction_csv.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

const char* const kColumnNames[12] = {"catid_cad", "id_cad", "tx", "ty", "tz", "qw",
                                      "qx",        "qy",     "qz", "sx", "sy", "sz"};

// Python's str.isspace() on ASCII, which float() strips.
bool IsPythonSpace(unsigned char c) {
  return c == ' ' || (c >= '\t' && c <= '\r') || (c >= 0x1c && c <= 0x1f);
}

bool IsBlank(const std::string& text) {
  for (unsigned char c : text) {
    if (!IsPythonSpace(c)) return false;
  }
  return true;
}

struct CsvRecord {
  int line = 0;
  std::vector<std::string> fields;
};

// Python's csv.reader (dialect excel: delimiter ',', quotechar '"', doublequote, strict=False, no
// escape char) over a file opened in text mode, whose universal newlines turn CRLF and CR into LF.
// A port of the state machine of CPython's Modules/_csv.c.
class PythonCsvReader {
 public:
  PythonCsvReader(const std::string& path, const std::string& raw) : path_(path) {
    text_.reserve(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] == '\r') {
        text_ += '\n';
        if (i + 1 < raw.size() && raw[i + 1] == '\n') ++i;
      } else {
        text_ += raw[i];
      }
    }
  }

  std::vector<CsvRecord> ReadAll() {
    std::vector<CsvRecord> records;
    int line = 0;
    size_t pos = 0;
    while (pos < text_.size()) {
      ++line;
      if (state_ == kStartRecord) record_line_ = line;
      size_t end = text_.find('\n', pos);
      end = end == std::string::npos ? text_.size() : end + 1;  // The line keeps its '\n'.
      for (size_t i = pos; i < end; ++i) Process(text_[i], line);
      Process(kEol, line);
      pos = end;
      if (state_ == kStartRecord) Emit(&records);
    }
    if (state_ != kStartRecord) {  // End of file inside a quoted field: saved as it is.
      SaveField();
      state_ = kStartRecord;
      Emit(&records);
    }
    return records;
  }

 private:
  static constexpr int kEol = -1;
  enum State {
    kStartRecord,
    kStartField,
    kInField,
    kInQuotedField,
    kQuoteInQuotedField,
    kEatNewline
  };

  void Add(char c, int line) {
    CAOA_CHECK_INPUT(field_.size() < kMaxCsvFieldChars, path_,
                     "line " << line << ": a field longer than " << kMaxCsvFieldChars
                             << " characters (Python's csv module, and so the public Scan2CAD "
                                "evaluator, stops there too)");
    field_ += c;
  }
  void SaveField() {
    fields_.push_back(std::move(field_));
    field_.clear();
  }
  void EndOfField(int c) {
    SaveField();
    state_ = c == kEol ? kStartRecord : kEatNewline;
  }
  void Emit(std::vector<CsvRecord>* records) {
    // csv.reader returns [] for an empty line (the public script then stops with an IndexError)
    // and [' '] for spaces only (a key that matches nothing): both are left out here.
    const bool blank = fields_.empty() || (fields_.size() == 1 && IsBlank(fields_[0]));
    if (!blank) {
      CAOA_CHECK_INPUT(records->size() < kMaxPredictionRows, path_,
                       "line " << record_line_ << ": more than " << kMaxPredictionRows << " rows");
      records->push_back({record_line_, std::move(fields_)});
    }
    fields_.clear();
  }

  void Process(int c, int line) {
    switch (state_) {
      case kStartRecord:
        if (c == kEol) return;  // An empty line: the record [] (see Emit).
        if (c == '\n') {
          state_ = kEatNewline;
          return;
        }
        state_ = kStartField;
        [[fallthrough]];
      case kStartField:
        if (c == '\n' || c == kEol) {
          EndOfField(c);
        } else if (c == '"') {
          state_ = kInQuotedField;
        } else if (c == ',') {
          SaveField();
        } else {
          Add(static_cast<char>(c), line);
          state_ = kInField;
        }
        return;
      case kInField:
        if (c == '\n' || c == kEol) {
          EndOfField(c);
        } else if (c == ',') {
          SaveField();
          state_ = kStartField;
        } else {
          Add(static_cast<char>(c), line);
        }
        return;
      case kInQuotedField:
        if (c == kEol) return;  // The field goes on on the next line (its '\n' was added).
        if (c == '"') {
          state_ = kQuoteInQuotedField;
        } else {
          Add(static_cast<char>(c), line);
        }
        return;
      case kQuoteInQuotedField:
        if (c == '"') {  // "" inside a quoted field: one quote.
          Add('"', line);
          state_ = kInQuotedField;
        } else if (c == ',') {
          SaveField();
          state_ = kStartField;
        } else if (c == '\n' || c == kEol) {
          EndOfField(c);
        } else {  // strict=False: text after the closing quote is kept ("ab"c -> abc).
          Add(static_cast<char>(c), line);
          state_ = kInField;
        }
        return;
      case kEatNewline:
        if (c == kEol) state_ = kStartRecord;
        return;  // Only '\n' or the end of the line can follow a '\n' here.
    }
  }

  std::string path_;
  std::string text_;
  State state_ = kStartRecord;
  std::vector<std::string> fields_;
  std::string field_;
  int record_line_ = 0;
};

// Unit quaternion from raw components without overflow; all zero for a zero quaternion, NaN when
// a component is not finite.
Eigen::Quaterniond NormalisedOrMarked(const Eigen::Vector4d& wxyz) {
  if (!wxyz.allFinite()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return Eigen::Quaterniond(nan, nan, nan, nan);
  }
  const double largest = wxyz.cwiseAbs().maxCoeff();
  if (largest == 0.0) return Eigen::Quaterniond(0, 0, 0, 0);
  const Eigen::Vector4d q = (wxyz / largest).normalized();
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

// |q| of a finite quaternion, computed without overflow (inf only when |q| itself overflows).
double SafeNorm(const Eigen::Vector4d& wxyz) {
  const double largest = wxyz.cwiseAbs().maxCoeff();
  return largest == 0.0 ? 0.0 : largest * (wxyz / largest).norm();
}

PredictionRow RowFromRecord(const std::string& path, CsvRecord record, bool first) {
  PredictionRow row;
  row.path = path;
  row.line = record.line;
  const std::vector<std::string>& fields = record.fields;
  row.num_fields = static_cast<int>(fields.size());
  if (!fields.empty()) row.catid_cad = fields[0];
  if (fields.size() > 1) row.id_cad = fields[1];
  double values[10];
  bool any_number = false;
  for (int k = 0; k < 10; ++k) {
    const size_t column = k + 2;
    if (column >= fields.size()) {
      if (row.error.empty()) {
        row.error = StrCat("expected 12 columns, got ", fields.size());
      }
      continue;
    }
    const std::optional<double> value = ParsePythonFloat(fields[column]);
    if (value) {
      values[k] = *value;
      any_number = true;
    } else if (row.error.empty()) {
      row.error = StrCat("column ", column + 1, " (", kColumnNames[column], ") is not a number: '",
                         fields[column], "'");
    }
  }
  row.header = first && !any_number;
  if (!row.error.empty()) return row;
  const Eigen::Vector3d t(values[0], values[1], values[2]);
  row.raw_wxyz = Eigen::Vector4d(values[3], values[4], values[5], values[6]);
  const Eigen::Vector3d s(values[7], values[8], values[9]);
  row.pose.translation = t;
  row.pose.rotation = NormalisedOrMarked(row.raw_wxyz);
  row.pose.scale = s;
  return row;
}

std::string FormatVector(const double* v, int n) {
  std::string out = "(";
  char buffer[64];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buffer, sizeof(buffer), "%s%.9g", i ? ", " : "", v[i]);
    out += buffer;
  }
  return out + ")";
}

bool HasSurroundingSpace(const std::string& text) {
  return !text.empty() && (IsPythonSpace(text.front()) || IsPythonSpace(text.back()));
}

// A field as Python's csv.writer (QUOTE_MINIMAL) writes it.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::optional<double> ParsePythonFloat(const std::string& text) {
  size_t begin = 0, end = text.size();
  while (begin < end && IsPythonSpace(text[begin])) ++begin;
  while (end > begin && IsPythonSpace(text[end - 1])) --end;
  if (begin == end) return std::nullopt;
  const std::string s = text.substr(begin, end - begin);
  size_t i = 0;
  std::string clean;
  bool negative = false;
  if (s[i] == '+' || s[i] == '-') {
    negative = s[i] == '-';
    clean += s[i++];
  }
  std::string rest = s.substr(i);
  for (char& c : rest) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (rest == "inf" || rest == "infinity") {
    const double inf = std::numeric_limits<double>::infinity();
    return negative ? -inf : inf;
  }
  if (rest == "nan") return std::numeric_limits<double>::quiet_NaN();
  // digitpart = digit (["_"] digit)*
  auto digits = [&]() {
    if (i >= s.size() || !std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    clean += s[i++];
    while (i < s.size()) {
      if (std::isdigit(static_cast<unsigned char>(s[i]))) {
        clean += s[i++];
      } else if (s[i] == '_' && i + 1 < s.size() &&
                 std::isdigit(static_cast<unsigned char>(s[i + 1]))) {
        ++i;
      } else {
        break;
      }
    }
    return true;
  };
  const bool integer_digits = digits();
  bool fraction_digits = false;
  if (i < s.size() && s[i] == '.') {
    clean += s[i++];
    fraction_digits = digits();
  }
  if (!integer_digits && !fraction_digits) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    clean += s[i++];
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) clean += s[i++];
    if (!digits()) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  // Overflow gives +-HUGE_VAL (= +-inf) and underflow 0 or a denormal, as Python's float().
  return std::strtod(clean.c_str(), nullptr);
}

std::vector<PredictionRowIssue> FindPredictionRowIssues(const PredictionRow& row) {
  std::vector<PredictionRowIssue> issues;
  if (!row.error.empty()) return issues;
  if (row.num_fields > 12) issues.push_back(PredictionRowIssue::kExtraFields);
  const bool finite =
      row.pose.translation.allFinite() && row.raw_wxyz.allFinite() && row.pose.scale.allFinite();
  if (!finite) issues.push_back(PredictionRowIssue::kNonFinite);
  const Eigen::Vector3d& s = row.pose.scale;
  if (s.x() <= 0 || s.y() <= 0 || s.z() <= 0) {
    issues.push_back(PredictionRowIssue::kScaleNotPositive);
  }
  if (row.raw_wxyz.allFinite()) {
    if (row.raw_wxyz.cwiseAbs().maxCoeff() == 0.0) {
      issues.push_back(PredictionRowIssue::kZeroQuaternion);
    } else if (!(std::abs(SafeNorm(row.raw_wxyz) - 1.0) <= kUnitQuaternionTolerance)) {
      issues.push_back(PredictionRowIssue::kNonUnitQuaternion);
    }
  }
  return issues;
}

std::string DescribePredictionRowIssue(const PredictionRow& row, PredictionRowIssue issue) {
  const double t[3] = {row.pose.translation.x(), row.pose.translation.y(),
                       row.pose.translation.z()};
  const double q[4] = {row.raw_wxyz[0], row.raw_wxyz[1], row.raw_wxyz[2], row.raw_wxyz[3]};
  const double s[3] = {row.pose.scale.x(), row.pose.scale.y(), row.pose.scale.z()};
  switch (issue) {
    case PredictionRowIssue::kExtraFields:
      return StrCat(row.num_fields,
                    " columns: those after the 12th are ignored, as by the public "
                    "script");
    case PredictionRowIssue::kNonFinite:
      return "a NaN or infinite number (t " + FormatVector(t, 3) + ", q " + FormatVector(q, 4) +
             ", s " + FormatVector(s, 3) + "): scored as a miss";
    case PredictionRowIssue::kScaleNotPositive:
      return "scale " + FormatVector(s, 3) +
             " is not positive: scored with the formula as it is, 100 |mean(s / s_gt) - 1|, as by "
             "the public script (usually a miss)";
    case PredictionRowIssue::kZeroQuaternion:
      return "zero quaternion: rotation error 180 degrees, as in the public script";
    case PredictionRowIssue::kNonUnitQuaternion: {
      char norm[64];
      std::snprintf(norm, sizeof(norm), "%.9g", SafeNorm(row.raw_wxyz));
      return "quaternion " + FormatVector(q, 4) + " has norm " + norm +
             ": normalised here; the public script uses it as it is, so its score can differ";
    }
  }
  return "";
}

void CheckPredictionRowScorable(const PredictionRow& row, bool strict) {
  CAOA_CHECK_INPUT(row.error.empty(), row.path, "line " << row.line << ": " << row.error);
  if (!strict) return;
  const std::vector<PredictionRowIssue> issues = FindPredictionRowIssues(row);
  if (!issues.empty()) {
    throw InputError(
        row.path, StrCat("line ", row.line, ": ", DescribePredictionRowIssue(row, issues.front()),
                         " (refused with --strict)"));
  }
}

std::vector<PredictionRow> ReadPredictionRows(const std::string& path) {
  const std::string text = ReadFileToString(path, 64 << 20);
  std::vector<CsvRecord> records = PythonCsvReader(path, text).ReadAll();
  std::vector<PredictionRow> rows;
  rows.reserve(records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    rows.push_back(RowFromRecord(path, std::move(records[i]), i == 0));
  }
  return rows;
}

std::vector<PredictionRow> ReadPredictionCsv(const std::string& path) {
  std::vector<PredictionRow> rows = ReadPredictionRows(path);
  CAOA_CHECK_INPUT(!rows.empty(), path,
                   "empty file (expected at least the header row catid_cad,id_cad,tx,...)");
  std::vector<PredictionRow> data;
  data.reserve(rows.size());
  for (PredictionRow& row : rows) {
    if (row.header) continue;
    CheckPredictionRowScorable(row, /*strict=*/true);
    CAOA_CHECK_INPUT(!HasSurroundingSpace(row.catid_cad) && !HasSurroundingSpace(row.id_cad), path,
                     "line " << row.line << ": spaces around the CAD id '" << row.catid_cad << "','"
                             << row.id_cad << "' (the public script would match no model)");
    data.push_back(std::move(row));
  }
  return data;
}

void WritePredictionCsv(const std::string& path, const std::vector<PredictionRow>& rows) {
  std::string out = "catid_cad,id_cad,tx,ty,tz,qw,qx,qy,qz,sx,sy,sz\n";
  char buffer[512];
  for (const PredictionRow& row : rows) {
    const Pose9& p = row.pose;
    const auto q = p.RotationWxyz();
    std::snprintf(buffer, sizeof(buffer), ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  p.translation.x(), p.translation.y(), p.translation.z(), q[0], q[1], q[2], q[3],
                  p.scale.x(), p.scale.y(), p.scale.z());
    out += CsvField(row.catid_cad) + "," + CsvField(row.id_cad) + buffer;
  }
  WriteFileAtomic(path, out);
}

std::map<std::string, std::vector<PredictionRow>> ReadPredictionFolder(const std::string& dir) {
  std::map<std::string, std::vector<PredictionRow>> predictions;
  for (const std::string& file : ListFiles(dir, ".csv")) {
    predictions[Stem(file)] = ReadPredictionRows(file);
  }
  return predictions;
}

}  // namespace caoa
