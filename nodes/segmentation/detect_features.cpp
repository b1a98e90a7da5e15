#include "nodes/segmentation/detect_features.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "framework/errors.h"
#include "nodes/geometry/constraints.h"

namespace patina {

Constraints detect_features(const TriMesh& tm, const Constraints* extra, const DetectFeaturesParams& p) {
  const OMesh& m = tm.mesh;
  if (m.n_faces() == 0) throw InvalidInput("detect-features: the mesh has no faces");
  if (!(p.angle_deg >= 0 && p.angle_deg <= 180))
    throw InvalidInput("detect-features: angle_deg must be in [0, 180], got " + std::to_string(p.angle_deg));
  Constraints c;
  if (extra) {
    for (const auto& e : extra->edges) {
      if (e.v0 < 0 || e.v1 < 0 || e.v0 >= int(m.n_vertices()) || e.v1 >= int(m.n_vertices()) ||
          !m.find_halfedge(OMesh::VertexHandle(e.v0), OMesh::VertexHandle(e.v1)).is_valid())
        throw InvalidInput("detect-features: extra constraint (" + std::to_string(e.v0) + ", " +
                           std::to_string(e.v1) + ") is not an edge of the mesh");
      c.edges.push_back(e);
    }
  }
  const double cosmax = std::cos(p.angle_deg * M_PI / 180.0);
  for (auto e : m.edges()) {
    const auto h = m.halfedge_handle(e, 0);
    const int a = m.from_vertex_handle(h).idx(), b = m.to_vertex_handle(h).idx();
    if (m.is_boundary(e)) {
      if (p.include_boundary) c.edges.push_back({a, b, Constraints::Tag::Boundary});
      continue;
    }
    const Vec3 n0 = m.calc_face_normal(m.face_handle(h));
    const Vec3 n1 = m.calc_face_normal(m.opposite_face_handle(h));
    if (OpenMesh::dot(n0, n1) < cosmax) c.edges.push_back({a, b, Constraints::Tag::Feature});
  }
  finalize_constraints(c, m);
  return c;
}

}  // namespace patina
