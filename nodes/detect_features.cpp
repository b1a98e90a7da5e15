#include "nodes/detect_features.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "framework/errors.h"

namespace patina {

void finalize_constraints(Constraints& c, const OMesh& mesh) {
  for (auto& e : c.edges)
    if (e.v0 > e.v1) std::swap(e.v0, e.v1);
  std::stable_sort(c.edges.begin(), c.edges.end(),
                   [](const auto& a, const auto& b) { return std::tie(a.v0, a.v1) < std::tie(b.v0, b.v1); });
  c.edges.erase(std::unique(c.edges.begin(), c.edges.end(),
                            [](const auto& a, const auto& b) { return a.v0 == b.v0 && a.v1 == b.v1; }),
                c.edges.end());
  // vertex -> incident constraint edges (CSR over the vertex ids present)
  int maxv = -1;
  for (const auto& e : c.edges) maxv = std::max(maxv, e.v1);
  std::vector<int> off(maxv + 2, 0), inc(2 * c.edges.size());
  for (const auto& e : c.edges) ++off[e.v0 + 1], ++off[e.v1 + 1];
  for (int v = 0; v <= maxv; ++v) off[v + 1] += off[v];
  {
    std::vector<int> pos(off.begin(), off.end() - 1);
    for (int i = 0; i < int(c.edges.size()); ++i) {
      inc[pos[c.edges[i].v0]++] = i;
      inc[pos[c.edges[i].v1]++] = i;
    }
  }
  auto degree = [&](int v) { return off[v + 1] - off[v]; };
  std::vector<char> used(c.edges.size(), 0);
  c.curves.clear();
  auto walk = [&](int start_v, int start_e) {
    std::vector<int> curve = {start_v};
    int v = start_v, e = start_e;
    while (e >= 0 && !used[e]) {
      used[e] = 1;
      v = c.edges[e].v0 == v ? c.edges[e].v1 : c.edges[e].v0;
      curve.push_back(v);
      e = -1;
      if (degree(v) == 2)
        for (int k = off[v]; k < off[v + 1]; ++k)
          if (!used[inc[k]]) e = inc[k];
    }
    c.curves.push_back(std::move(curve));
  };
  // open curves start at vertices of degree != 2; what is left are closed loops
  for (int v = 0; v <= maxv; ++v)
    if (degree(v) != 2)
      for (int k = off[v]; k < off[v + 1]; ++k)
        if (!used[inc[k]]) walk(v, inc[k]);
  for (int i = 0; i < int(c.edges.size()); ++i)
    if (!used[i]) walk(c.edges[i].v0, i);
  c.curve_points.clear();
  for (const auto& cu : c.curves) {
    std::vector<Vec3> pts;
    for (int v : cu) pts.push_back(mesh.point(OMesh::VertexHandle(v)));
    c.curve_points.push_back(std::move(pts));
  }
}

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
