// MultiresSurface: cache serialization, the .pmr hierarchy file and the exporters
// (docs/resample.md describes the formats).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "framework/binary.h"
#include "framework/errors.h"
#include "framework/node.h"
#include "framework/registry.h"
#include "nodes/metrics/mesh_measures.h"
#include "nodes/geometry/multires.h"
#include "nodes/multires/analysis.h"

namespace patina {

namespace {

static_assert(std::is_trivially_copyable_v<Vec3>);
constexpr std::uint32_t kFormat = 3;  // formats 1 to 3 are read (CHANGELOG.md)
constexpr char kPmrMagic[8] = {'P', 'A', 'T', 'I', 'N', 'A', 'M', 'R'};

void write_surface(const MultiresSurface& s, BinaryWriter& w) {
  w.u32(kFormat);
  w.u64(s.levels.size());
  for (const auto& l : s.levels) {
    w.vec(l.points);
    w.vec(l.faces);
  }
  w.u64(s.details.size());
  for (const auto& d : s.details) w.vec(d);
  w.vec(s.creases);
  w.vec(s.finest_colors);
  w.u64(s.level_colors.size());
  for (const auto& c : s.level_colors) w.vec(c);
  w.u64(s.level_uvs.size());
  for (const auto& u : s.level_uvs) w.vec(u);
  w.vec(s.finest_split);
}

std::shared_ptr<MultiresSurface> read_surface(BinaryReader& r) {
  const std::uint32_t fmt = r.u32();
  if (fmt < 1 || fmt > kFormat)
    throw IoError("MultiresSurface: unknown format version " + std::to_string(fmt) + " (expected 1 to " +
                  std::to_string(kFormat) + ")");
  auto s = std::make_shared<MultiresSurface>();
  const auto nl = r.u64();
  if (nl > 64) throw IoError("MultiresSurface: corrupt data (" + std::to_string(nl) + " levels)");
  s->levels.resize(nl);
  for (auto& l : s->levels) {
    l.points = r.vec<Vec3>();
    l.faces = r.vec<std::array<int, 4>>();
  }
  const auto nd = r.u64();
  if (nd > 64) throw IoError("MultiresSurface: corrupt data (" + std::to_string(nd) + " detail levels)");
  s->details.resize(nd);
  for (auto& d : s->details) d = r.vec<Vec3>();
  s->creases = r.vec<std::array<int, 2>>();
  s->finest_colors = r.vec<Vec3>();
  const auto nc = r.u64();
  if (nc > 64) throw IoError("MultiresSurface: corrupt data (" + std::to_string(nc) + " color levels)");
  s->level_colors.resize(nc);
  for (auto& c : s->level_colors) c = r.vec<Vec3>();
  if (fmt >= 2) {
    const auto nu = r.u64();
    if (nu > 64) throw IoError("MultiresSurface: corrupt data (" + std::to_string(nu) + " UV levels)");
    s->level_uvs.resize(nu);
    for (auto& u : s->level_uvs) u = r.vec<Vec2>();
  }
  if (fmt >= 3) s->finest_split = r.vec<std::uint8_t>();
  if (!s->finest_split.empty()) {
    if (s->levels.empty() || s->finest_split.size() != s->levels.back().faces.size())
      throw IoError("MultiresSurface: corrupt data (" + std::to_string(s->finest_split.size()) +
                    " finest diagonals for " + std::to_string(s->levels.empty() ? 0 : s->levels.back().faces.size()) +
                    " finest quads)");
    for (std::size_t f = 0; f < s->finest_split.size(); ++f)
      if (s->finest_split[f] > 1)
        throw IoError("MultiresSurface: corrupt data (finest quad " + std::to_string(f) + " has diagonal " +
                      std::to_string(int(s->finest_split[f])) + "; expected 0 or 1)");
  }
  // cross-checks so a damaged file is rejected here rather than crashing a node later
  auto corrupt = [](const std::string& what) { throw IoError("MultiresSurface: corrupt data (" + what + ")"); };
  for (std::size_t l = 0; l < s->levels.size(); ++l) {
    const auto& lv = s->levels[l];
    for (const auto& f : lv.faces)
      for (int v : f)
        if (v < 0 || v >= int(lv.points.size()))
          throw IoError("MultiresSurface: level " + std::to_string(l) + " has a face with vertex id " +
                        std::to_string(v) + " outside [0, " + std::to_string(lv.points.size()) + ")");
    for (const auto& p : lv.points)
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        corrupt("level " + std::to_string(l) + " has a non-finite point");
    // every level splits each quad of the one before into 4 (this also bounds the refinement
    // a reader of the hierarchy does by the size of the file)
    if (l > 0 && lv.faces.size() != 4 * s->levels[l - 1].faces.size())
      corrupt("level " + std::to_string(l) + " has " + std::to_string(lv.faces.size()) + " quads, level " +
              std::to_string(l - 1) + " " + std::to_string(s->levels[l - 1].faces.size()) +
              "; each level has 4 times the quads of the one before");
  }
  auto per_level = [&](const auto& lists, const char* what) {
    if (lists.size() > s->levels.size())
      corrupt(std::to_string(lists.size()) + " " + what + " levels for " + std::to_string(s->levels.size()) + " levels");
    for (std::size_t l = 0; l < lists.size(); ++l)
      if (!lists[l].empty() && lists[l].size() != s->levels[l].points.size())
        corrupt(std::string(what) + " of level " + std::to_string(l) + ": " + std::to_string(lists[l].size()) +
                " for " + std::to_string(s->levels[l].points.size()) + " points");
  };
  per_level(s->details, "detail");
  per_level(s->level_colors, "color");
  per_level(s->level_uvs, "UV");
  if (!s->finest_colors.empty() && (s->levels.empty() || s->finest_colors.size() != s->levels.back().points.size()))
    corrupt(std::to_string(s->finest_colors.size()) + " finest colors for " +
            std::to_string(s->levels.empty() ? 0 : s->levels.back().points.size()) + " finest points");
  for (const auto& c : s->creases)
    if (s->levels.empty() || c[0] < 0 || c[1] < 0 || c[0] >= int(s->levels[0].points.size()) ||
        c[1] >= int(s->levels[0].points.size()))
      corrupt("sharp edge (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ") outside the level-0 points");
  return s;
}

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open for writing");
  return f;
}

std::string sibling(const std::filesystem::path& p, const std::string& suffix) {
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

}  // namespace

std::vector<std::array<int, 3>> level_triangles(const MultiresSurface& s, int level, const std::vector<Vec3>& points) {
  const auto& lv = s.levels.at(level);
  if (level + 1 != int(s.levels.size()) || s.finest_split.size() != lv.faces.size()) return split_quads(lv.faces, points);
  std::vector<std::array<int, 3>> t(2 * lv.faces.size());
  for (std::size_t i = 0; i < lv.faces.size(); ++i) {
    const auto& q = lv.faces[i];
    if (s.finest_split[i] == 0) t[2 * i] = {q[0], q[1], q[2]}, t[2 * i + 1] = {q[0], q[2], q[3]};
    else t[2 * i] = {q[0], q[1], q[3]}, t[2 * i + 1] = {q[1], q[2], q[3]};
  }
  return t;
}

void write_pmr(const MultiresSurface& s, const std::string& path) {
  BinaryWriter w;
  for (char c : kPmrMagic) w.pod(c);
  write_surface(s, w);
  auto f = open_out(path);
  f.write(w.data().data(), std::streamsize(w.data().size()));
  if (!f) throw IoError(path + ": write failed");
}

MultiresSurface read_pmr(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open for reading");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string data = ss.str();
  if (data.size() < sizeof(kPmrMagic) || data.compare(0, sizeof(kPmrMagic), kPmrMagic, sizeof(kPmrMagic)) != 0)
    throw IoError(path + ": not a Patina .pmr file (bad magic; expected 'PATINAMR')");
  BinaryReader r(std::string_view(data).substr(sizeof(kPmrMagic)));
  try {
    auto s = read_surface(r);
    if (!r.at_end()) throw IoError("trailing bytes");
    return *s;
  } catch (const IoError& e) {
    throw IoError(path + ": " + e.what());
  }
}

void write_level_obj(const MultiresSurface& s, int level, const std::string& path) {
  if (level < 0 || level >= int(s.levels.size()))
    throw InvalidInput("multires export: level " + std::to_string(level) + " outside [0, " +
                       std::to_string(s.levels.size()) + ")");
  const auto& lv = s.levels[level];
  const bool colors = level < int(s.level_colors.size()) && s.level_colors[level].size() == lv.points.size();
  std::vector<std::array<int, 2>> creases;
  if (!s.creases.empty()) creases = hierarchy_of(s).creases(level);
  auto f = open_out(path);
  f << "# Patina multiresolution surface, level " << level << " of " << s.levels.size() << ": "
    << lv.points.size() << " vertices, " << lv.faces.size() << " quads, " << creases.size() << " sharp edges\n";
  f << "# sharp edges: 't crease 2/1/0 a b 10' lines (OpenSubdiv's OBJ shape tags, 0-based vertex ids,\n"
       "# sharpness 10 = infinitely sharp) and the same pairs 1-based as '# crease a b' comments\n";
  char buf[160];
  for (std::size_t v = 0; v < lv.points.size(); ++v) {
    const auto& p = lv.points[v];
    if (colors) {
      const auto& c = s.level_colors[level][v];
      std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g %.6g %.6g %.6g\n", p[0], p[1], p[2], c[0], c[1], c[2]);
    } else {
      std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    f << buf;
  }
  const bool uvs = level < int(s.level_uvs.size()) && s.level_uvs[level].size() == lv.points.size();
  if (uvs)
    for (const auto& u : s.level_uvs[level]) {
      std::snprintf(buf, sizeof buf, "vt %.17g %.17g\n", u[0], u[1]);
      f << buf;
    }
  for (const auto& q : lv.faces) {
    f << 'f';
    for (int v : q) {
      f << ' ' << v + 1;
      if (uvs) f << '/' << v + 1;
    }
    f << '\n';
  }
  for (const auto& c : creases) f << "t crease 2/1/0 " << c[0] << ' ' << c[1] << " 10\n";
  for (const auto& c : creases) f << "# crease " << c[0] + 1 << ' ' << c[1] + 1 << '\n';
  if (!f) throw IoError(path + ": write failed");
}

void write_finest_ply(const MultiresSurface& s, const std::string& path, bool limit) {
  if (s.levels.empty()) throw InvalidInput("multires export: the surface has no levels");
  const int last = int(s.levels.size()) - 1;
  const auto& lv = s.levels[last];
  std::vector<Vec3> pts = limit ? hierarchy_of(s).limit(lv.points) : lv.points;
  const bool colors = s.finest_colors.size() == pts.size();
  auto f = open_out(path);
  f << "ply\nformat binary_little_endian 1.0\ncomment Patina multiresolution surface, "
    << (limit ? "OpenSubdiv limit positions of the finest level" : "finest level") << "\nelement vertex "
    << pts.size() << "\nproperty double x\nproperty double y\nproperty double z\n";
  if (colors) f << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  f << "element face " << 2 * lv.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t v = 0; v < pts.size(); ++v) {
    f.write(reinterpret_cast<const char*>(&pts[v][0]), 3 * sizeof(double));
    if (colors)
      for (int c = 0; c < 3; ++c) {
        const unsigned char u = static_cast<unsigned char>(std::lround(std::clamp(s.finest_colors[v][c], 0.0, 1.0) * 255));
        f.put(char(u));
      }
  }
  for (const auto& tri : level_triangles(s, int(s.levels.size()) - 1, pts)) {
    f.put(char(3));
    f.write(reinterpret_cast<const char*>(tri.data()), 3 * sizeof(int));
  }
  if (!f) throw IoError(path + ": write failed");
}

void register_multires_type(Registry& registry) {
  ValueType t;
  t.name = MultiresSurface::kTypeName;
  t.version = kFormat;
  t.doc = "Catmull-Clark multiresolution surface: control meshes M_H0..M_H(L-1), detail vectors, creases";
  t.write = [](const Value& v, BinaryWriter& w) { write_surface(value_as<MultiresSurface>(v), w); };
  t.read = [](BinaryReader& r) -> ValuePtr { return read_surface(r); };
  registry.add_type(std::move(t));
  registry.add_exporter(MultiresSurface::kTypeName, ".obj",
                        "finest level as OBJ quads, plus every level l as <stem>.L<l>.obj beside it (creases as "
                        "'t crease' tags)",
                        [](const Value& v, const std::filesystem::path& p) {
                          const auto& s = value_as<MultiresSurface>(v);
                          write_level_obj(s, int(s.levels.size()) - 1, p.string());
                          for (int l = 0; l < int(s.levels.size()); ++l)
                            write_level_obj(s, l, sibling(p, ".L" + std::to_string(l) + ".obj"));
                        });
  registry.add_exporter(MultiresSurface::kTypeName, ".ply",
                        "finest level as triangles, plus <stem>.limit.ply: OpenSubdiv's limit surface at the "
                        "finest vertices",
                        [](const Value& v, const std::filesystem::path& p) {
                          const auto& s = value_as<MultiresSurface>(v);
                          write_finest_ply(s, p.string(), false);
                          write_finest_ply(s, sibling(p, ".limit.ply"), true);
                        });
  registry.add_exporter(MultiresSurface::kTypeName, ".pmr",
                        "the whole hierarchy (levels, details, creases, colors), read back by read_pmr / "
                        "load-multires",
                        [](const Value& v, const std::filesystem::path& p) {
                          write_pmr(value_as<MultiresSurface>(v), p.string());
                        });
}

}  // namespace patina

namespace patina {

NodeSpec make_load_multires_spec() {
  NodeSpec s;
  s.type = "load-multires";
  s.version = 1;
  s.doc = "reads a .pmr hierarchy file written by the MultiresSurface .pmr exporter";
  s.inputs = {{"path", "File", "a .pmr file"}};
  s.outputs = {{"surface", "MultiresSurface", "the hierarchy as written"}};
  s.run = [](const NodeInputs& in, const ParamSet&, Context&) -> NodeOutputs {
    const auto& f = in.get<FileValue>("path");
    return {{"surface", std::make_shared<MultiresSurface>(read_pmr(f.path.string()))}};
  };
  return s;
}

}  // namespace patina
