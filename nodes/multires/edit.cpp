#include "nodes/multires/edit.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include "framework/errors.h"
#include "framework/node.h"
#include "nodes/multires/analysis.h"
#include "nodes/multires/resample.h"

namespace patina {

double edit_falloff(double r, double radius) {
  if (!(radius > 0) || r >= radius) return 0.0;
  const double x = 1.0 - (r / radius) * (r / radius);
  return x * x * x;
}

EditTransform edit_transform(const EditParams& p) {
  EditTransform t;
  t.translate = p.displacement;
  t.normal_offset = p.normal_offset;
  t.rotate_axis = p.rotate_axis;
  t.rotate_deg = p.rotate_deg;
  t.scale = p.scale;
  return t;
}

namespace {

EditResult edit_variational(const MultiresSurface& s, const EditParams& p) {
  if (p.use_sphere)
    throw InvalidInput("edit: 'center' and 'radius' select points in mode: falloff; in mode: variational list the "
                       "handles in 'vertices' and the region in 'roi_rings' or 'roi'");
  const int nl = int(s.levels.size());
  const auto& lv = s.levels[p.level];
  RoiSpec spec;
  spec.rings = p.roi_rings;
  spec.vertices = p.roi;
  spec.fixed = p.fixed;
  const VariationalRegion region(lv, p.level, p.vertices, spec);
  const SupportSynthesis syn(s);
  EditResult r;
  level_trimesh(s, nl - 1, r.before);
  r.surface = s;
  apply_variational(syn, region, syn.support(p.level, region.roi()), s, p.level, edit_transform(p), r.surface);
  level_trimesh(r.surface, nl - 1, r.after);
  return r;
}

}  // namespace

EditResult edit_surface(const MultiresSurface& s, const EditParams& p) {
  const int nl = int(s.levels.size());
  if (nl == 0) throw InvalidInput("edit: the surface has no levels");
  if (p.level < 0 || p.level >= nl)
    throw InvalidInput("edit: level must be in [0, " + std::to_string(nl - 1) + "], got " + std::to_string(p.level));
  std::unique_ptr<tbb::global_control> gc;
  if (p.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);
  if (p.mode == EditMode::Variational) return edit_variational(s, p);
  if (!p.roi.empty() || !p.fixed.empty() || p.rotate_deg != 0 || p.scale != 1)
    throw InvalidInput("edit: 'roi', 'fixed', 'rotate_deg' and 'scale' apply to mode: variational (set mode: "
                       "variational, or leave them out)");
  const auto& lv = s.levels[p.level];
  const int n = int(lv.points.size());
  std::vector<double> w(n, 0.0);
  for (int v : p.vertices) {
    if (v < 0 || v >= n)
      throw InvalidInput("edit: vertex id " + std::to_string(v) + " is not a control point of level " +
                         std::to_string(p.level) + " (ids are in [0, " + std::to_string(n) + "))");
    w[v] = 1.0;
  }
  if (p.use_sphere) {
    if (!(p.radius > 0) || !std::isfinite(p.radius))
      throw InvalidInput("edit: the sphere radius must be > 0, got " + std::to_string(p.radius));
    for (int v = 0; v < n; ++v) w[v] = std::max(w[v], edit_falloff((lv.points[v] - p.center).norm(), p.radius));
  }
  const CatmarkHierarchy h = hierarchy_of(s);
  EditResult r;
  level_trimesh(s, nl - 1, r.before);
  r.surface = s;
  auto& pts = r.surface.levels[p.level].points;
  const std::vector<Vec3> normals = p.normal_offset != 0 ? level_vertex_normals(lv) : std::vector<Vec3>();
  for (int v = 0; v < n; ++v) {
    if (w[v] == 0) continue;
    Vec3 d = p.displacement;
    if (p.normal_offset != 0) d += normals[v] * p.normal_offset;
    pts[v] += d * w[v];
  }
  if (p.level > 0) {
    // keep P_l = S(P_(l-1)) + F d_l: re-express the moved points' details
    const auto& coarse = r.surface.levels[p.level - 1].points;
    const auto smooth = h.subdivide(p.level - 1, coarse);
    const auto fr = h.frames(p.level - 1, coarse);
    for (int v = 0; v < n; ++v)
      if (w[v] != 0) r.surface.details[p.level][v] = fr[v].to_local(pts[v] - smooth[v]);
  }
  synthesize(h, r.surface, p.level);
  level_trimesh(r.surface, nl - 1, r.after);
  return r;
}

}  // namespace patina

namespace patina {

namespace {

Vec3 vec3_param(const nlohmann::json& j, const char* name) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw InvalidInput(std::string("edit: parameter '") + name + "' must be a list of 3 numbers, got " + j.dump());
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

std::vector<int> ids_param(const nlohmann::json& vs, const char* name) {
  if (!vs.is_array())
    throw InvalidInput(std::string("edit: parameter '") + name + "' must be a list of ids, got " + vs.dump());
  std::vector<int> out;
  for (const auto& v : vs) {
    if (!v.is_number_integer())
      throw InvalidInput(std::string("edit: parameter '") + name + "' must hold integers, got " + v.dump());
    out.push_back(v.get<int>());
  }
  return out;
}

}  // namespace

EditParams edit_params_from(const EditNodeParams& np) {
  EditParams p = np;
  p.vertices = ids_param(np.vertex_ids, "vertices");
  p.roi = ids_param(np.roi_ids, "roi");
  p.fixed = ids_param(np.fixed_ids, "fixed");
  p.rotate_axis = vec3_param(np.rotate_axis_xyz, "rotate_axis");
  p.displacement = vec3_param(np.displacement_xyz, "displacement");
  if (!np.center_xyz.is_null()) {
    p.use_sphere = true;
    p.center = vec3_param(np.center_xyz, "center");
  }
  return p;
}

EditNodeParams edit_node_params(const EditParams& p) {
  EditNodeParams np;
  static_cast<EditParams&>(np) = p;
  auto xyz = [](const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); };
  np.vertex_ids = p.vertices;
  np.roi_ids = p.roi;
  np.fixed_ids = p.fixed;
  np.displacement_xyz = xyz(p.displacement);
  np.rotate_axis_xyz = xyz(p.rotate_axis);
  if (p.use_sphere) np.center_xyz = xyz(p.center);
  return np;
}

const ParamBinding<EditNodeParams>& edit_params() {
  using P = EditNodeParams;
  // built in a named binding: destroying a temporary one of this struct (it holds vectors) trips
  // GCC 12's -Wmaybe-uninitialized
  static const ParamBinding<P> b = [] {
    ParamBinding<P> x("edit");
    x.choice<EditMode>("mode", &P::mode, {{EditMode::Falloff, "falloff"}, {EditMode::Variational, "variational"}},
             "falloff: the chosen points move, weighted; variational: they are handles, the ROI follows "
             "by thin-plate energy")
          .integer<int>("level", &P::level, 0, 9, "level whose control points move (0 = M_H0)")
          .json("vertices", &P::vertex_ids,
                "list of control point ids of `level`: moved fully (falloff), the handles (variational)")
          .json("displacement", &P::displacement_xyz, "[dx, dy, dz] in world units")
          .real("normal_offset", &P::normal_offset, std::nullopt, std::nullopt,
                "offset along each point's normal (falloff) or the handles' average normal (variational), world units")
          .integer<int>("roi_rings", &P::roi_rings, 0, 1000,
                        "variational: the ROI is the handles and the points within this many edges of them")
          .json("roi", &P::roi_ids, "variational: explicit ROI ids (replaces roi_rings when not empty)")
          .json("fixed", &P::fixed_ids, "variational: ids that never move (a handle among them is refused)")
          .json("rotate_axis", &P::rotate_axis_xyz, "variational: [x, y, z] axis of rotate_deg")
          .real("rotate_deg", &P::rotate_deg, -360, 360,
                "variational: rotation of the handles about their centroid, degrees")
          .real("scale", &P::scale, 1e-6, 1e6, "variational: scale of the handles about their centroid")
          .json("center", &P::center_xyz,
                "[x, y, z]: also move every point within `radius` (world units), weight (1 - (r/R)^2)^3; null = no sphere")
          .real("radius", &P::radius, 0, std::nullopt, "sphere radius in world units (with center)")
          .integer<int>("threads", &P::threads, 0, 256, "0 = all cores; does not change results")
          .no_effect();
    return x;
  }();
  return b;
}

NodeSpec make_edit_spec() {
  NodeSpec s;
  s.type = "edit";
  s.version = 2;
  s.doc = "shape edit: displace control points of one level (by id or in a sphere with smooth falloff, or as "
          "handles of a thin-plate deformation of a region), rebuild the finer levels from the stored details";
  s.inputs = {{"surface", "MultiresSurface", "the multiresolution surface to edit"}};
  s.outputs = {{"surface", "MultiresSurface", "the edited hierarchy"},
               {"before", "TriMesh", "finest level before the edit"},
               {"after", "TriMesh", "finest level after the edit"}};
  s.params = edit_params().specs();
  s.bound_params = edit_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const EditParams p = edit_params_from(edit_params().read(ps));
    // kept whole: the meshes point into it (moving a TriMesh out would copy its OpenMesh mesh)
    auto held = std::make_shared<EditResult>(edit_surface(in.get<MultiresSurface>("surface"), p));
    auto& r = *held;
    double moved = 0;
    for (std::size_t v = 0; v < r.before.num_vertices(); ++v)
      moved = std::max(moved, (r.before.point(int(v)) - r.after.point(int(v))).norm());
    ctx.log("largest finest-level displacement " + std::to_string(moved));
    return {{"surface", std::make_shared<MultiresSurface>(std::move(r.surface))},
            {"before", std::shared_ptr<const TriMesh>(held, &held->before)},
            {"after", std::shared_ptr<const TriMesh>(held, &held->after)}};
  };
  return s;
}

}  // namespace patina
