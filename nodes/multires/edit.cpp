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

namespace {

// area-weighted vertex normals of a quad level
std::vector<Vec3> vertex_normals(const MultiresSurface::Level& lv) {
  std::vector<Vec3> n(lv.points.size(), Vec3(0, 0, 0));
  for (const auto& q : lv.faces) {
    const Vec3 fn = OpenMesh::cross(lv.points[q[2]] - lv.points[q[0]], lv.points[q[3]] - lv.points[q[1]]);
    for (int v : q) n[v] += fn;
  }
  for (auto& x : n) {
    const double l = x.norm();
    if (l > 0) x /= l;
  }
  return n;
}

}  // namespace

EditResult edit_surface(const MultiresSurface& s, const EditParams& p) {
  const int nl = int(s.levels.size());
  if (nl == 0) throw InvalidInput("edit: the surface has no levels");
  if (p.level < 0 || p.level >= nl)
    throw InvalidInput("edit: level must be in [0, " + std::to_string(nl - 1) + "], got " + std::to_string(p.level));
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
  std::unique_ptr<tbb::global_control> gc;
  if (p.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);

  const CatmarkHierarchy h = hierarchy_of(s);
  EditResult r;
  level_trimesh(s, nl - 1, r.before);
  r.surface = s;
  auto& pts = r.surface.levels[p.level].points;
  const std::vector<Vec3> normals = p.normal_offset != 0 ? vertex_normals(lv) : std::vector<Vec3>();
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

}  // namespace

EditParams edit_params_from(const EditNodeParams& np) {
  EditParams p = np;
  const auto& vs = np.vertex_ids;
  if (!vs.is_array()) throw InvalidInput("edit: parameter 'vertices' must be a list of ids, got " + vs.dump());
  for (const auto& v : vs) {
    if (!v.is_number_integer()) throw InvalidInput("edit: parameter 'vertices' must hold integers, got " + v.dump());
    p.vertices.push_back(v.get<int>());
  }
  p.displacement = vec3_param(np.displacement_xyz, "displacement");
  if (!np.center_xyz.is_null()) {
    p.use_sphere = true;
    p.center = vec3_param(np.center_xyz, "center");
  }
  return p;
}

const ParamBinding<EditNodeParams>& edit_params() {
  using P = EditNodeParams;
  // built in a named binding: destroying a temporary one of this struct (it holds vectors) trips
  // GCC 12's -Wmaybe-uninitialized
  static const ParamBinding<P> b = [] {
    ParamBinding<P> x("edit");
    x.integer<int>("level", &P::level, 0, 9, "level whose control points move (0 = M_H0)")
          .json("vertices", &P::vertex_ids, "list of control point ids of `level` moved fully")
          .json("displacement", &P::displacement_xyz, "[dx, dy, dz] in world units")
          .real("normal_offset", &P::normal_offset, std::nullopt, std::nullopt,
                "offset along each point's normal, world units")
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
  s.version = 1;
  s.doc = "shape edit: displace control points of one level (by id or in a sphere with smooth falloff), "
          "rebuild the finer levels from the stored details";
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
