#include "caoa/io/npy.h"

#include <cstring>
#include <limits>
#include <map>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

// The item size of a little-endian or byte-order-free descr we read; 0 for any other.
int ItemSizeOf(const std::string& descr) {
  static const std::map<std::string, int> kSizes = {{"<f4", 4}, {"<f8", 8}, {"<u4", 4}, {"<i4", 4},
                                                    {"<i8", 8}, {"<u8", 8}, {"|u1", 1}, {"|i1", 1},
                                                    {"<u2", 2}, {"<i2", 2}, {"|b1", 1}};
  const auto it = kSizes.find(descr);
  return it == kSizes.end() ? 0 : it->second;
}

// The header as NumPy writes it: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
// in any key order, with optional spaces. Returns the three values or throws.
struct Header {
  std::string descr;
  bool fortran_order = false;
  std::vector<int64_t> shape;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& path) : text_(text), path_(path) {}

  Header Parse() {
    Header header;
    bool has_descr = false, has_order = false, has_shape = false;
    Expect('{');
    while (true) {
      SkipSpaces();
      if (Peek() == '}') {
        ++pos_;
        break;
      }
      const std::string key = QuotedString();
      Expect(':');
      if (key == "descr") {
        header.descr = QuotedString();
        has_descr = true;
      } else if (key == "fortran_order") {
        header.fortran_order = Boolean();
        has_order = true;
      } else if (key == "shape") {
        header.shape = Tuple();
        has_shape = true;
      } else {
        Fail("unknown header key '" + key + "'");
      }
      SkipSpaces();
      if (Peek() == ',') ++pos_;
    }
    SkipSpaces();
    CAOA_CHECK_INPUT(pos_ == text_.size(), path_, "text after the header dictionary");
    CAOA_CHECK_INPUT(has_descr && has_order && has_shape, path_,
                     "the header lacks one of 'descr', 'fortran_order', 'shape'");
    return header;
  }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    throw InputError(path_, StrCat("malformed .npy header at character ", pos_, ": ", why));
  }
  void SkipSpaces() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n')) ++pos_;
  }
  char Peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void Expect(char c) {
    SkipSpaces();
    if (Peek() != c) Fail(StrCat("expected '", c, "'"));
    ++pos_;
  }
  std::string QuotedString() {
    SkipSpaces();
    const char quote = Peek();
    if (quote != '\'' && quote != '"') Fail("expected a quoted string");
    const size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string::npos) Fail("unterminated string");
    const std::string value = text_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return value;
  }
  bool Boolean() {
    SkipSpaces();
    if (text_.compare(pos_, 4, "True") == 0) {
      pos_ += 4;
      return true;
    }
    if (text_.compare(pos_, 5, "False") == 0) {
      pos_ += 5;
      return false;
    }
    Fail("expected True or False");
  }
  std::vector<int64_t> Tuple() {
    Expect('(');
    std::vector<int64_t> values;
    while (true) {
      SkipSpaces();
      if (Peek() == ')') {
        ++pos_;
        return values;
      }
      const size_t start = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      if (pos_ == start || pos_ - start > 15) Fail("expected a non-negative extent");
      values.push_back(std::stoll(text_.substr(start, pos_ - start)));
      SkipSpaces();
      if (Peek() == ',') {
        ++pos_;
      } else if (Peek() != ')') {
        Fail("expected ',' or ')'");
      }
    }
  }

  const std::string& text_;
  const std::string& path_;
  size_t pos_ = 0;
};

template <typename T>
const char* DescrOf();
template <>
const char* DescrOf<float>() {
  return "<f4";
}
template <>
const char* DescrOf<double>() {
  return "<f8";
}
template <>
const char* DescrOf<uint32_t>() {
  return "<u4";
}
template <>
const char* DescrOf<int32_t>() {
  return "<i4";
}
template <>
const char* DescrOf<int64_t>() {
  return "<i8";
}
template <>
const char* DescrOf<uint8_t>() {
  return "|u1";
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) text += StrCat(i ? ", " : "", shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

}  // namespace

int64_t NpyArray::NumElements() const {
  int64_t count = 1;
  for (const int64_t extent : shape) count *= extent;
  return count;
}

int NpyArray::ItemSize() const { return ItemSizeOf(descr); }

template <typename T>
std::vector<T> NpyArray::As(const std::vector<int64_t>& expected_shape) const {
  CAOA_CHECK_INPUT(descr == DescrOf<T>(), path,
                   "dtype " << descr << " where " << DescrOf<T>() << " is expected");
  if (!expected_shape.empty()) {
    bool same = expected_shape.size() == shape.size();
    for (size_t i = 0; same && i < shape.size(); ++i) {
      same = expected_shape[i] < 0 || expected_shape[i] == shape[i];
    }
    CAOA_CHECK_INPUT(same, path,
                     "shape " << ShapeText(shape) << " where " << ShapeText(expected_shape)
                              << " is expected (-1: any)");
  }
  std::vector<T> values(static_cast<size_t>(NumElements()));
  if (!values.empty()) std::memcpy(values.data(), data.data(), values.size() * sizeof(T));
  return values;
}

template std::vector<float> NpyArray::As<float>(const std::vector<int64_t>&) const;
template std::vector<double> NpyArray::As<double>(const std::vector<int64_t>&) const;
template std::vector<uint32_t> NpyArray::As<uint32_t>(const std::vector<int64_t>&) const;
template std::vector<int32_t> NpyArray::As<int32_t>(const std::vector<int64_t>&) const;
template std::vector<int64_t> NpyArray::As<int64_t>(const std::vector<int64_t>&) const;
template std::vector<uint8_t> NpyArray::As<uint8_t>(const std::vector<int64_t>&) const;

NpyArray ReadNpy(const std::string& path, uint64_t max_bytes) {
  const std::string bytes = ReadFileToString(path, max_bytes);
  CAOA_CHECK_INPUT(bytes.size() >= kMagicSize + 4 && bytes.compare(0, kMagicSize, kMagic) == 0,
                   path, "not a .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<uint8_t>(bytes[6]);
  CAOA_CHECK_INPUT(major >= 1 && major <= 3, path,
                   ".npy format version " << major << "." << static_cast<int>(bytes[7])
                                          << " (1, 2 or 3 expected)");
  const size_t length_bytes = major == 1 ? 2 : 4;
  CAOA_CHECK_INPUT(bytes.size() >= 8 + length_bytes, path, "truncated .npy header");
  uint64_t header_length = 0;
  for (size_t i = 0; i < length_bytes; ++i) {
    header_length |= static_cast<uint64_t>(static_cast<uint8_t>(bytes[8 + i])) << (8 * i);
  }
  const size_t data_start = 8 + length_bytes + header_length;
  CAOA_CHECK_INPUT(
      data_start <= bytes.size(), path,
      "header length " << header_length << " beyond the file's " << bytes.size() << " bytes");
  std::string header_text = bytes.substr(8 + length_bytes, header_length);
  // The header is padded with spaces and ends with a newline.
  while (!header_text.empty() && (header_text.back() == ' ' || header_text.back() == '\n')) {
    header_text.pop_back();
  }
  const Header header = HeaderParser(header_text, path).Parse();
  NpyArray array;
  array.path = path;
  array.descr = header.descr;
  array.shape = header.shape;
  CAOA_CHECK_INPUT(!header.fortran_order, path, "Fortran-order arrays are not read");
  CAOA_CHECK_INPUT(array.ItemSize() > 0, path,
                   "dtype '" << header.descr << "' is not read (little-endian numbers only)");
  int64_t count = 1;
  for (const int64_t extent : array.shape) {
    CAOA_CHECK_INPUT(extent == 0 || count <= std::numeric_limits<int64_t>::max() / 16 / extent,
                     path, "shape " << ShapeText(array.shape) << " overflows");
    count *= extent;
  }
  const uint64_t expected = static_cast<uint64_t>(count) * array.ItemSize();
  CAOA_CHECK_INPUT(bytes.size() - data_start == expected, path,
                   "data block of " << bytes.size() - data_start << " bytes, the shape "
                                    << ShapeText(array.shape) << " of " << header.descr << " needs "
                                    << expected);
  array.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data_start), bytes.end());
  return array;
}

}  // namespace caoa
