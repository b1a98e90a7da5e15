#include "nodes/geometry/constraints.h"

#include <algorithm>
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

}  // namespace patina
