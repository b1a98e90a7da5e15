#include "nodes/io/mesh_file_checks.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <vector>

#include "framework/errors.h"

namespace patina {

namespace {

using u64 = std::uint64_t;

[[noreturn]] void fail(const std::string& name, const std::string& msg) { throw InvalidInput(name + ": " + msg); }

std::string shown(std::string_view s) {
  // a token or line as it appears in a message: bounded, control bytes escaped
  std::string out;
  for (std::size_t i = 0; i < s.size() && out.size() < 60; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 32 && c < 127) out += char(c);
    else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (s.size() > 60) out += "...";
  return "'" + out + "'";
}

bool ws(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> t;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && ws(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !ws(line[i])) ++i;
    if (i > b) t.push_back(line.substr(b, i - b));
  }
  return t;
}

//! [+-]digits
bool integer_token(std::string_view t, long long* value) {
  std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
  if (i >= t.size() || t.size() - i > 12) return false;
  long long v = 0;
  for (std::size_t k = i; k < t.size(); ++k) {
    if (t[k] < '0' || t[k] > '9') return false;
    v = v * 10 + (t[k] - '0');
  }
  *value = t[0] == '-' ? -v : v;
  return true;
}

//! A decimal number as iostream extraction reads it in full: [+-](d+[.d*]|.d+)([eE][+-]d+).
//! Hex floats and "nan"/"inf" are not decimal (the finiteness check reports the latter).
bool decimal_token(std::string_view t) {
  std::size_t i = 0, n = t.size();
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  if (i < n && t[i] == '.') {
    ++i;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++digits;
  }
  if (!digits) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t e = 0;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i, ++e;
    if (!e) return false;
  }
  return i == n;
}

bool nonfinite_word(std::string_view t) {
  std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
  if (t.size() < i + 3) return false;
  std::string w;
  for (std::size_t k = i; k < i + 3; ++k) w += char(std::tolower(static_cast<unsigned char>(t[k])));
  return w == "nan" || w == "inf";
}

// ---------------------------------------------------------------------------------------
// A whitespace tokenizer over a text body that knows its line numbers.

class Tokens {
 public:
  Tokens(std::string_view text, std::size_t pos, int line) : text_(text), pos_(pos), line_(line) {}
  //! next token, or nullopt at the end of the text
  std::optional<std::string_view> next() {
    skip_ws();
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t b = pos_;
    while (pos_ < text_.size() && !ws(text_[pos_])) ++pos_;
    return text_.substr(b, pos_ - b);
  }
  //! what is left of the current line (without consuming it), trimmed
  std::string_view rest_of_line() const {
    std::size_t e = text_.find('\n', pos_);
    if (e == std::string_view::npos) e = text_.size();
    auto r = text_.substr(pos_, e - pos_);
    while (!r.empty() && ws(r.front())) r.remove_prefix(1);
    while (!r.empty() && ws(r.back())) r.remove_suffix(1);
    return r;
  }
  //! moves past the end of the current line (std::getline)
  void skip_line() {
    std::size_t e = text_.find('\n', pos_);
    pos_ = e == std::string_view::npos ? text_.size() : e + 1;
    if (e != std::string_view::npos) ++line_;
  }
  int line() const { return line_; }
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  void skip_ws() {
    while (pos_ < text_.size() && ws(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::size_t pos_;
  int line_;
};

// ---------------------------------------------------------------------------------------
// PLY

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64, Unknown };

PlyType ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::I8;
  if (s == "uchar" || s == "uint8") return PlyType::U8;
  if (s == "short" || s == "int16") return PlyType::I16;
  if (s == "ushort" || s == "uint16") return PlyType::U16;
  if (s == "int" || s == "int32") return PlyType::I32;
  if (s == "uint" || s == "uint32") return PlyType::U32;
  if (s == "float" || s == "float32") return PlyType::F32;
  if (s == "double" || s == "float64") return PlyType::F64;
  return PlyType::Unknown;
}
int type_size(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8: return 1;
    case PlyType::I16:
    case PlyType::U16: return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32: return 4;
    case PlyType::F64: return 8;
    case PlyType::Unknown: return 0;
  }
  return 0;
}
bool is_float(PlyType t) { return t == PlyType::F32 || t == PlyType::F64; }

//! How OpenMesh's ASCII reader extracts a property's value(s): as float, as an integer, or as
//! a word it throws away.
enum class Read { Float, Int, Unsigned, Word };

struct PlyProp {
  std::string name;
  PlyType type = PlyType::Unknown;  // the value type (list entries for a list)
  bool list = false;
  PlyType count_type = PlyType::Unknown;
  Read read = Read::Word;
};

struct PlyElement {
  std::string name;
  u64 count = 0;
  int line = 0;
  std::vector<PlyProp> props;
  bool has_list() const {
    for (auto& p : props)
      if (p.list) return true;
    return false;
  }
};

struct PlyHeader {
  bool binary = false, big_endian = false;
  std::vector<PlyElement> elements;
  std::size_t body = 0;  //!< byte offset of the first byte after the header
  int body_line = 0;     //!< 1-based line number of the body's first line
};

bool color_name(const std::string& n) {
  return n == "red" || n == "green" || n == "blue" || n == "alpha" || n == "diffuse_red" || n == "diffuse_green" ||
         n == "diffuse_blue";
}

using HeaderTokens = std::vector<std::string_view>;

// the header's second line: the format, and a version OpenMesh reads
void read_format_line(PlyHeader& h, const HeaderTokens& toks, std::string_view raw, const std::string& at,
                      const std::string& name) {
  if (toks.size() != 3 || toks[0] != "format")
    fail(name, at + ": expected 'format ascii 1.0' (or binary_little_endian / binary_big_endian), got " +
                   shown(raw) + "; OpenMesh's PLY reader needs the format on the second line");
  // a version OpenMesh cannot read as a number leaves its stream failed and its header
  // loop spinning
  if (!decimal_token(toks[2]))
    fail(name, at + ": the format version " + shown(toks[2]) + " is not a number; write 'format " +
                   std::string(toks[1]) + " 1.0'");
  // ... and so does one too large for its float (the only PLY version is 1.0)
  const double version = std::strtod(std::string(toks[2]).c_str(), nullptr);
  if (!(version > 0 && version < 100))
    fail(name, at + ": the format version " + shown(toks[2]) + " is not a PLY version (PLY has only 1.0); write "
                   "'format " + std::string(toks[1]) + " 1.0'");
  if (toks[1] == "ascii") {
  } else if (toks[1] == "binary_little_endian") {
    h.binary = true;
  } else if (toks[1] == "binary_big_endian") {
    h.binary = h.big_endian = true;
  } else {
    fail(name, at + ": unknown PLY format " + shown(toks[1]) +
                   " (expected ascii, binary_little_endian or binary_big_endian)");
  }
}

// an 'element NAME COUNT' line: one vertex and one face element at most (face_index: the face
// element's place among the elements)
void read_element_line(PlyHeader& h, const HeaderTokens& toks, std::string_view raw, const std::string& at,
                       const std::string& name, int line_no, bool& seen_vertex, bool& seen_face,
                       std::size_t& face_index) {
  if (toks.size() != 3)
    fail(name, at + ": expected 'element NAME COUNT', got " + shown(raw));
  PlyElement el;
  el.name = std::string(toks[1]);
  el.line = line_no;
  long long c = 0;
  if (!integer_token(toks[2], &c) || toks[2][0] == '-' || toks[2][0] == '+' || c > 0xffffffffLL)
    fail(name, at + ": element '" + el.name + "' has count " + shown(toks[2]) +
                   "; expected a whole number from 0 to 4294967295");
  el.count = u64(c);
  if (el.name == "vertex") {
    if (seen_vertex) fail(name, at + ": a second 'element vertex'; a PLY file has one vertex element");
    seen_vertex = true;
  } else if (el.name == "face") {
    if (seen_face) fail(name, at + ": a second 'element face'; a PLY file has one face element");
    seen_face = true;
    face_index = h.elements.size();
  }
  h.elements.push_back(std::move(el));
}

// a 'property list COUNT_TYPE VALUE_TYPE NAME' line of element el, as OpenMesh's PLY reader
// reads it
void read_list_property(const PlyHeader& h, const PlyElement& el, PlyProp& p, const HeaderTokens& toks,
                        std::string_view raw, const std::string& at, const std::string& name,
                        std::size_t face_index) {
  if (toks.size() != 5)
    fail(name, at + ": expected 'property list COUNT_TYPE VALUE_TYPE NAME', got " + shown(raw));
  p.list = true;
  p.count_type = ply_type(toks[2]);
  p.type = ply_type(toks[3]);
  p.name = std::string(toks[4]);
  // OpenMesh's reader reads list counts of these types only
  if (toks[2] != "uchar" && toks[2] != "uint8" && toks[2] != "uint16" && toks[2] != "int")
    fail(name, at + ": list count type " + shown(toks[2]) + " of property '" + p.name +
                   "' is not read by OpenMesh's PLY reader; use uchar, uint8, uint16 or int");
  if (p.type == PlyType::Unknown)
    fail(name, at + ": unknown value type " + shown(toks[3]) + " of list property '" + p.name +
                   "' (types: char uchar short ushort int uint float double, or int8 ... float64)");
  const bool indices = el.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
  const bool before_faces = face_index == std::size_t(-1) || h.elements.size() - 1 <= face_index;
  if (indices) {
    if (!el.props.empty())
      fail(name, at + ": '" + p.name + "' must be the first property of element 'face' (OpenMesh's reader "
                     "drops the properties declared before it and then misreads every face)");
    if (is_float(p.type))
      fail(name, at + ": vertex indices of type " + shown(toks[3]) + "; indices must be an integer type (int)");
    p.read = Read::Unsigned;
  } else if (before_faces) {
    // read without custom properties, OpenMesh takes any other list for a single value and
    // misreads every value after it (a texture coordinate can become a face's vertex count
    // of four billion)
    fail(name, at + ": list property '" + p.name + "' of element '" + el.name +
                   "' cannot be read by OpenMesh's PLY reader (it reads one value where the list has many, "
                   "and lists only as the faces' vertex_indices); remove it, or for per-corner texture "
                   "coordinates save the mesh as OBJ with its MTL");
  }
}

// a 'property TYPE NAME' line of element el, as OpenMesh's PLY reader reads it
void read_scalar_property(const PlyHeader& h, const PlyElement& el, PlyProp& p, const HeaderTokens& toks,
                          std::string_view raw, const std::string& at, const std::string& name) {
  if (toks.size() != 3) fail(name, at + ": expected 'property TYPE NAME', got " + shown(raw));
  // OpenMesh accepts the type on either side of the name
  PlyType t1 = ply_type(toks[1]), t2 = ply_type(toks[2]);
  p.type = t1 != PlyType::Unknown ? t1 : t2;
  p.name = std::string(t1 != PlyType::Unknown ? toks[2] : toks[1]);
  if (p.type == PlyType::Unknown)
    fail(name, at + ": unknown property type in " + shown(raw) +
                   " (types: char uchar short ushort int uint float double, or int8 ... float64)");
  const bool vertex = el.name == "vertex", face = el.name == "face";
  const bool coord = vertex && (p.name == "x" || p.name == "y" || p.name == "z" || p.name == "nx" ||
                                p.name == "ny" || p.name == "nz" || p.name == "u" || p.name == "v" ||
                                p.name == "s" || p.name == "t");
  const bool color = (vertex && color_name(p.name)) ||
                     (face && (p.name == "red" || p.name == "green" || p.name == "blue" || p.name == "alpha"));
  if (coord) {
    if (h.binary && !is_float(p.type))
      fail(name, at + ": vertex property '" + p.name + "' of type " + shown(toks[1]) +
                     "; OpenMesh's binary PLY reader reads it only as float or double");
    p.read = Read::Float;
  } else if (color) {
    if (h.binary && p.type == PlyType::F64)
      fail(name, at + ": color property '" + p.name + "' of type double; OpenMesh's binary PLY reader reads "
                     "colors as uchar (or another integer type) or float");
    p.read = is_float(p.type) ? Read::Float : Read::Int;
  } else if (face && p.name == "texnumber") {
    if (is_float(p.type)) fail(name, at + ": 'texnumber' of type " + shown(toks[1]) + "; use an integer type");
    p.read = Read::Unsigned;
  }
}

// what the reader needs of the vertex element, and properties for every element with items
void check_elements(const PlyHeader& h, const std::string& name) {
  const PlyElement* vertex = nullptr;
  for (auto& el : h.elements)
    if (el.name == "vertex") vertex = &el;
  if (!vertex) fail(name, "the header declares no 'element vertex'; a mesh needs vertices");
  for (const char* axis : {"x", "y", "z"}) {
    int n = 0;
    for (auto& p : vertex->props) n += !p.list && p.name == axis;
    if (n != 1)
      fail(name, "line " + std::to_string(vertex->line) + ": element 'vertex' has " + std::to_string(n) +
                     " properties named '" + axis + "'; it needs exactly one each of x, y and z");
  }
  for (auto& el : h.elements)
    if (el.count > 0 && el.props.empty())
      fail(name, "line " + std::to_string(el.line) + ": element '" + el.name + "' declares " +
                     std::to_string(el.count) + " items but no properties; remove it or declare its properties");
}


PlyHeader parse_ply_header(std::string_view b, const std::string& name) {
  PlyHeader h;
  std::size_t pos = 0;
  int line_no = 0;
  bool prev_crlf = false;
  auto never_ends = [&]() {
    fail(name, "the PLY header never ends: no 'end_header' line in the file's " + std::to_string(b.size()) +
                   " bytes; the file is truncated or not a PLY file (re-export it)");
  };
  bool seen_vertex = false, seen_face = false;
  std::size_t face_index = std::size_t(-1);
  while (true) {
    if (pos >= b.size()) never_ends();
    std::size_t e = b.find('\n', pos);
    const bool last_partial = e == std::string_view::npos;
    if (last_partial) e = b.size();
    std::string_view raw = b.substr(pos, e - pos);
    const bool crlf = !raw.empty() && raw.back() == '\r';
    if (crlf) raw.remove_suffix(1);
    const std::size_t next = last_partial ? b.size() : e + 1;
    ++line_no;
    auto toks = tokens_of(raw);
    const std::string at = "line " + std::to_string(line_no);
    // a line cut by the end of the file: the header is truncated (whatever the cut left)
    if (last_partial && !(toks.size() == 1 && toks[0] == "end_header")) never_ends();
    if (line_no == 1) {
      if (toks.size() != 1 || (toks[0] != "ply" && toks[0] != "PLY"))
        fail(name, "not a PLY file: line 1 is " + shown(raw) + ", expected 'ply'; check the file's format");
    } else if (line_no == 2) {
      read_format_line(h, toks, raw, at, name);
    } else if (toks.empty() || toks[0] == "comment") {
      // comments and blank lines carry nothing
    } else if (toks[0] == "obj_info") {
      // OpenMesh reads obj_info's words as header keywords
      for (std::size_t i = 1; i < toks.size(); ++i)
        if (toks[i] == "element" || toks[i] == "property" || toks[i] == "end_header")
          fail(name, at + ": an obj_info line containing the word " + shown(toks[i]) +
                         " is read as a header keyword by OpenMesh's PLY reader; make it a 'comment' line");
    } else if (toks[0] == "element") {
      read_element_line(h, toks, raw, at, name, line_no, seen_vertex, seen_face, face_index);
    } else if (toks[0] == "property") {
      if (h.elements.empty())
        fail(name, at + ": 'property' before any 'element' line; declare the element first");
      PlyElement& el = h.elements.back();
      PlyProp p;
      if (toks.size() >= 2 && toks[1] == "list") read_list_property(h, el, p, toks, raw, at, name, face_index);
      else read_scalar_property(h, el, p, toks, raw, at, name);
      el.props.push_back(std::move(p));
    } else if (toks[0] == "end_header") {
      if (toks.size() != 1) fail(name, at + ": 'end_header' followed by " + shown(raw));
      if (h.binary) {
        // the binary body starts exactly one line break after "end_header", of the kind the
        // line before used (OpenMesh's reader seeks there)
        if (raw != "end_header")
          fail(name, at + ": the 'end_header' line has extra spaces " + shown(raw) +
                         "; OpenMesh would start reading the binary data at the wrong byte");
        if (crlf != prev_crlf)
          fail(name, at + ": 'end_header' ends with a different line break than the line before it; OpenMesh "
                         "would start reading the binary data at the wrong byte (re-export the file)");
        if (last_partial) never_ends();
      }
      h.body = next;
      h.body_line = line_no + 1;
      break;
    } else {
      fail(name, at + ": unknown PLY header keyword " + shown(toks[0]) +
                     " (expected element, property, comment, obj_info or end_header)");
    }
    prev_crlf = crlf;
    pos = next;
  }
  check_elements(h, name);
  return h;
}

std::string plural(u64 n, const std::string& what) {
  if (n == 1) return "1 " + what;
  if (what == "vertex") return std::to_string(n) + " vertices";
  return std::to_string(n) + " " + what + "s";
}

std::string truncated_hint(const PlyElement& el) {
  return "the file is truncated or the count in 'element " + el.name + " " + std::to_string(el.count) + "' (line " +
         std::to_string(el.line) + ") is wrong";
}

u64 read_uint(std::string_view b, std::size_t at, PlyType t, bool big, long long* signed_value) {
  const int n = type_size(t);
  unsigned char buf[8] = {};
  for (int i = 0; i < n; ++i) buf[i] = static_cast<unsigned char>(b[at + (big ? n - 1 - i : i)]);
  u64 v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | buf[i];
  long long s = (long long)v;
  if (t == PlyType::I8) s = (long long)(std::int8_t)v;
  if (t == PlyType::I16) s = (long long)(std::int16_t)v;
  if (t == PlyType::I32) s = (long long)(std::int32_t)v;
  *signed_value = s;
  return v;
}

void check_ply_binary_body(std::string_view b, const PlyHeader& h, const std::string& name) {
  std::size_t pos = h.body;
  for (const auto& el : h.elements) {
    u64 fixed = 0, min_item = 0;
    for (auto& p : el.props) {
      if (p.list) min_item += type_size(p.count_type);
      else fixed += type_size(p.type), min_item += type_size(p.type);
    }
    const u64 left = b.size() - pos;
    if (min_item && el.count > left / min_item)
      fail(name, "the header declares " + plural(el.count, el.name + " element") + " of at least " +
                     plural(min_item, "byte") + " each, but only " + plural(left, "byte") +
                     " of the file are left for them; " + truncated_hint(el));
    if (!el.has_list()) {
      pos += std::size_t(el.count * fixed);
      continue;
    }
    for (u64 i = 0; i < el.count; ++i) {
      for (auto& p : el.props) {
        const std::size_t need = std::size_t(p.list ? type_size(p.count_type) : type_size(p.type));
        if (need > b.size() - pos)
          fail(name, el.name + " " + std::to_string(i) + " of " + std::to_string(el.count) + " (property '" + p.name +
                         "') would start at byte " + std::to_string(pos) + " past the end of the file (" +
                         plural(b.size(), "byte") + "); " + truncated_hint(el));
        if (!p.list) {
          pos += need;
          continue;
        }
        long long n = 0;
        read_uint(b, pos, p.count_type, h.big_endian, &n);
        pos += need;
        if (n < 0)
          fail(name, el.name + " " + std::to_string(i) + ": list '" + p.name + "' has a negative length " +
                         std::to_string(n) + " at byte " + std::to_string(pos - need) + "; the file is corrupt");
        const u64 bytes = u64(n) * u64(type_size(p.type));
        if (bytes > b.size() - pos)
          fail(name, el.name + " " + std::to_string(i) + " of " + std::to_string(el.count) + ": list '" + p.name +
                         "' of " + std::to_string(n) + " values needs " + plural(bytes, "byte") + " but only " +
                         plural(b.size() - pos, "byte") + " are left; " + truncated_hint(el));
        pos += std::size_t(bytes);
      }
    }
  }
  if (b.size() - pos > 2)
    fail(name, "the declared elements end at byte " + std::to_string(pos) + " but the file goes on for " +
                   plural(b.size() - pos, "more byte") +
                   ": a count in the header does not match the data (OpenMesh would misread the file)");
}

void check_ply_ascii_body(std::string_view b, const PlyHeader& h, const std::string& name) {
  // every value is at least one character and one separator
  const u64 left = b.size() - h.body;
  for (const auto& el : h.elements) {
    const u64 per = 2 * u64(el.props.size());
    if (per && el.count > (left + 1) / per)
      fail(name, "the header declares " + plural(el.count, el.name + " element") + " of " +
                     plural(el.props.size(), "value") + " each (at least " + plural(per, "byte") +
                     " each as text), but only " + plural(left, "byte") + " follow the header; " + truncated_hint(el));
  }
  Tokens tk(b, h.body, h.body_line);
  for (const auto& el : h.elements) {
    for (u64 i = 0; i < el.count; ++i) {
      auto where = [&](const PlyProp& p) {
        return "line " + std::to_string(tk.line()) + " (" + el.name + " " + std::to_string(i) + ", property '" +
               p.name + "')";
      };
      auto value = [&](const PlyProp& p, Read read) {
        auto t = tk.next();
        if (!t)
          fail(name, "the file ends in " + el.name + " " + std::to_string(i) + " of " + std::to_string(el.count) +
                         " (property '" + p.name + "', line " + std::to_string(tk.line()) + "); " + truncated_hint(el));
        long long v = 0;
        switch (read) {
          case Read::Word: break;
          case Read::Float:
            if (nonfinite_word(*t)) break;  // the finiteness check names it
            if (!decimal_token(*t))
              fail(name, where(p) + ": " + shown(*t) + " is not a number; fix that value in the file");
            if (std::fabs(std::strtod(std::string(*t).c_str(), nullptr)) > FLT_MAX &&
                std::isfinite(std::strtod(std::string(*t).c_str(), nullptr)))
              fail(name, where(p) + ": " + shown(*t) + " is too large for a 32-bit float (OpenMesh reads floats)");
            break;
          case Read::Int:
          case Read::Unsigned:
            if (!integer_token(*t, &v))
              fail(name, where(p) + ": " + shown(*t) + " is not a whole number; fix that value in the file");
            if (v < -2147483648LL || v > (read == Read::Int ? 2147483647LL : 4294967295LL))
              fail(name, where(p) + ": " + shown(*t) + " is out of range for a 32-bit integer");
            break;
        }
        return v;
      };
      for (auto& p : el.props) {
        if (!p.list) {
          value(p, p.read);
          continue;
        }
        const long long n = value(p, Read::Unsigned);
        if (n < 0) fail(name, where(p) + ": list length " + std::to_string(n) + " is negative");
        if (u64(n) > (tk.remaining() + 1) / 2)
          fail(name, where(p) + ": list of " + std::to_string(n) + " values, but only " +
                         plural(tk.remaining(), "byte") + " are left in the file; " + truncated_hint(el));
        for (long long k = 0; k < n; ++k) value(p, p.read == Read::Word ? Read::Word : p.read);
      }
    }
  }
  if (auto extra = tk.next())
    fail(name, "line " + std::to_string(tk.line()) + ": " + shown(*extra) +
                   " after the last declared element: a count in the header does not match the data "
                   "(OpenMesh would misread the file)");
}

void check_ply(std::string_view b, const std::string& name) {
  const PlyHeader h = parse_ply_header(b, name);
  if (h.binary) check_ply_binary_body(b, h, name);
  else check_ply_ascii_body(b, h, name);
}

// ---------------------------------------------------------------------------------------
// OFF

void check_off(std::string_view b, const std::string& name) {
  std::size_t e = b.find('\n');
  std::string_view first = b.substr(0, e == std::string_view::npos ? b.size() : e);
  auto toks = tokens_of(first);
  // [ST][C][N][4][n]OFF, optionally followed by BINARY
  std::string_view magic = toks.empty() ? std::string_view() : toks[0];
  bool st = false, color = false, normals = false;
  std::string_view m = magic;
  if (m.substr(0, 2) == "ST") st = true, m.remove_prefix(2);
  if (m.substr(0, 1) == "C") color = true, m.remove_prefix(1);
  if (m.substr(0, 1) == "N") normals = true, m.remove_prefix(1);
  if (m.substr(0, 1) == "4" || m.substr(0, 1) == "n")
    fail(name, "line 1: " + shown(magic) + " declares vertices of more than 3 dimensions, which OpenMesh's OFF "
                   "reader does not read; convert the file to 3-D OFF");
  if (m != "OFF")
    fail(name, "not an OFF file: line 1 is " + shown(first) + ", expected 'OFF' (or COFF, NOFF, STOFF, ...)");
  const bool binary = toks.size() >= 2 && toks[1] == "BINARY";
  if (toks.size() > (binary ? 2u : 1u))
    fail(name, "line 1: " + shown(first) + " has more than the OFF keyword; OpenMesh's OFF reader ignores the rest "
                   "of the first line, so put the counts 'VERTICES FACES EDGES' on the second line");
  if (e == std::string_view::npos)
    fail(name, "the file ends after the 'OFF' line: no vertex and face counts; the file is truncated");
  const std::size_t body = e + 1;
  if (binary) {
    const u64 left = b.size() - body;
    if (left < 12)
      fail(name, "the binary OFF counts (3 x 4 bytes after the first line) are cut off: only " + plural(left, "byte") +
                     " follow; the file is truncated");
    auto u32 = [&](std::size_t at) {
      std::uint32_t v;
      std::memcpy(&v, b.data() + at, 4);
      return v;
    };
    const u64 nv = u32(body), nf = u32(body + 4);
    std::size_t pos = body + 12;
    const u64 vsize = 4 * (3 + (normals ? 3 : 0) + (color ? 3 : 0) + (st ? 2 : 0));
    const u64 rest = b.size() - pos;
    if (nv > rest / vsize)
      fail(name, "the header declares " + plural(nv, "vertex") + " of " + plural(vsize, "byte") + " each, but only " +
                     plural(rest, "byte") + " follow the counts; the file is truncated or its vertex count is wrong");
    pos += std::size_t(nv * vsize);
    if (nf > (b.size() - pos) / 4)
      fail(name, "the header declares " + plural(nf, "face") + " (at least 4 bytes each), but only " +
                     plural(b.size() - pos, "byte") + " follow the vertices; the file is truncated or its face count is wrong");
    for (u64 f = 0; f < nf; ++f) {
      if (b.size() - pos < 4)
        fail(name, "face " + std::to_string(f) + " of " + std::to_string(nf) + " is cut off at byte " +
                       std::to_string(pos) + "; the file is truncated");
      const u64 n = u32(pos);
      pos += 4;
      if (n > (b.size() - pos) / 4)
        fail(name, "face " + std::to_string(f) + " declares " + plural(n, "vertex") + " at byte " +
                       std::to_string(pos - 4) + " but only " + plural(b.size() - pos, "byte") +
                       " are left; the file is truncated or corrupt");
      pos += std::size_t(4 * n);
    }
    return;
  }
  Tokens tk(b, body, 2);
  auto count = [&](const char* what) -> u64 {
    auto t = tk.next();
    if (!t) fail(name, "the file ends before the " + std::string(what) + " count (line 2 should read "
                       "'VERTICES FACES EDGES'); the file is truncated");
    long long v = 0;
    if ((*t)[0] == '#')
      fail(name, "line " + std::to_string(tk.line()) + ": comment lines are not read by OpenMesh's OFF reader; remove them");
    if (!integer_token(*t, &v) || v < 0 || v > 0xffffffffLL)
      fail(name, "line " + std::to_string(tk.line()) + ": the " + what + " count " + shown(*t) +
                     " is not a whole number from 0 to 4294967295");
    return u64(v);
  };
  const u64 nv = count("vertex"), nf = count("face");
  count("edge");
  const int counts_line = tk.line();
  const u64 per_vertex = 3 + (normals ? 3 : 0);
  const u64 left = tk.remaining();
  if (nv > (left + 1) / (2 * per_vertex) || nf > (left + 1) / 2 ||
      nv * 2 * per_vertex + nf * 2 > left + 1)
    fail(name, "line " + std::to_string(counts_line) + ": the header declares " + plural(nv, "vertex") + " and " +
                   plural(nf, "face") + " but only " + plural(left, "byte") +
                   " follow; the file is truncated or the counts are wrong");
  // OpenMesh reads the first vertex right after the three counts, on the same line
  if (!tk.rest_of_line().empty())
    fail(name, "line " + std::to_string(counts_line) + ": " + shown(tk.rest_of_line()) +
                   " after the three counts 'VERTICES FACES EDGES'; OpenMesh's OFF reader would take it for the "
                   "first vertex and misread the rest: put the counts alone on their line");
  tk.skip_line();
  auto value = [&](const std::string& what, bool integer) {
    auto t = tk.next();
    if (!t) fail(name, "the file ends in " + what + "; the file is truncated or the counts on line " +
                           std::to_string(counts_line) + " are wrong");
    const std::string at = "line " + std::to_string(tk.line()) + " (" + what + ")";
    if ((*t)[0] == '#') fail(name, at + ": comment lines are not read by OpenMesh's OFF reader; remove them");
    long long v = 0;
    if (integer) {
      if (!integer_token(*t, &v)) fail(name, at + ": " + shown(*t) + " is not a whole number");
      if (v < -2147483648LL || v > 4294967295LL) fail(name, at + ": " + shown(*t) + " is out of range");
    } else if (!nonfinite_word(*t)) {
      if (!decimal_token(*t)) fail(name, at + ": " + shown(*t) + " is not a number");
      const double d = std::strtod(std::string(*t).c_str(), nullptr);
      if (std::isfinite(d) && std::fabs(d) > FLT_MAX)
        fail(name, at + ": " + shown(*t) + " is too large for a 32-bit float (OpenMesh reads floats)");
    }
    return v;
  };
  for (u64 v = 0; v < nv; ++v) {
    const std::string what = "vertex " + std::to_string(v) + " of " + std::to_string(nv);
    for (u64 k = 0; k < per_vertex; ++k) value(what, false);
    tk.skip_line();  // colors and texture coordinates: the rest of the line, read apart
  }
  for (u64 f = 0; f < nf; ++f) {
    const std::string what = "face " + std::to_string(f) + " of " + std::to_string(nf);
    const long long n = value(what, true);
    if (n < 0) fail(name, "line " + std::to_string(tk.line()) + " (" + what + "): negative vertex count " + std::to_string(n));
    if (u64(n) > (tk.remaining() + 1) / 2)
      fail(name, "line " + std::to_string(tk.line()) + " (" + what + "): " + plural(u64(n), "vertex") +
                     " declared but only " + plural(tk.remaining(), "byte") + " are left; the file is truncated");
    for (long long k = 0; k < n; ++k) value(what, true);
    if (color) {
      tk.skip_line();
    } else if (!tk.rest_of_line().empty()) {
      fail(name, "line " + std::to_string(tk.line()) + " (" + what + "): extra values " + shown(tk.rest_of_line()) +
                     " after the face's " + plural(u64(n), "vertex") + "; OpenMesh's OFF reader reads face colors only "
                     "when the first line says COFF, and would misread every later face");
    }
  }
}

// ---------------------------------------------------------------------------------------
// STL

void check_stl(std::string_view b, const std::string& name) {
  auto head = b.substr(0, std::min<std::size_t>(b.size(), 5));
  std::string low;
  for (char c : head) low += char(std::tolower(static_cast<unsigned char>(c)));
  u64 n = 0;
  if (b.size() >= 84) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + 80, 4);
    n = v;
  }
  const u64 expected = 84 + 50 * n;
  if (low == "solid" && !(b.size() >= 84 && expected == b.size())) return;  // ASCII: read line by line
  if (b.size() < 84)
    fail(name, "too short for a binary STL (" + plural(b.size(), "byte") +
                   "; the 80-byte header and the triangle count take 84); the file is truncated");
  if (expected > b.size())
    fail(name, "the binary STL header declares " + plural(n, "triangle") + " (" + plural(expected, "byte") +
                   ") but the file has " + plural(b.size(), "byte") + "; the file is truncated or its count is wrong");
  if (expected < b.size())
    fail(name, "the binary STL header declares " + plural(n, "triangle") + " (" + plural(expected, "byte") +
                   ") but the file has " + plural(b.size(), "byte") +
                   "; OpenMesh reads a binary STL only when the sizes agree, so fix the count at byte 80 "
                   "or remove the trailing data");
}

// ---------------------------------------------------------------------------------------
// OBJ

//! OpenMesh's OBJ reader asserts (and aborts the process) on a face corner without a vertex
//! index ("f /1"): every corner must be v, v/vt, v//vn or v/vt/vn with integer v != 0.
void check_obj(std::string_view b, const std::string& name) {
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < b.size()) {
    std::size_t e = b.find('\n', pos);
    if (e == std::string_view::npos) e = b.size();
    const std::string_view line = b.substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    std::size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i + 1 >= line.size() || line[i] != 'f' || !ws(line[i + 1])) continue;
    auto toks = tokens_of(line.substr(i + 1));
    for (const auto& t : toks) {
      const std::size_t slash = t.find('/');
      const std::string_view v = t.substr(0, slash);
      long long idx = 0;
      bool ok = integer_token(v, &idx) && idx != 0;
      for (std::size_t k = slash; ok && k != std::string_view::npos && k < t.size(); ++k)
        ok = t[k] == '/' || t[k] == '-' || (t[k] >= '0' && t[k] <= '9');
      if (!ok)
        fail(name, "line " + std::to_string(line_no) + ": face corner " + shown(t) +
                       (v.empty() ? " has no vertex index" : idx == 0 && integer_token(v, &idx)
                                                                 ? " has vertex index 0 (OBJ indices start at 1)"
                                                                 : " is not an OBJ face corner") +
                       "; expected v, v/vt, v//vn or v/vt/vn with whole numbers");
    }
  }
}

}  // namespace

void check_mesh_file_structure(std::string_view bytes, const std::string& ext, const std::string& name) {
  if (ext == ".ply") check_ply(bytes, name);
  else if (ext == ".off") check_off(bytes, name);
  else if (ext == ".stl") check_stl(bytes, name);
  else if (ext == ".obj") check_obj(bytes, name);
}

}  // namespace patina
