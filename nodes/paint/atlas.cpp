#include "nodes/paint/atlas.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "framework/errors.h"
#include "nodes/paint/bake.h"
#include "nodes/paint/chart_pack.h"

namespace patina {

namespace {

constexpr std::uint32_t kAtlasBinaryVersion = 1;

void put_vec2s(BinaryWriter& out, const std::vector<Vec2>& v) {
  std::vector<double> flat;
  flat.reserve(v.size() * 2);
  for (const auto& q : v) flat.push_back(q[0]), flat.push_back(q[1]);
  out.vec(flat);
}
std::vector<Vec2> get_vec2s(BinaryReader& in) {
  auto flat = in.vec<double>();
  if (flat.size() % 2) throw IoError("atlas cache entry: odd uv array");
  std::vector<Vec2> v(flat.size() / 2);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec2(flat[2 * i], flat[2 * i + 1]);
  return v;
}
void put_vec3(BinaryWriter& out, const Vec3& v) { out.f64(v[0]), out.f64(v[1]), out.f64(v[2]); }
Vec3 get_vec3(BinaryReader& in) {
  double x = in.f64(), y = in.f64(), z = in.f64();
  return Vec3(x, y, z);
}

void draw_line(Image& img, Vec2 a, Vec2 b, const float* rgba) {
  const double len = std::max(std::abs(b[0] - a[0]), std::abs(b[1] - a[1]));
  const int steps = std::max(1, int(std::ceil(len * 2)));
  for (int i = 0; i <= steps; ++i) {
    const Vec2 p = a + (b - a) * (double(i) / steps);
    const int x = int(std::floor(p[0])), y = int(std::floor(p[1]));
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
    for (int c = 0; c < img.channels; ++c) img.at(x, y, c) = rgba[c];
  }
}

}  // namespace

Atlas make_atlas_layout(const MeshArrays& m, const std::vector<int>& labels, const AtlasParams& p) {
  atlas_params().check(p);
  ChartFlattenParams fp;
  fp.min_cos = p.min_cos;
  fp.relax = p.relax;
  fp.threads = p.threads;
  std::vector<FlatChart> flat = flatten_charts(m, labels, fp);

  std::vector<std::vector<Vec2>> pts(flat.size());
  for (std::size_t c = 0; c < flat.size(); ++c)
    for (const auto& t : flat[c].uv) pts[c].insert(pts[c].end(), t.begin(), t.end());
  ChartPackParams pp;
  pp.width = p.width;
  pp.height = p.height;
  pp.padding = p.padding;
  pp.texels_per_unit = p.texels_per_unit;
  ChartPackResult packed = pack_charts(pts, pp);

  Atlas a;
  a.points = m.points;
  a.faces = m.faces;
  a.texels_per_unit = packed.texels_per_unit;
  a.padding = p.padding;
  a.image_format = p.image_format;
  a.min_cos = p.min_cos;
  a.relax = p.relax == ChartRelax::Lscm;
  a.corner_uvs.assign(3 * m.faces.size(), Vec2(0, 0));
  a.face_chart.assign(m.faces.size(), -1);
  a.charts.resize(flat.size());
  const double s = packed.texels_per_unit;
  for (std::size_t c = 0; c < flat.size(); ++c) {
    const FlatChart& fc = flat[c];
    const ChartPlacement& pl = packed.placements[c];
    const double co = std::cos(pl.angle), si = std::sin(pl.angle);
    Atlas::Chart& ch = a.charts[c];
    ch.region = fc.region;
    ch.normal = fc.normal;
    ch.faces = int(fc.faces.size());
    ch.area_3d = fc.area_3d;
    ch.x = pl.x, ch.y = pl.y, ch.w = pl.w, ch.h = pl.h;
    ch.angle = pl.angle;
    ch.relaxed = fc.relaxed;
    for (std::size_t i = 0; i < fc.faces.size(); ++i) {
      const int f = fc.faces[i];
      a.face_chart[f] = int(c);
      std::array<Vec2, 3> px;
      for (int k = 0; k < 3; ++k) {
        const Vec2& q = fc.uv[i][k];
        px[k] = pl.offset + Vec2(co * q[0] - si * q[1], si * q[0] + co * q[1]) * s;
        a.corner_uvs[3 * f + k] = Vec2(std::clamp(px[k][0] / p.width, 0.0, 1.0),
                                       std::clamp(px[k][1] / p.height, 0.0, 1.0));
      }
      ch.area_uv += 0.5 * ((px[1][0] - px[0][0]) * (px[2][1] - px[0][1]) -
                           (px[1][1] - px[0][1]) * (px[2][0] - px[0][0]));
    }
  }
  a.image.width = p.width;
  a.image.height = p.height;
  a.image.channels = 3;
  a.image.pixels.assign(std::size_t(p.width) * p.height * 3, 0.8f);
  return a;
}

Atlas make_atlas(const TriMesh& mesh, const Partition& partition, const AtlasParams& p) {
  if (mesh.num_faces() == 0) throw InvalidInput("atlas: " + mesh.source_name + " has no faces");
  if (partition.labels.size() != mesh.num_faces())
    throw InvalidInput("atlas: partition has " + std::to_string(partition.labels.size()) + " labels but " +
                       mesh.source_name + " has " + std::to_string(mesh.num_faces()) +
                       " faces; wire the partition computed on this mesh");
  atlas_params().check(p);
  MeshArrays m = MeshArrays::from(mesh);
  Atlas a = make_atlas_layout(m, partition.labels, p);
  BakeParams bp;
  bp.source = p.source;
  bp.wrap = p.wrap;
  bake_atlas(mesh, a, bp);
  return a;
}

void write_image_binary(const Image& img, BinaryWriter& out) {
  out.u32(1);
  out.i64(img.width);
  out.i64(img.height);
  out.i64(img.channels);
  out.vec(img.pixels);
}

Image read_image_binary(BinaryReader& in) {
  if (in.u32() != 1) throw IoError("image cache entry: unknown version");
  Image img;
  const auto w = in.i64(), h = in.i64(), c = in.i64();
  if (w < 0 || h < 0 || c < 0 || w > (1 << 20) || h > (1 << 20) || c > 64)
    throw IoError("image cache entry: size " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c));
  img.width = int(w);
  img.height = int(h);
  img.channels = int(c);
  img.pixels = in.vec<float>();
  if (img.width < 0 || img.height < 0 || img.channels < 0 ||
      img.pixels.size() != std::size_t(img.width) * img.height * img.channels)
    throw IoError("image cache entry: size does not match its pixels");
  return img;
}

void write_atlas(const Atlas& a, BinaryWriter& out) {
  out.u32(kAtlasBinaryVersion);
  std::vector<double> pts;
  for (const auto& q : a.points) pts.push_back(q[0]), pts.push_back(q[1]), pts.push_back(q[2]);
  out.vec(pts);
  std::vector<std::int32_t> faces;
  for (const auto& t : a.faces) faces.insert(faces.end(), t.begin(), t.end());
  out.vec(faces);
  put_vec2s(out, a.corner_uvs);
  std::vector<std::int32_t> fc(a.face_chart.begin(), a.face_chart.end());
  out.vec(fc);
  out.u64(a.charts.size());
  for (const auto& c : a.charts) {
    out.i64(c.region);
    put_vec3(out, c.normal);
    out.i64(c.faces);
    out.f64(c.area_3d);
    out.f64(c.area_uv);
    out.i64(c.x), out.i64(c.y), out.i64(c.w), out.i64(c.h);
    out.f64(c.angle);
    out.u32(c.relaxed ? 1 : 0);
  }
  write_image_binary(a.image, out);
  out.f64(a.texels_per_unit);
  out.i64(a.padding);
  out.str(a.image_format);
  out.f64(a.min_cos);
  out.u32(a.relax ? 1 : 0);
}

std::shared_ptr<const Atlas> read_atlas(BinaryReader& in) {
  if (in.u32() != kAtlasBinaryVersion) throw IoError("atlas cache entry: unknown version");
  auto a = std::make_shared<Atlas>();
  auto pts = in.vec<double>();
  if (pts.size() % 3) throw IoError("atlas cache entry: bad point array");
  for (std::size_t i = 0; i < pts.size(); i += 3) a->points.emplace_back(pts[i], pts[i + 1], pts[i + 2]);
  auto faces = in.vec<std::int32_t>();
  if (faces.size() % 3) throw IoError("atlas cache entry: bad face array");
  for (std::size_t i = 0; i < faces.size(); i += 3) a->faces.push_back({faces[i], faces[i + 1], faces[i + 2]});
  a->corner_uvs = get_vec2s(in);
  auto fc = in.vec<std::int32_t>();
  a->face_chart.assign(fc.begin(), fc.end());
  const auto nc = in.count(100, "atlas charts");
  a->charts.resize(nc);
  for (auto& c : a->charts) {
    c.region = int(in.i64());
    c.normal = get_vec3(in);
    c.faces = int(in.i64());
    c.area_3d = in.f64();
    c.area_uv = in.f64();
    c.x = int(in.i64()), c.y = int(in.i64()), c.w = int(in.i64()), c.h = int(in.i64());
    c.angle = in.f64();
    c.relaxed = in.u32() != 0;
  }
  a->image = read_image_binary(in);
  a->texels_per_unit = in.f64();
  a->padding = int(in.i64());
  a->image_format = in.str();
  a->min_cos = in.f64();
  a->relax = in.u32() != 0;
  if (a->corner_uvs.size() != 3 * a->faces.size() || a->face_chart.size() != a->faces.size())
    throw IoError("atlas cache entry: array sizes do not match");
  return a;
}

Image chart_overlay(const Atlas& a) {
  Image img;
  img.width = a.image.width;
  img.height = a.image.height;
  img.channels = 4;
  img.pixels.assign(std::size_t(img.width) * img.height * 4, 0.0f);
  MeshArrays m = MeshArrays::from(a.points, a.faces);
  const float line[4] = {1.0f, 0.0f, 1.0f, 1.0f};
  for (std::size_t f = 0; f < a.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = m.adjacent[f][k];
      if (g >= 0 && a.face_chart[g] == a.face_chart[f]) continue;
      draw_line(img, a.to_pixel(a.corner_uvs[3 * f + k]), a.to_pixel(a.corner_uvs[3 * f + (k + 1) % 3]), line);
    }
  return img;
}

void export_atlas_obj(const Atlas& a, const std::filesystem::path& obj, const Image* image,
                      const std::string& image_name) {
  namespace fs = std::filesystem;
  const std::string stem = obj.stem().string();
  const fs::path dir = obj.has_parent_path() ? obj.parent_path() : fs::path(".");
  std::string tex = image_name.empty() ? stem + "." + a.image_format : image_name;
  const fs::path mtl = dir / (stem + ".mtl");
  save_image(image ? *image : a.image, (dir / tex).string());
  save_image(chart_overlay(a), (dir / (stem + "_charts.png")).string());
  {
    std::ofstream out(mtl);
    if (!out) throw IoError(mtl.string() + ": cannot write");
    out << "# Patina texture atlas\nnewmtl atlas\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " << tex << "\n";
    if (!out) throw IoError(mtl.string() + ": write failed");
  }
  std::ofstream out(obj);
  if (!out) throw IoError(obj.string() + ": cannot write");
  out.precision(17);
  out << "# Patina texture atlas: " << a.charts.size() << " charts, " << a.texels_per_unit
      << " texels per unit\nmtllib " << stem << ".mtl\n";
  for (const auto& p : a.points) out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  // one vt per (vertex, chart): corners of a chart at one vertex share their uv
  std::map<std::pair<int, int>, int> vt;
  std::vector<int> corner_vt(a.corner_uvs.size());
  out.precision(9);
  for (std::size_t f = 0; f < a.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto key = std::make_pair(a.faces[f][k], a.face_chart[f]);
      auto it = vt.find(key);
      if (it == vt.end()) {
        it = vt.emplace(key, int(vt.size()) + 1).first;
        const Vec2& uv = a.corner_uvs[3 * f + k];
        out << "vt " << uv[0] << ' ' << uv[1] << '\n';
      }
      corner_vt[3 * f + k] = it->second;
    }
  out << "usemtl atlas\n";
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    out << 'f';
    for (int k = 0; k < 3; ++k) out << ' ' << a.faces[f][k] + 1 << '/' << corner_vt[3 * f + k];
    out << '\n';
  }
  if (!out) throw IoError(obj.string() + ": write failed");
}

const ParamBinding<AtlasParams>& atlas_params() {
  using P = AtlasParams;
  static const auto b = ParamBinding<P>("atlas")
      .integer("width", &P::width, 16, 16384, "image width, texels")
      .integer("height", &P::height, 16, 16384, "image height, texels")
      .real("texels_per_unit", &P::texels_per_unit, 0, std::nullopt,
            "common scale, texels per model unit; 0 = largest that fits")
      .integer("padding", &P::padding, 0, 64, "gutter texels around each chart")
      .real("min_cos", &P::min_cos, 0.01, 0.99, "(R1) faces with n.h below it split off")
      .choice("relax", &P::relax, {{ChartRelax::None, "none"}, {ChartRelax::Lscm, "lscm"}},
              "relax charts (kept only where injective)")
      .choice("source", &P::source,
              {{AtlasSource::Auto, "auto"},
               {AtlasSource::Texture, "texture"},
               {AtlasSource::VertexColors, "vertex-colors"},
               {AtlasSource::None, "none"}},
              "what to bake: auto = texture, else vertex colors, else grey")
      .choice("wrap", &P::wrap, {{UvWrap::Clamp, "clamp"}, {UvWrap::Repeat, "repeat"}}, "input UVs outside [0, 1]")
      .choice("image_format", &P::image_format,
              {{std::string("png"), "png"}, {std::string("tif"), "tif"}, {std::string("exr"), "exr"}},
              "exported image format")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_atlas_spec() {
  NodeSpec s;
  s.type = "atlas";
  s.version = 1;
  s.doc = "texture atlas: P_N regions flattened along h, packed at one scale, appearance baked";
  s.inputs = {{"mesh", "TriMesh", "the surface (texture + UVs or vertex colors are baked)"},
              {"partition", "Partition", "charts: its regions (normally P_N)"}};
  s.outputs = {{"atlas", "Atlas", "UVs, charts and the baked image"}};
  s.params = atlas_params().specs();
  s.bound_params = atlas_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context&) {
    const auto p = atlas_params().read(ps);
    auto atlas = std::make_shared<Atlas>(make_atlas(in.get<TriMesh>("mesh"), in.get<Partition>("partition"), p));
    NodeOutputs out;
    out["atlas"] = atlas;
    return out;
  };
  return s;
}

}  // namespace patina
