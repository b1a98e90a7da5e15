#include "nodes/segmentation/detect_features.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "framework/errors.h"
#include "framework/node.h"
#include "nodes/geometry/constraints.h"

namespace patina {

Constraints detect_features(const TriMesh& tm, const Constraints* extra, const DetectFeaturesParams& p) {
  const OMesh& m = tm.mesh;
  if (m.n_faces() == 0) throw InvalidInput("detect-features: the mesh has no faces");
  detect_features_params().check(p);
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

const ParamBinding<DetectFeaturesParams>& detect_features_params() {
  using P = DetectFeaturesParams;
  static const auto b = ParamBinding<P>("detect-features")
      .real("angle_deg", &P::angle_deg, 0, 180, "deg; an edge is a feature when its face normals differ by more")
      .boolean("include_boundary", &P::include_boundary, "add the mesh boundary edges");
  return b;
}

NodeSpec make_detect_features_spec() {
  NodeSpec s;
  s.type = "detect-features";
  s.doc = "feature edges by dihedral angle plus mesh boundaries, merged with optional extra curves";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}, {"extra", "Constraints", "curves to add (load-constraints)", true}};
  s.outputs = {{"constraints", "Constraints", "tagged constraint edges and their curves"}};
  s.params = detect_features_params().specs();
  s.bound_params = detect_features_params().echo();
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    const auto p = detect_features_params().read(ps);
    return NodeOutputs{{"constraints", share_value(detect_features(i.get<TriMesh>("mesh"), i.get_opt<Constraints>("extra"), p))}};
  };
  return s;
}

}  // namespace patina
