#include "nodes/paint/apply_atlas.h"

#include <algorithm>
#include <cmath>

#include "framework/errors.h"
#include "nodes/paint/bake.h"
#include "nodes/io/image_io.h"

namespace patina {

TriMesh atlas_mesh(const Atlas& a, const Image& image) {
  TriMesh t;
  std::vector<OMesh::VertexHandle> vh;
  vh.reserve(a.points.size());
  for (const auto& p : a.points) vh.push_back(t.mesh.add_vertex(p));
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    auto fh = t.mesh.add_face(vh[a.faces[f][0]], vh[a.faces[f][1]], vh[a.faces[f][2]]);
    if (!fh.is_valid())
      throw InvalidInput("apply-atlas: face " + std::to_string(f) + " of the atlas mesh is not manifold");
  }
  t.mesh.update_face_normals();
  t.corner_uvs = a.corner_uvs;
  t.texture = image;
  t.texture_name = "restored." + a.image_format;
  t.source_name = "apply-atlas";
  // vertex colors: mean of the samples at the vertex's corners
  std::vector<Vec3> sum(a.points.size(), Vec3(0, 0, 0));
  std::vector<int> count(a.points.size(), 0);
  for (std::size_t f = 0; f < a.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      float c[4] = {0, 0, 0, 0};
      const Vec2& uv = a.corner_uvs[3 * f + k];
      sample_bilinear(image, uv[0], uv[1], UvWrap::Clamp, c);
      sum[a.faces[f][k]] += Vec3(c[0], c[1], c[2]);
      count[a.faces[f][k]] += 1;
    }
  t.vertex_colors.resize(a.points.size());
  for (std::size_t v = 0; v < sum.size(); ++v)
    t.vertex_colors[v] = count[v] ? sum[v] / count[v] : Vec3(0, 0, 0);
  return t;
}

ApplyAtlasResult apply_atlas(const Atlas& a, const Image& edited_in, const ApplyAtlasParams& p) {
  if (edited_in.width != a.image.width || edited_in.height != a.image.height)
    throw InvalidInput("apply-atlas: edited image is " + std::to_string(edited_in.width) + "x" +
                       std::to_string(edited_in.height) + " but the atlas is " + std::to_string(a.image.width) +
                       "x" + std::to_string(a.image.height) + "; edit the exported atlas image without resizing it");
  apply_atlas_params().check(p);
  // keep RGB only (alpha of a paint program's layer export is ignored)
  Image edited;
  edited.width = edited_in.width;
  edited.height = edited_in.height;
  edited.channels = 3;
  edited.pixels.resize(std::size_t(edited.width) * edited.height * 3);
  for (int y = 0; y < edited.height; ++y)
    for (int x = 0; x < edited.width; ++x)
      for (int c = 0; c < 3; ++c)
        edited.at(x, y, c) = edited_in.at(x, y, std::min(c, edited_in.channels - 1));

  const int w = a.image.width, h = a.image.height;
  const std::vector<int> owner = texel_faces(a);
  std::vector<double> px_area(a.faces.size(), 0.0), area3d(a.faces.size(), 0.0);
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    Vec2 q[3];
    for (int k = 0; k < 3; ++k) q[k] = a.to_pixel(a.corner_uvs[3 * f + k]);
    px_area[f] = 0.5 * std::abs((q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]));
    const auto& t = a.faces[f];
    area3d[f] = 0.5 * OpenMesh::cross(a.points[t[1]] - a.points[t[0]], a.points[t[2]] - a.points[t[0]]).norm();
  }
  struct ChartChange {
    long long texels = 0;
    double area_surface = 0, max_delta = 0, sum_delta = 0;
  };
  std::vector<ChartChange> per(a.charts.size());
  long long gutter = 0;
  const int nc = std::min(a.image.channels, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double d = 0;
      for (int c = 0; c < nc; ++c) d = std::max(d, double(std::abs(edited.at(x, y, c) - a.image.at(x, y, c))));
      if (d <= p.threshold) continue;
      const int f = owner[std::size_t(y) * w + x];
      if (f < 0) {
        ++gutter;
        continue;
      }
      ChartChange& cc = per[a.face_chart[f]];
      cc.texels += 1;
      cc.area_surface += px_area[f] > 0 ? area3d[f] / px_area[f] : 0.0;
      cc.max_delta = std::max(cc.max_delta, d);
      cc.sum_delta += d;
    }
  ApplyAtlasResult r;
  r.atlas = a;
  r.atlas.image = edited;
  r.mesh = atlas_mesh(a, edited);
  nlohmann::json charts = nlohmann::json::array(), ids = nlohmann::json::array();
  long long total = 0;
  double total_surface = 0;
  const double s2 = a.texels_per_unit * a.texels_per_unit;
  for (std::size_t c = 0; c < per.size(); ++c) {
    if (per[c].texels == 0) continue;
    ids.push_back(c);
    total += per[c].texels;
    total_surface += per[c].area_surface;
    charts.push_back({{"chart", c},
                      {"region", a.charts[c].region},
                      {"texels", per[c].texels},
                      {"area_uv", per[c].texels / s2},
                      {"area_surface", per[c].area_surface},
                      {"fraction_of_chart", per[c].area_surface / std::max(a.charts[c].area_3d, 1e-300)},
                      {"max_delta", per[c].max_delta},
                      {"mean_delta", per[c].sum_delta / per[c].texels}});
  }
  r.changes = {{"charts_changed", ids.size()},
               {"changed_charts", ids},
               {"texels_changed", total},
               {"changed_area_uv", total / s2},
               {"changed_area_surface", total_surface},
               {"gutter_texels_changed", gutter},
               {"threshold", p.threshold},
               {"charts", charts}};
  return r;
}

const ParamBinding<ApplyAtlasParams>& apply_atlas_params() {
  using P = ApplyAtlasParams;
  static const auto b = ParamBinding<P>("apply-atlas")
      .real("threshold", &P::threshold, 0, 1, "per-channel change that counts as edited")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_apply_atlas_spec() {
  NodeSpec s;
  s.type = "apply-atlas";
  s.version = 1;
  s.doc = "puts an edited atlas image back on the model: textured mesh, vertex colors, changed charts";
  s.inputs = {{"atlas", "Atlas", "the atlas the image was exported from"},
              {"image", "File", "the edited image (any format OpenImageIO reads, same size)"}};
  s.outputs = {{"mesh", "TriMesh", "restored model: atlas UVs, edited texture, vertex colors"},
               {"atlas", "Atlas", "the atlas with the edited image (export .obj for OBJ+MTL+image)"},
               {"changes", "Metrics", "which charts changed and by how much"}};
  s.params = apply_atlas_params().specs();
  s.bound_params = apply_atlas_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context&) {
    const auto p = apply_atlas_params().read(ps);
    const auto& file = in.get<FileValue>("image");
    Image img = load_image(file.path.string());
    ApplyAtlasResult r = apply_atlas(in.get<Atlas>("atlas"), img, p);
    auto changes = std::make_shared<Metrics>();
    changes->data = std::move(r.changes);
    NodeOutputs out;
    out["mesh"] = std::make_shared<TriMesh>(std::move(r.mesh));
    out["atlas"] = std::make_shared<Atlas>(std::move(r.atlas));
    out["changes"] = changes;
    return out;
  };
  return s;
}

}  // namespace patina
