// OpenMesh's IO headers must come before any mesh header (OpenMesh documentation).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "nodes/io/mesh_io.h"
#include "nodes/io/image_io.h"
#include "nodes/io/mesh_file_checks.h"
#include "nodes/io/mesh_io_internal.h"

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

using namespace mesh_io_detail;

namespace {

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

}  // namespace

// -------------------------------------------------------------------------------------------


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
