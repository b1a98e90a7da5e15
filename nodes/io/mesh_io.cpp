// OpenMesh's IO headers must come before any mesh header (OpenMesh documentation).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "nodes/io/mesh_io.h"
#include "nodes/io/image_io.h"
#include "nodes/io/mesh_file_checks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>


#include "framework/errors.h"

namespace patina {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string extension_of(const std::string& path) { return lower(fs::path(path).extension().string()); }

std::string fmt_vec(const Vec3& p) {
  std::ostringstream os;
  os.precision(9);
  os << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return os.str();
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

//! Silences OpenMesh's log streams for the lifetime of the object (its readers print warnings
//! for things we report ourselves, with better messages), and holds a process-wide lock: the
//! streams are global and OpenMesh's reader/writer singletons keep per-call state (the OBJ
//! reader's path and materials), while the executor runs independent nodes concurrently.
class QuietOpenMesh {
 public:
  QuietOpenMesh()
      : lock_(mutex()), err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled()) {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_) omerr().enable();
    if (log_) omlog().enable();
    if (out_) omout().enable();
  }

  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  bool err_, log_, out_;
};

// ---------------------------------------------------------------------------------------------
// The importer: OpenMesh's readers call it; it keeps everything they hand over, in file order.

class RawImporter : public OpenMesh::IO::BaseImporter {
 public:
  explicit RawImporter(RawMesh& raw) : raw_(raw) {}
  using VH = OpenMesh::VertexHandle;
  using FH = OpenMesh::FaceHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using EH = OpenMesh::EdgeHandle;

  VH add_vertex(const OpenMesh::Vec3f& p) override { return push(Vec3(p[0], p[1], p[2])); }
  VH add_vertex(const OpenMesh::Vec3d& p) override { return push(p); }
  VH add_vertex() override { return push(Vec3(0, 0, 0)); }
  void set_point(VH v, const OpenMesh::Vec3f& p) override {
    if (valid(v)) raw_.points[v.idx()] = Vec3(p[0], p[1], p[2]);
  }
  FH add_face(const VHandles& vs) override {
    std::vector<int> poly;
    poly.reserve(vs.size());
    for (auto v : vs) poly.push_back(v.idx());
    raw_.polygons.push_back(std::move(poly));
    return FH(int(raw_.polygons.size()) - 1);
  }
  void add_face_texcoords(FH f, VH, const std::vector<OpenMesh::Vec2f>& tc) override {
    if (tc.empty() || f.idx() < 0) return;
    if (raw_.polygon_uvs.size() < raw_.polygons.size()) raw_.polygon_uvs.resize(raw_.polygons.size());
    auto& uv = raw_.polygon_uvs[f.idx()];
    uv.clear();
    for (auto& t : tc) uv.emplace_back(t[0], t[1]);
  }
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FH, int id) override {
    if (id > 0) used_textures_.insert(id);
  }
  void add_texture_information(int id, std::string name) override { textures_[id] = std::move(name); }

  void set_color(VH v, const OpenMesh::Vec3uc& c) override { color(v, Vec3(c[0], c[1], c[2]) / 255.0); }
  void set_color(VH v, const OpenMesh::Vec4uc& c) override { color(v, Vec3(c[0], c[1], c[2]) / 255.0); }
  void set_color(VH v, const OpenMesh::Vec3f& c) override { color(v, Vec3(c[0], c[1], c[2]), true); }
  void set_color(VH v, const OpenMesh::Vec4f& c) override { color(v, Vec3(c[0], c[1], c[2]), true); }
  void set_texcoord(VH v, const OpenMesh::Vec2f& t) override {
    if (!valid(v)) return;
    if (raw_.vertex_uvs.size() < raw_.points.size()) raw_.vertex_uvs.resize(raw_.points.size(), Vec2(0, 0));
    raw_.vertex_uvs[v.idx()] = Vec2(t[0], t[1]);
  }

  // Connectivity-level calls are only made by the .om reader, which we do not offer.
  HH add_edge(VH, VH) override { return HH(); }
  FH add_face(HH) override { return FH(); }
  void set_halfedge(VH, HH) override {}
  void set_normal(VH, const OpenMesh::Vec3f&) override {}
  void set_normal(VH, const OpenMesh::Vec3d&) override {}
  void set_status(VH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HH, HH) override {}
  void set_face(HH, FH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
  void set_status(HH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EH, const OpenMesh::Vec3uc&) override {}
  void set_color(EH, const OpenMesh::Vec4uc&) override {}
  void set_color(EH, const OpenMesh::Vec3f&) override {}
  void set_color(EH, const OpenMesh::Vec4f&) override {}
  void set_status(EH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FH, const OpenMesh::Vec3f&) override {}
  void set_normal(FH, const OpenMesh::Vec3d&) override {}
  void set_color(FH, const OpenMesh::Vec3uc&) override {}
  void set_color(FH, const OpenMesh::Vec4uc&) override {}
  void set_color(FH, const OpenMesh::Vec3f&) override {}
  void set_color(FH, const OpenMesh::Vec4f&) override {}
  void set_status(FH, const OpenMesh::Attributes::StatusInfo&) override {}

  size_t n_vertices() const override { return raw_.points.size(); }
  size_t n_faces() const override { return raw_.polygons.size(); }
  size_t n_edges() const override { return 0; }

  //! Texture names the faces use (or all the material files name, when faces carry none).
  std::vector<std::string> textures() const {
    std::vector<std::string> out;
    for (auto& [id, name] : textures_)
      if (used_textures_.empty() || used_textures_.count(id))
        if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    return out;
  }
  bool float_colors_above_one() const { return float_color_max_ > 1.0; }

 private:
  VH push(const Vec3& p) {
    raw_.points.push_back(p);
    return VH(int(raw_.points.size()) - 1);
  }
  bool valid(VH v) const { return v.idx() >= 0 && std::size_t(v.idx()) < raw_.points.size(); }
  void color(VH v, const Vec3& c, bool is_float = false) {
    if (!valid(v)) return;
    if (raw_.vertex_colors.size() < raw_.points.size())
      raw_.vertex_colors.resize(raw_.points.size(), Vec3(1, 1, 1));
    raw_.vertex_colors[v.idx()] = c;
    if (is_float) float_color_max_ = std::max({float_color_max_, c[0], c[1], c[2]});
  }

  RawMesh& raw_;
  std::map<int, std::string> textures_;
  std::set<int> used_textures_;
  double float_color_max_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Text cross-checks. OpenMesh's text readers use iostream extraction, which does not parse
// "nan"/"inf": OBJ silently skips such a vertex line (shifting every later index), OFF and
// ASCII PLY lose sync and produce garbage. OBJ also drops faces with fewer than 3 distinct
// vertices. So before/after parsing we look at the lines those readers mishandle.

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fs::path(path).filename().string() + ": cannot open '" + path + "' for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<std::string> split_ws(const std::string& line) {
  // by hand: an istringstream per line costs more than OpenMesh's whole parse
  std::vector<std::string> out;
  std::size_t i = 0, n = line.size();
  auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
  while (i < n) {
    while (i < n && ws(line[i])) ++i;
    std::size_t b = i;
    while (i < n && !ws(line[i])) ++i;
    if (i > b) out.emplace_back(line, b, i - b);
  }
  return out;
}

//! true if the token reads as a number that is not finite (nan, inf, 1e999)
bool nonfinite_token(const std::string& tok) {
  std::size_t i = (!tok.empty() && (tok[0] == '+' || tok[0] == '-')) ? 1 : 0;
  if (i >= tok.size()) return false;
  const char c = char(std::tolower(static_cast<unsigned char>(tok[i])));
  if (c == 'n' || c == 'i') {
    std::string rest = lower(tok.substr(i, 3));
    if (rest == "nan" || rest == "inf") return true;
  }
  // only an exponent can overflow to infinity
  if (tok.find_first_of("eE") == std::string::npos) return false;
  char* end = nullptr;
  double v = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size() && !tok.empty() && !std::isfinite(v);
}

bool full_double(const std::string& tok) {
  char* end = nullptr;
  std::strtod(tok.c_str(), &end);
  return !tok.empty() && end == tok.c_str() + tok.size();
}

struct LineScanner {
  explicit LineScanner(const std::string& text) : text_(text) {}
  bool next(std::string& line) {
    if (pos_ >= text_.size()) return false;
    auto e = text_.find('\n', pos_);
    if (e == std::string::npos) e = text_.size();
    line = text_.substr(pos_, e - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = e + 1;
    ++number;
    return true;
  }
  int number = 0;  //!< 1-based number of the line last returned

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
};

[[noreturn]] void throw_nonfinite(const std::string& name, int line, const std::string& tok, long vertex) {
  std::string what = vertex >= 0 ? "vertex " + std::to_string(vertex) + " (line " + std::to_string(line) + ")"
                                 : "line " + std::to_string(line);
  throw InvalidInput(name + ": " + what + " has a non-finite coordinate '" + tok +
                     "'; fix or remove that vertex in the source file (repair cannot invent positions)");
}

bool is_ascii_ply(const std::string& text) {
  auto head = text.substr(0, std::min<std::size_t>(text.size(), 512));
  return head.find("format ascii") != std::string::npos;
}
bool is_ascii_stl(const std::string& text) {
  auto head = lower(text.substr(0, std::min<std::size_t>(text.size(), 1024)));
  return head.rfind("solid", 0) == 0 && head.find("facet") != std::string::npos;
}

void check_text_finite(const std::string& text, const std::string& ext, const std::string& name) {
  LineScanner ls(text);
  std::string line;
  if (ext == ".obj") {
    long v = 0;
    while (ls.next(line)) {
      auto t = split_ws(line);
      if (t.empty()) continue;
      if (t[0] == "v" || t[0] == "vt" || t[0] == "vn") {
        for (std::size_t i = 1; i < t.size(); ++i)
          if (nonfinite_token(t[i])) throw_nonfinite(name, ls.number, t[i], t[0] == "v" ? v : -1);
      }
      if (t[0] == "v") ++v;
    }
  } else if (ext == ".off") {
    int stage = 0;  // 0 = magic, 1 = counts, 2 = data
    long nv = 0, k = 0;
    while (ls.next(line)) {
      auto t = split_ws(line);
      if (t.empty() || t[0][0] == '#') continue;
      if (stage == 0) {
        stage = 1;
        if (t.size() >= 2 && t[0].find("OFF") != std::string::npos) {
          nv = std::atol(t[1].c_str());
          stage = 2;
        } else if (t[0].find("OFF") == std::string::npos) {
          nv = std::atol(t[0].c_str());
          stage = 2;
        }
        continue;
      }
      if (stage == 1) {
        nv = std::atol(t[0].c_str());
        stage = 2;
        continue;
      }
      for (auto& tok : t)
        if (nonfinite_token(tok)) throw_nonfinite(name, ls.number, tok, k < nv ? k : -1);
      ++k;
    }
  } else if (ext == ".ply" && is_ascii_ply(text)) {
    long nv = 0, k = -1;
    while (ls.next(line)) {
      auto t = split_ws(line);
      if (k < 0) {
        if (t.size() >= 3 && t[0] == "element" && t[1] == "vertex") nv = std::atol(t[2].c_str());
        if (!t.empty() && t[0] == "end_header") k = 0;
        continue;
      }
      if (t.empty()) continue;
      for (auto& tok : t)
        if (nonfinite_token(tok)) throw_nonfinite(name, ls.number, tok, k < nv ? k : -1);
      ++k;
    }
  } else if (ext == ".stl" && is_ascii_stl(text)) {
    while (ls.next(line)) {
      auto t = split_ws(line);
      if (t.empty() || (t[0] != "vertex" && t[0] != "facet")) continue;
      for (std::size_t i = 1; i < t.size(); ++i)
        if (nonfinite_token(t[i])) throw_nonfinite(name, ls.number, t[i], -1);
    }
  }
}

struct ObjLines {
  long v_lines = 0, f_lines = 0;
  std::vector<std::string> mtllibs;
};

ObjLines scan_obj(const std::string& text) {
  ObjLines o;
  LineScanner ls(text);
  std::string line;
  while (ls.next(line)) {
    auto t = split_ws(line);
    if (t.empty()) continue;
    if (t[0] == "v") ++o.v_lines;
    else if (t[0] == "f") ++o.f_lines;
    else if (t[0] == "mtllib") {
      auto p = line.find("mtllib") + 6;
      auto s = line.substr(p);
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
      if (!s.empty()) o.mtllibs.push_back(s);
    }
  }
  return o;
}

//! OpenMesh's OBJ reader opens every mtllib file and reads it to its end: a name that resolves
//! to a device, pipe or folder would block it or feed it without end, so only regular files of
//! a material library's size pass.
void check_obj_materials(const std::string& text, const fs::path& dir, const std::string& name) {
  constexpr std::uintmax_t kMaxMtlBytes = 64u << 20;
  for (const auto& m : scan_obj(text).mtllibs) {
    const fs::path p = dir / m;
    std::error_code ec;
    const auto st = fs::status(p, ec);
    if (ec || !fs::exists(st)) continue;  // a missing library is a warning (read_raw_mesh)
    if (!fs::is_regular_file(st))
      throw InvalidInput(name + ": mtllib '" + m + "' names '" + p.string() +
                         "', which is not a regular file (a folder, device or pipe); fix the mtllib line");
    const auto bytes = fs::file_size(p, ec);
    if (!ec && bytes > kMaxMtlBytes)
      throw InvalidInput(name + ": material library '" + m + "' is " + std::to_string(bytes >> 20) +
                         " MB; a material file is text of a few KB, so mtllib probably names the wrong file");
  }
}

//! OpenMesh read fewer vertices than there are `v` lines: name the first unreadable one.
[[noreturn]] void throw_obj_vertex(const std::string& text, const std::string& name) {
  LineScanner ls(text);
  std::string line;
  long v = 0;
  while (ls.next(line)) {
    auto t = split_ws(line);
    if (t.empty() || t[0] != "v") continue;
    if (t.size() < 4 || !full_double(t[1]) || !full_double(t[2]) || !full_double(t[3]))
      throw InvalidInput(name + ": vertex " + std::to_string(v) + " (line " + std::to_string(ls.number) +
                         ") does not have 3 readable coordinates: '" + line +
                         "'; every later vertex index would shift, so fix that line in the file");
    ++v;
  }
  throw InvalidInput(name + ": the OBJ reader could not read every vertex line; check the file");
}

//! OpenMesh dropped faces with fewer than 3 distinct vertices: name the first (or count them).
long obj_degenerate_faces(const std::string& text, const std::string& name, bool repair) {
  LineScanner ls(text);
  std::string line;
  long v = 0, f = 0, dropped = 0;
  while (ls.next(line)) {
    auto t = split_ws(line);
    if (t.empty()) continue;
    if (t[0] == "v") ++v;
    if (t[0] != "f") continue;
    std::vector<long> ids;
    for (std::size_t i = 1; i < t.size(); ++i) {
      long id = std::atol(t[i].substr(0, t[i].find('/')).c_str());
      if (id < 0) id = v + id + 1;
      ids.push_back(id - 1);
    }
    std::vector<long> distinct = ids;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (distinct.size() < 3) {
      if (!repair) {
        std::string vs;
        for (auto id : ids) vs += (vs.empty() ? "" : ", ") + std::to_string(id);
        throw InvalidInput(name + ": face " + std::to_string(f) + " (line " + std::to_string(ls.number) +
                           ", vertices " + vs + ") is degenerate: it has fewer than 3 distinct vertices; " +
                           "pass `repair: true` to load-mesh to drop degenerate faces");
      }
      ++dropped;
    }
    ++f;
  }
  return dropped;
}

// ---------------------------------------------------------------------------------------------
// Validation and repair on the triangle soup.

struct Soup {
  std::vector<Vec3> points;
  std::vector<Vec3> colors;                 // empty or #V
  std::vector<Vec2> vertex_uvs;             // empty or #V
  std::vector<std::array<int, 3>> tris;
  std::vector<int> source;                  // polygon of the file each triangle came from
  std::vector<std::array<Vec2, 3>> uvs;     // empty or #tris
};

std::string face_name(const Soup& s, std::size_t t, bool all_triangles) {
  std::string n = "face " + std::to_string(all_triangles ? t : std::size_t(s.source[t]));
  if (!all_triangles) n += " (triangle " + std::to_string(t) + " of its fan)";
  return n;
}

std::string tri_vertices(const std::array<int, 3>& v) {
  return std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]);
}

//! 0 = fine, 1 = repeats a vertex, 2 = zero area
int degenerate_kind(const Soup& s, const std::array<int, 3>& v) {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return 1;
  const Vec3 &a = s.points[v[0]], &b = s.points[v[1]], &c = s.points[v[2]];
  double l2 = std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()});
  // twice the area over the squared longest edge = height / longest edge; below float
  // resolution of the input coordinates this is a collinear triple
  double cr = OpenMesh::cross(b - a, c - a).norm();
  return (l2 == 0 || cr <= 1e-12 * l2) ? 2 : 0;
}

struct EdgeUse {
  std::uint64_t key;  // (min << 32) | max
  int face;
  int k;              // local edge k runs from corner k to corner k+1
  bool forward() const { return false; }
};

std::uint64_t edge_key(int a, int b) {
  auto lo = std::uint64_t(std::uint32_t(std::min(a, b))), hi = std::uint64_t(std::uint32_t(std::max(a, b)));
  return (lo << 32) | hi;
}

std::vector<EdgeUse> edge_uses(const Soup& s) {
  std::vector<EdgeUse> e;
  e.reserve(s.tris.size() * 3);
  for (std::size_t f = 0; f < s.tris.size(); ++f)
    for (int k = 0; k < 3; ++k) e.push_back({edge_key(s.tris[f][k], s.tris[f][(k + 1) % 3]), int(f), k});
  std::sort(e.begin(), e.end(), [](const EdgeUse& a, const EdgeUse& b) {
    return a.key != b.key ? a.key < b.key : (a.face != b.face ? a.face < b.face : a.k < b.k);
  });
  return e;
}

//! group boundaries [starts[i], starts[i+1]) of equal keys
std::vector<std::size_t> edge_groups(const std::vector<EdgeUse>& e) {
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (i == 0 || e[i].key != e[i - 1].key) starts.push_back(i);
  starts.push_back(e.size());
  return starts;
}

struct UnionFind {
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

int corner_of(const std::array<int, 3>& t, int v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); }

//! A link: faces f and g are glued along their shared edge (a, b).
struct Link {
  int f, g, a, b;
};

//! number of fans per vertex given the links (corners of one vertex glued across links)
std::vector<int> corner_roots(const Soup& s, const std::vector<Link>& links, UnionFind& uf) {
  for (auto& l : links)
    for (int v : {l.a, l.b})
      uf.unite(3 * l.f + corner_of(s.tris[l.f], v), 3 * l.g + corner_of(s.tris[l.g], v));
  std::vector<int> roots(s.tris.size() * 3);
  for (std::size_t c = 0; c < roots.size(); ++c) roots[c] = uf.find(int(c));
  return roots;
}

const char* kRepairHint = "pass `repair: true` to load-mesh to ";

void validate(const Soup& s, const std::string& name, bool all_triangles) {
  // degenerate faces
  {
    std::size_t count = 0, first = 0;
    int kind = 0;
    for (std::size_t f = 0; f < s.tris.size(); ++f)
      if (int k = degenerate_kind(s, s.tris[f])) {
        if (!count++) first = f, kind = k;
      }
    if (count) {
      auto& v = s.tris[first];
      std::string why = kind == 1 ? "repeats a vertex" : "has zero area (its corners are collinear or coincide)";
      throw InvalidInput(name + ": " + plural(count, "degenerate face", "degenerate faces") + " (first: " +
                         face_name(s, first, all_triangles) + " with vertices " + tri_vertices(v) + " " + why +
                         "); " + kRepairHint + "drop degenerate faces");
    }
  }
  auto e = edge_uses(s);
  auto g = edge_groups(e);
  // non-manifold edges
  {
    std::size_t count = 0, first = 0;
    for (std::size_t i = 0; i + 1 < g.size(); ++i)
      if (g[i + 1] - g[i] > 2 && !count++) first = i;
    if (count) {
      auto& u = e[g[first]];
      int a = int(u.key >> 32), b = int(u.key & 0xffffffffu);
      std::string faces;
      for (std::size_t j = g[first]; j < g[first + 1]; ++j)
        faces += (faces.empty() ? "" : ", ") + std::to_string(all_triangles ? e[j].face : s.source[e[j].face]);
      throw InvalidInput(name + ": " + plural(count, "non-manifold edge", "non-manifold edges") +
                         " used by more than two faces (first: edge " + std::to_string(a) + "-" +
                         std::to_string(b) + ", used by faces " + faces + "); " + kRepairHint +
                         "cut them apart");
    }
  }
  // non-manifold vertices: corners glued across 2-face edges must form one fan per vertex
  std::vector<Link> links;
  for (std::size_t i = 0; i + 1 < g.size(); ++i)
    if (g[i + 1] - g[i] == 2) {
      auto &u = e[g[i]], &w = e[g[i] + 1];
      links.push_back({u.face, w.face, int(u.key >> 32), int(u.key & 0xffffffffu)});
    }
  {
    UnionFind uf(s.tris.size() * 3);
    auto roots = corner_roots(s, links, uf);
    std::vector<std::vector<int>> vroots(s.points.size());
    for (std::size_t c = 0; c < roots.size(); ++c) vroots[s.tris[c / 3][c % 3]].push_back(roots[c]);
    std::size_t count = 0;
    int first = -1;
    std::size_t fans = 0;
    for (std::size_t v = 0; v < vroots.size(); ++v) {
      auto& r = vroots[v];
      std::sort(r.begin(), r.end());
      std::size_t n = std::unique(r.begin(), r.end()) - r.begin();
      if (n > 1 && !count++) first = int(v), fans = n;
    }
    if (count)
      throw InvalidInput(name + ": " + plural(count, "non-manifold vertex", "non-manifold vertices") +
                         " whose faces form more than one fan (first: vertex " + std::to_string(first) + " at " +
                         fmt_vec(s.points[first]) + ", " + std::to_string(fans) + " fans); " + kRepairHint +
                         "split such vertices");
  }
  // orientation: the two faces of an edge must traverse it in opposite directions
  {
    std::size_t count = 0;
    std::string first;
    for (auto& l : links) {
      auto& tf = s.tris[l.f];
      auto& tg = s.tris[l.g];
      int fa = corner_of(tf, l.a), ga = corner_of(tg, l.a);
      bool f_ab = tf[(fa + 1) % 3] == l.b, g_ab = tg[(ga + 1) % 3] == l.b;
      if (f_ab == g_ab && !count++) {
        int from = f_ab ? l.a : l.b, to = f_ab ? l.b : l.a;
        first = "edge " + std::to_string(from) + "->" + std::to_string(to) + " in faces " +
                std::to_string(all_triangles ? l.f : s.source[l.f]) + " and " +
                std::to_string(all_triangles ? l.g : s.source[l.g]);
      }
    }
    if (count)
      throw InvalidInput(name + ": inconsistent orientation: " +
                         plural(count, "edge is", "edges are") +
                         " traversed in the same direction by both of its faces (first: " + first + "); " +
                         kRepairHint + "orient each connected component consistently");
  }
}

void flip(Soup& s, std::size_t f) {
  std::swap(s.tris[f][1], s.tris[f][2]);
  if (!s.uvs.empty()) std::swap(s.uvs[f][1], s.uvs[f][2]);
}

int add_vertex_copy(Soup& s, int v) {
  s.points.push_back(s.points[v]);
  if (!s.colors.empty()) s.colors.push_back(s.colors[v]);
  if (!s.vertex_uvs.empty()) s.vertex_uvs.push_back(s.vertex_uvs[v]);
  return int(s.points.size()) - 1;
}

//! Faces referring to a vertex whose position is bitwise equal to that of a lower-id vertex
//! used by some face are pointed at that lower id: duplicated, unwelded vertices (a crack
//! along which the surface falls apart) are joined. The copies stay, unreferenced, so vertex
//! ids of the file stay valid.
void weld_duplicates(Soup& s, RepairLog& log) {
  std::vector<char> used(s.points.size(), 0);
  for (auto& t : s.tris)
    for (int v : t) used[v] = 1;
  std::vector<int> order;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) order.push_back(int(v));
  auto less = [&](int a, int b) {
    const Vec3 &p = s.points[a], &q = s.points[b];
    for (int k = 0; k < 3; ++k)
      if (p[k] != q[k]) return p[k] < q[k];
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> to(s.points.size());
  std::iota(to.begin(), to.end(), 0);
  for (std::size_t i = 1; i < order.size(); ++i)
    if (s.points[order[i]] == s.points[order[i - 1]]) {
      to[order[i]] = to[order[i - 1]];  // the group's lowest id (sorted by id within a position)
      ++log.vertices_welded;
    }
  if (!log.vertices_welded) return;
  for (auto& t : s.tris)
    for (int& v : t) v = to[v];
}

void repair(Soup& s, RepairLog& log) {
  // 0. weld duplicated vertices (before the degenerate test: welding can collapse a face)
  weld_duplicates(s, log);
  // 1. drop degenerate faces
  {
    std::size_t out = 0;
    for (std::size_t f = 0; f < s.tris.size(); ++f) {
      if (degenerate_kind(s, s.tris[f])) {
        ++log.degenerate_faces_dropped;
        continue;
      }
      s.tris[out] = s.tris[f];
      s.source[out] = s.source[f];
      if (!s.uvs.empty()) s.uvs[out] = s.uvs[f];
      ++out;
    }
    s.tris.resize(out);
    s.source.resize(out);
    if (!s.uvs.empty()) s.uvs.resize(out);
  }
  // 2. glue faces pairwise along edges; on a non-manifold edge keep the first face and the
  //    first later one traversing it the other way (else the second face), cut the rest
  auto e = edge_uses(s);
  auto g = edge_groups(e);
  std::vector<Link> links;
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    std::size_t n = g[i + 1] - g[i];
    if (n < 2) continue;
    auto& u = e[g[i]];
    int a = int(u.key >> 32), b = int(u.key & 0xffffffffu);
    std::size_t partner = g[i] + 1;
    if (n > 2) {
      ++log.non_manifold_edges_cut;
      auto dir = [&](const EdgeUse& x) { return s.tris[x.face][x.k] == a; };
      for (std::size_t j = g[i] + 1; j < g[i + 1]; ++j)
        if (dir(e[j]) != dir(u)) {
          partner = j;
          break;
        }
    }
    links.push_back({u.face, e[partner].face, a, b});
  }
  // 3. orient each component by BFS from its lowest face; a link that cannot be made
  //    consistent (Moebius-like) is cut
  {
    std::vector<std::vector<int>> adj(s.tris.size());
    for (std::size_t i = 0; i < links.size(); ++i) {
      adj[links[i].f].push_back(int(i));
      adj[links[i].g].push_back(int(i));
    }
    std::vector<int> state(s.tris.size(), -1);  // -1 unvisited, 0 keep, 1 flip
    std::vector<char> cut(links.size(), 0);
    auto same_dir = [&](const Link& l) {
      auto &tf = s.tris[l.f], &tg = s.tris[l.g];
      return (tf[(corner_of(tf, l.a) + 1) % 3] == l.b) == (tg[(corner_of(tg, l.a) + 1) % 3] == l.b);
    };
    std::vector<int> queue;
    for (std::size_t seed = 0; seed < s.tris.size(); ++seed) {
      if (state[seed] >= 0) continue;
      state[seed] = 0;
      queue.assign(1, int(seed));
      for (std::size_t q = 0; q < queue.size(); ++q) {
        int f = queue[q];
        for (int li : adj[f]) {
          auto& l = links[li];
          int other = l.f == f ? l.g : l.f;
          int want = state[f] ^ (same_dir(l) ? 1 : 0);
          if (state[other] < 0) {
            state[other] = want;
            queue.push_back(other);
          } else if (state[other] != want) {
            cut[li] = 1;
          }
        }
      }
    }
    // the BFS fixed each component's orientation up to a global flip; choose it: a closed
    // component (every edge glued), or an open one enclosing a clear volume, faces outward
    // (positive signed volume), a sheet keeps the winding of the majority of its faces (ties:
    // its lowest face's)
    {
      std::vector<int> comp(s.tris.size(), -1), degree(s.tris.size(), 0);
      for (std::size_t i = 0; i < links.size(); ++i)
        if (!cut[i]) ++degree[links[i].f], ++degree[links[i].g];
      std::vector<std::vector<int>> members;
      for (std::size_t seed = 0; seed < s.tris.size(); ++seed) {
        if (comp[seed] >= 0) continue;
        int c = int(members.size());
        members.emplace_back(1, int(seed));
        comp[seed] = c;
        for (std::size_t q = 0; q < members[c].size(); ++q)
          for (int li : adj[members[c][q]]) {
            if (cut[li]) continue;
            int other = links[li].f == members[c][q] ? links[li].g : links[li].f;
            if (comp[other] < 0) comp[other] = c, members[c].push_back(other);
          }
      }
      for (auto& faces : members) {
        bool closed = true;
        std::size_t flipped = 0;
        for (int f : faces) {
          closed = closed && degree[f] == 3;
          flipped += state[f] == 1;
        }
        // signed volume of the cone from the vertices' mean over the oriented faces, and area
        Vec3 o(0, 0, 0);
        for (int f : faces)
          for (int v : s.tris[f]) o += s.points[v];
        o /= 3.0 * double(faces.size());
        double vol = 0, area = 0;
        for (int f : faces) {
          auto t = s.tris[f];
          if (state[f] == 1) std::swap(t[1], t[2]);
          const Vec3 n = OpenMesh::cross(s.points[t[1]] - o, s.points[t[2]] - o);
          vol += OpenMesh::dot(s.points[t[0]] - o, n) / 6.0;
          area += OpenMesh::cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]).norm() / 2.0;
        }
        // an open surface that still encloses a clear volume (a scan with holes) is turned
        // outward like a closed one; a sheet (|V| small against A^1.5: a sphere has 0.094)
        // keeps its majority winding
        const bool encloses = closed || std::abs(vol) > 0.01 * area * std::sqrt(area);
        const bool reverse = encloses ? vol < 0 : 2 * flipped > faces.size();
        if (reverse)
          for (int f : faces) state[f] ^= 1;
        std::size_t flips = 0;
        for (int f : faces) flips += state[f] == 1;
        if (2 * flips > faces.size()) ++log.components_reversed;  // most of it was stored inside out
      }
    }
    for (std::size_t f = 0; f < s.tris.size(); ++f)
      if (state[f] == 1) {
        flip(s, f);
        ++log.faces_flipped;
      }
    std::size_t out = 0;
    for (std::size_t i = 0; i < links.size(); ++i)
      if (!cut[i]) links[out++] = links[i];
      else ++log.non_manifold_edges_cut;
    links.resize(out);
  }
  // 4. one vertex per fan: the first fan (by lowest corner) keeps the id, others get copies
  {
    UnionFind uf(s.tris.size() * 3);
    auto roots = corner_roots(s, links, uf);
    std::vector<int> first_root(s.points.size(), -1);
    std::map<int, int> copy_of_root;
    for (std::size_t c = 0; c < roots.size(); ++c) {
      int v = s.tris[c / 3][c % 3];
      if (first_root[v] < 0) first_root[v] = roots[c];
      if (roots[c] == first_root[v]) continue;
      auto it = copy_of_root.find(roots[c]);
      if (it == copy_of_root.end()) {
        it = copy_of_root.emplace(roots[c], add_vertex_copy(s, v)).first;
        ++log.vertices_split;
      }
      s.tris[c / 3][c % 3] = it->second;
    }
  }
}

void remove_unreferenced(Soup& s, RepairLog& log) {
  std::vector<int> map(s.points.size(), -1);
  for (auto& t : s.tris)
    for (int v : t) map[v] = 0;
  int n = 0;
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] == 0) {
      map[v] = n;
      s.points[n] = s.points[v];
      if (!s.colors.empty()) s.colors[n] = s.colors[v];
      if (!s.vertex_uvs.empty()) s.vertex_uvs[n] = s.vertex_uvs[v];
      ++n;
    }
  log.unreferenced_removed += int(s.points.size()) - n;
  s.points.resize(n);
  if (!s.colors.empty()) s.colors.resize(n);
  if (!s.vertex_uvs.empty()) s.vertex_uvs.resize(n);
  for (auto& t : s.tris)
    for (int& v : t) v = map[v];
}

}  // namespace

// -------------------------------------------------------------------------------------------

bool RepairLog::empty() const {
  return !vertices_welded && !degenerate_faces_dropped && !faces_flipped && !non_manifold_edges_cut &&
         !vertices_split && !faces_isolated && !unreferenced_removed;
}

std::string RepairLog::summary() const {
  std::vector<std::string> parts;
  if (vertices_welded) parts.push_back("welded " + plural(vertices_welded, "duplicated vertex", "duplicated vertices"));
  if (degenerate_faces_dropped) parts.push_back("dropped " + plural(degenerate_faces_dropped, "degenerate face", "degenerate faces"));
  if (faces_flipped)
    parts.push_back("flipped " + plural(faces_flipped, "face", "faces") +
                    (components_reversed ? " (" + plural(components_reversed, "component", "components") +
                                               " reversed as a whole)"
                                         : std::string()));
  if (non_manifold_edges_cut) parts.push_back("cut " + plural(non_manifold_edges_cut, "edge link", "edge links"));
  if (vertices_split) parts.push_back("added " + plural(vertices_split, "vertex copy", "vertex copies") + " to split non-manifold vertices");
  if (faces_isolated) parts.push_back("isolated " + plural(faces_isolated, "face", "faces") + " OpenMesh could not attach");
  if (unreferenced_removed) parts.push_back("removed " + plural(unreferenced_removed, "unreferenced vertex", "unreferenced vertices"));
  if (parts.empty()) return "nothing to repair";
  std::string s;
  for (auto& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

nlohmann::json RepairLog::to_json() const {
  return {{"vertices_welded", vertices_welded},
          {"degenerate_faces_dropped", degenerate_faces_dropped},
          {"faces_flipped", faces_flipped},
          {"components_reversed", components_reversed},
          {"non_manifold_edges_cut", non_manifold_edges_cut},
          {"vertices_split", vertices_split},
          {"faces_isolated", faces_isolated},
          {"unreferenced_removed", unreferenced_removed},
          {"summary", summary()}};
}

RawMesh read_raw_mesh(const std::string& path, bool repair_mode) {
  RawMesh raw;
  raw.name = fs::path(path).filename().string();
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
    throw IoError(raw.name + ": unsupported mesh format '" + ext + "'; load-mesh reads .ply, .obj, .off and .stl");
  if (!fs::exists(path)) throw IoError(raw.name + ": file not found: '" + path + "'");
  if (!fs::is_regular_file(path))
    throw InvalidInput(raw.name + ": '" + path + "' is not a regular file (a folder, device or pipe); give a mesh file");
  std::string text = read_file(path);
  if (text.empty()) throw InvalidInput(raw.name + ": the file is empty (0 bytes); no vertices to load");
  check_mesh_file_structure(text, ext, raw.name);
  check_text_finite(text, ext, raw.name);
  if (ext == ".obj") check_obj_materials(text, fs::path(path).parent_path(), raw.name);

  RawImporter imp(raw);
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::VertexTexCoord |
                              OpenMesh::IO::Options::FaceTexCoord;
  bool ok;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::IOManager().read(path, imp, opt);
  }
  if (!ok)
    throw IoError(raw.name + ": OpenMesh could not parse this " + ext.substr(1) +
                  " file (bad header or truncated data); check that the file is complete and of the format its extension says");
  if (imp.float_colors_above_one())
    for (auto& c : raw.vertex_colors) c /= 255.0;
  raw.textures = imp.textures();

  if (ext == ".obj") {
    auto lines = scan_obj(text);
    if (long(raw.points.size()) < lines.v_lines) throw_obj_vertex(text, raw.name);
    if (long(raw.polygons.size()) < lines.f_lines) {
      long dropped = obj_degenerate_faces(text, raw.name, repair_mode);
      raw.warnings.push_back("dropped " + plural(std::size_t(dropped), "face", "faces") +
                             " with fewer than 3 distinct vertices");
      raw.dropped_degenerate += int(dropped);
    }
    auto dir = fs::path(path).parent_path();
    for (auto& m : lines.mtllibs)
      if (!fs::exists(dir / m))
        raw.warnings.push_back("material library '" + m + "' named by mtllib was not found next to the OBJ");
    if (!lines.mtllibs.empty()) raw.material_dir = (dir / fs::path(lines.mtllibs.front()).parent_path()).string();
  }
  if (ext == ".obj") {
    // OpenMesh also hands OBJ vt to vertices (last one wins at a seam): only corners count
    raw.vertex_uvs.clear();
    std::size_t with = 0;
    for (auto& uv : raw.polygon_uvs) with += !uv.empty();
    if (with && with < raw.polygons.size()) {
      raw.warnings.push_back("only " + std::to_string(with) + " of " + std::to_string(raw.polygons.size()) +
                             " faces have texture coordinates; UVs dropped");
      raw.polygon_uvs.clear();
    }
  }
  if (raw.polygon_uvs.size() < raw.polygons.size() && !raw.polygon_uvs.empty())
    raw.polygon_uvs.resize(raw.polygons.size());
  if (!raw.vertex_colors.empty()) raw.vertex_colors.resize(raw.points.size(), Vec3(1, 1, 1));
  if (!raw.vertex_uvs.empty()) raw.vertex_uvs.resize(raw.points.size(), Vec2(0, 0));
  return raw;
}

TriMesh build_trimesh(const RawMesh& raw, const LoadMeshOptions& opts, RepairLog* log_out) {
  const std::string& name = raw.name;
  RepairLog log;
  log.degenerate_faces_dropped = raw.dropped_degenerate;
  if (raw.points.empty()) throw InvalidInput(name + ": no vertices; the file is empty or not a mesh");
  if (raw.polygons.empty())
    throw InvalidInput(name + ": " + plural(raw.points.size(), "vertex", "vertices") +
                       " but no faces (a point cloud?); load-mesh needs a triangle or polygon mesh");
  for (std::size_t v = 0; v < raw.points.size(); ++v) {
    auto& p = raw.points[v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InvalidInput(name + ": vertex " + std::to_string(v) + " has a non-finite coordinate " + fmt_vec(p) +
                         "; fix or remove that vertex in the source file (repair cannot invent positions)");
  }
  const long nv = long(raw.points.size());
  bool all_triangles = true;
  for (std::size_t f = 0; f < raw.polygons.size(); ++f) {
    auto& poly = raw.polygons[f];
    if (poly.size() != 3) all_triangles = false;
    for (int v : poly)
      if (v < 0 || v >= nv)
        throw InvalidInput(name + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           ", but the file has " + plural(std::size_t(nv), "vertex", "vertices") +
                           " (valid ids 0.." + std::to_string(nv - 1) +
                           "); the file is truncated or its indices are corrupt (repair cannot fix this)");
  }

  // UVs per corner: OBJ vt per face corner, else PLY per-vertex u,v
  bool poly_uvs = !raw.polygon_uvs.empty();
  for (std::size_t f = 0; poly_uvs && f < raw.polygons.size(); ++f)
    if (raw.polygon_uvs[f].size() != raw.polygons[f].size()) poly_uvs = false;

  Soup s;
  s.points = raw.points;
  s.colors = raw.vertex_colors;
  s.vertex_uvs = raw.vertex_uvs;
  const bool uvs = poly_uvs || !raw.vertex_uvs.empty();
  std::size_t short_polys = 0, first_short = 0;
  for (std::size_t f = 0; f < raw.polygons.size(); ++f) {
    auto& poly = raw.polygons[f];
    if (poly.size() < 3) {
      if (!short_polys++) first_short = f;
      continue;
    }
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
      s.tris.push_back({poly[0], poly[i], poly[i + 1]});
      s.source.push_back(int(f));
      if (uvs) {
        auto uv = [&](std::size_t k) { return poly_uvs ? raw.polygon_uvs[f][k] : raw.vertex_uvs[poly[k]]; };
        s.uvs.push_back({uv(0), uv(i), uv(i + 1)});
      }
    }
  }
  if (short_polys) {
    if (!opts.repair)
      throw InvalidInput(name + ": " + plural(short_polys, "degenerate face", "degenerate faces") + " (first: face " +
                         std::to_string(first_short) + " has " +
                         plural(raw.polygons[first_short].size(), "vertex", "vertices") + "); " + kRepairHint +
                         "drop degenerate faces");
    log.degenerate_faces_dropped += int(short_polys);
  }

  if (opts.repair)
    repair(s, log);
  else
    validate(s, name, all_triangles && !short_polys);
  if (s.tris.empty()) throw InvalidInput(name + ": no faces left after dropping degenerate ones");
  if (opts.remove_unreferenced) remove_unreferenced(s, log);

  TriMesh out;
  out.source_name = name;
  auto& m = out.mesh;
  m.reserve(s.points.size(), s.tris.size() * 3 / 2, s.tris.size());
  for (auto& p : s.points) m.add_vertex(p);
  std::vector<std::array<Vec2, 3>> uv_out;
  // add_face prints to omerr for faces repair isolates; without repair none can fail
  std::optional<QuietOpenMesh> quiet;
  if (opts.repair) quiet.emplace();
  for (std::size_t f = 0; f < s.tris.size(); ++f) {
    auto& t = s.tris[f];
    OMesh::FaceHandle fh = m.add_face(OMesh::VertexHandle(t[0]), OMesh::VertexHandle(t[1]), OMesh::VertexHandle(t[2]));
    if (!fh.is_valid()) {
      if (!opts.repair)
        throw InvalidInput(name + ": face " + std::to_string(s.source[f]) + " (vertices " + tri_vertices(t) +
                           ") cannot be attached to the surface (complex edge or vertex); " + kRepairHint +
                           "isolate such faces");
      // last resort: give the face its own vertices
      std::array<OMesh::VertexHandle, 3> vh;
      for (int k = 0; k < 3; ++k) {
        int c = add_vertex_copy(s, t[k]);
        vh[k] = m.add_vertex(s.points[c]);
      }
      fh = m.add_face(vh[0], vh[1], vh[2]);
      ++log.faces_isolated;
    }
    if (!s.uvs.empty()) uv_out.push_back(s.uvs[f]);
  }
  if (!s.colors.empty()) out.vertex_colors = s.colors;
  for (auto& t : uv_out)
    for (auto& u : t) out.corner_uvs.push_back(u);
  update_face_normals(out);
  if (log_out) *log_out = log;
  return out;
}

// -------------------------------------------------------------------------------------------

// One image IO for the project: nodes/image_io (OpenImageIO).
Image read_image(const std::string& path) { return load_image(path); }

void write_image(const Image& image, const std::string& path) { save_image(image, path); }

std::array<unsigned char, 3> region_color(int r) {
  // Tableau-20-like palette, then golden-ratio hues for more regions
  static const unsigned char kPalette[20][3] = {
      {31, 119, 180}, {255, 127, 14}, {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
      {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
      {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229}};
  if (r < 0) return {60, 60, 60};
  if (r < 20) return {kPalette[r][0], kPalette[r][1], kPalette[r][2]};
  double h = std::fmod(r * 0.6180339887498949, 1.0) * 6.0, s = 0.65, v = 0.9;
  int i = int(h);
  double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double rgb[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  auto c = rgb[i % 6];
  return {(unsigned char)(c[0] * 255), (unsigned char)(c[1] * 255), (unsigned char)(c[2] * 255)};
}

// -------------------------------------------------------------------------------------------
// nodes/geometry/types.h free functions

LoadedMesh load_mesh_file(const std::string& path, const LoadMeshOptions& opts) {
  RawMesh raw = read_raw_mesh(path, opts.repair);
  RepairLog repairs;
  LoadedMesh out{build_trimesh(raw, opts, &repairs), {}, {}};  // built in place: assigning an OpenMesh mesh copies it
  out.repairs = std::move(repairs);
  out.warnings = raw.warnings;
  TriMesh& mesh = out.mesh;
  const auto dir = fs::path(path).parent_path();
  std::string tex;
  if (!opts.texture.empty()) {
    fs::path t(opts.texture);
    tex = (t.is_absolute() ? t : dir / t).string();
    if (!fs::exists(tex))
      throw IoError(raw.name + ": texture '" + opts.texture + "' not found (looked for '" + tex +
                    "'; a relative texture path is taken from the mesh file's folder)");
  } else if (!raw.textures.empty()) {
    if (raw.textures.size() > 1) {
      std::string all;
      for (auto& t : raw.textures) all += (all.empty() ? "" : ", ") + t;
      throw InvalidInput(raw.name + ": the materials use " + std::to_string(raw.textures.size()) +
                         " textures (" + all + "); Patina keeps one texture per mesh: pass `texture:` to choose one");
    }
    fs::path cand[2] = {fs::path(raw.material_dir.empty() ? dir.string() : raw.material_dir) / raw.textures[0],
                        dir / raw.textures[0]};
    for (auto& c : cand)
      if (fs::exists(c)) {
        tex = c.string();
        break;
      }
    if (tex.empty())
      out.warnings.push_back("texture '" + raw.textures[0] + "' named by the material library was not found; " +
                             "loaded without texture (pass `texture:` to give one)");
  }
  if (!tex.empty()) {
    if (mesh.corner_uvs.empty())
      throw InvalidInput(raw.name + ": a texture ('" + fs::path(tex).filename().string() +
                         "') was given but the mesh has no UV coordinates to map it with");
    mesh.texture = read_image(tex);
    mesh.texture_name = fs::path(tex).filename().string();
  }
  std::size_t isolated = 0;
  for (auto vh : mesh.mesh.vertices())
    if (mesh.mesh.is_isolated(vh)) ++isolated;
  if (isolated)
    out.warnings.push_back(plural(isolated, "vertex is", "vertices are") +
                           " not used by any face; kept so that vertex ids match the file " +
                           "(pass `remove_unreferenced: true` to drop them)");
  return out;
}

TriMesh read_mesh(const std::string& path, const LoadMeshOptions& opts) {
  return std::move(load_mesh_file(path, opts).mesh);
}

}  // namespace patina

namespace patina {

namespace {

//! a compacted copy of the mesh (OpenMesh's writers index elements by handle)
OMesh export_copy(const TriMesh& mesh) {
  OMesh m = mesh.mesh;
  m.garbage_collection();
  return m;
}

void check_writable(const std::string& path) {
  auto parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw IoError("cannot write '" + path + "': folder '" + parent.string() + "' does not exist");
}

void om_write(const OMesh& m, const std::string& path, OpenMesh::IO::Options opt, std::streamsize precision) {
  bool ok;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::write_mesh(m, path, opt, precision);
  }
  if (!ok) throw IoError("cannot write '" + path + "' (OpenMesh's writer failed; is the folder writable?)");
}

}  // namespace

void write_mesh(const TriMesh& mesh, const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
    throw IoError("cannot write '" + path + "': unsupported mesh format '" + ext + "' (use .ply, .obj, .off or .stl)");
  check_writable(path);
  if (mesh.mesh.has_face_status())
    for (auto fh : mesh.mesh.all_faces())
      if (mesh.mesh.status(fh).deleted())
        throw InvalidInput("write_mesh: the mesh has deleted faces; call garbage_collection() before writing");
  OMesh m = export_copy(mesh);
  using O = OpenMesh::IO::Options;
  O opt;
  const bool colors = mesh.vertex_colors.size() == m.n_vertices() && m.n_vertices() > 0;
  // OpenMesh 9's OBJ writer refuses vertex colors; STL has none
  if (colors && ext != ".stl" && ext != ".obj") {
    m.request_vertex_colors();
    for (auto vh : m.vertices()) {
      auto c = mesh.vertex_colors[vh.idx()];
      auto q = [](double x) { return (unsigned char)std::lround(std::clamp(x, 0.0, 1.0) * 255.0); };
      m.set_color(vh, OMesh::Color(q(c[0]), q(c[1]), q(c[2])));
    }
    opt += O::VertexColor;
  }
  if (ext == ".ply") {
    om_write(m, path, opt + O::Binary, 9);
    return;
  }
  if (ext == ".stl") {
    om_write(m, path, O::Binary, 9);
    return;
  }
  if (ext == ".off") {
    om_write(m, path, opt, 9);
    return;
  }
  // OBJ: UVs as per-halfedge texcoords (OpenMesh's OBJ writer keys them by the halfedge's
  // to-vertex); a texture goes next to it as <stem>_texture.png and the writer's material file
  // (<stem>.mat, OpenMesh's name) is rewritten to reference it through map_Kd.
  const bool uvs = mesh.corner_uvs.size() == 3 * m.n_faces() && m.n_faces() > 0;
  const bool tex = uvs && mesh.texture.width > 0;
  if (uvs) {
    m.request_halfedge_texcoords2D();
    // OpenMesh's writer lists the texcoords of every halfedge, boundary ones included: give
    // those a value that is used anyway so no garbage `vt` lines appear
    for (auto h : m.halfedges()) m.set_texcoord2D(h, mesh.corner_uvs[0]);
    for (auto fh : m.faces()) {
      auto fv = mesh.face_vertices(fh.idx());
      for (auto h : m.fh_range(fh)) {
        int k = 0;
        while (k < 2 && fv[k] != m.to_vertex_handle(h).idx()) ++k;
        m.set_texcoord2D(h, mesh.corner_uvs[3 * fh.idx() + k]);
      }
    }
    opt += O::FaceTexCoord;
  }
  if (tex) {
    m.request_face_colors();
    for (auto fh : m.faces()) m.set_color(fh, OMesh::Color(255, 255, 255));
    opt += O::FaceColor;
  }
  om_write(m, path, opt, 10);
  if (tex) {
    const fs::path p(path);
    const std::string png = p.stem().string() + "_texture.png";
    write_image(mesh.texture, (p.parent_path() / png).string());
    const fs::path mat = p.parent_path() / (p.stem().string() + ".mat");
    std::ofstream out(mat, std::ios::trunc);
    out << "# written by Patina; texture '" << mesh.texture_name << "'\n"
        << "newmtl mat0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " << png << "\n";
    if (!out) throw IoError("cannot write material file '" + mat.string() + "'");
  }
}

void write_partition_ply(const TriMesh& mesh, const Partition& p, const std::string& path) {
  if (p.labels.size() != mesh.num_faces())
    throw InvalidInput("write_partition_ply: the partition has " + std::to_string(p.labels.size()) +
                       " labels but the mesh has " + std::to_string(mesh.num_faces()) +
                       " faces; export the partition with the mesh it was computed on");
  if (extension_of(path) != ".ply") throw IoError("write_partition_ply: '" + path + "' must end in .ply");
  check_writable(path);
  OMesh m = export_copy(mesh);
  m.request_face_colors();
  OpenMesh::FPropHandleT<int> region;
  m.add_property(region, "region");
  m.property(region).set_persistent(true);
  for (auto fh : m.faces()) {
    int r = p.labels[fh.idx()];
    m.property(region, fh) = r;
    auto c = region_color(r);
    m.set_color(fh, OMesh::Color(c[0], c[1], c[2]));
  }
  using O = OpenMesh::IO::Options;
  om_write(m, path, O::Binary | O::FaceColor | O::Custom, 9);
}

void update_face_normals(TriMesh& mesh) {
  for (auto fh : mesh.mesh.faces()) {
    auto v = mesh.face_vertices(fh.idx());
    Vec3 n = OpenMesh::cross(mesh.point(v[1]) - mesh.point(v[0]), mesh.point(v[2]) - mesh.point(v[0]));
    double len = n.norm();
    mesh.mesh.set_normal(fh, (len > 0 && std::isfinite(len)) ? Vec3(n / len) : Vec3(0, 0, 0));
  }
}

TriMesh make_trimesh(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& faces) {
  TriMesh out;
  out.source_name = "make_trimesh";
  const long nv = long(points.size());
  for (std::size_t v = 0; v < points.size(); ++v)
    if (!std::isfinite(points[v][0]) || !std::isfinite(points[v][1]) || !std::isfinite(points[v][2]))
      throw InvalidInput("make_trimesh: vertex " + std::to_string(v) + " has a non-finite coordinate " +
                         fmt_vec(points[v]));
  out.mesh.reserve(points.size(), faces.size() * 3 / 2, faces.size());
  for (auto& p : points) out.mesh.add_vertex(p);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    auto& t = faces[f];
    for (int v : t)
      if (v < 0 || v >= nv)
        throw InvalidInput("make_trimesh: face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           " but there are " + std::to_string(nv) + " vertices");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidInput("make_trimesh: face " + std::to_string(f) + " (" + tri_vertices(t) + ") repeats a vertex");
    OMesh::FaceHandle fh =
        out.mesh.add_face(OMesh::VertexHandle(t[0]), OMesh::VertexHandle(t[1]), OMesh::VertexHandle(t[2]));
    if (!fh.is_valid())
      throw InvalidInput("make_trimesh: face " + std::to_string(f) + " (" + tri_vertices(t) +
                         ") makes the mesh non-manifold or flips orientation (OpenMesh rejected it)");
  }
  update_face_normals(out);
  return out;
}

}  // namespace patina

namespace patina {

std::vector<fs::path> obj_sidecars(const fs::path& obj) {
  std::vector<fs::path> out;
  std::ifstream in(obj);
  if (!in) return out;
  auto rest_of = [](const std::string& line, const std::string& key) {
    auto s = line.substr(line.find(key) + key.size());
    s.erase(0, s.find_first_not_of(" \t"));
    auto e = s.find_last_not_of(" \t\r");
    return e == std::string::npos ? std::string() : s.substr(0, e + 1);
  };
  std::string line;
  std::vector<fs::path> mtls;
  while (std::getline(in, line)) {
    auto t = split_ws(line);
    if (t.size() >= 2 && t[0] == "mtllib") mtls.push_back(obj.parent_path() / rest_of(line, "mtllib"));
  }
  for (auto& m : mtls) {
    out.push_back(m);
    std::ifstream mi(m);
    while (mi && std::getline(mi, line)) {
      auto t = split_ws(line);
      if (t.size() >= 2 && t[0] == "map_Kd") out.push_back(m.parent_path() / rest_of(line, "map_Kd"));
    }
  }
  return out;
}

}  // namespace patina
