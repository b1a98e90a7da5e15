// resample: moving finest vertices onto input creases and onto bent coarse edge chains
// (declarations and their descriptions: resample_internal.h).
#include "nodes/multires/resample_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <tbb/parallel_for.h>

#include "nodes/metrics/hausdorff.h"

namespace patina::resample_detail {

namespace {

// How far quad q's triangles leave the input: the largest distance to the input surface
// (exact closest-point distances) of their centroids and the midpoints of the quad's sides and
// diagonal; stops at the first one above `bound`. `hint`: an input triangle near the quad (-1:
// none); the result does not depend on it. The crease snapping's measure.
double surface_deviation(const std::array<int, 4>& q, const std::vector<Vec3>& pos, const ClosestPointIndex& cpi,
                         int hint, double bound) {
  const auto tris = split_quad(q, pos);
  // the centroids of both triangles, the midpoints of the quad's sides and of its diagonal
  std::array<Vec3, 7> at;
  for (int t = 0; t < 2; ++t) at[t] = (pos[tris[t][0]] + pos[tris[t][1]] + pos[tris[t][2]]) / 3.0;
  for (int j = 0; j < 4; ++j) at[2 + j] = (pos[q[j]] + pos[q[(j + 1) % 4]]) * 0.5;
  const auto& t1 = tris[1];
  const int d = tris[0][std::find(t1.begin(), t1.end(), tris[0][0]) != t1.end() ? 0 : 1];  // shares the diagonal with
  at[6] = (pos[d] + pos[tris[0][2]]) * 0.5;                                                   // tris[0][2]
  double m = 0;
  for (const Vec3& x : at) {
    int closest = -1;
    m = std::max(m, cpi.distance_hinted(x, hint, &closest));
    if (m > bound) break;
    hint = closest;
  }
  return m;
}

// The chart's interior edges bent by at least min_cos (cosine between the input normals `fn`
// of their two triangles), most bent first.
std::vector<std::pair<double, EdgeKey>> bent_chart_edges(const RegionChart& ch, const std::vector<Vec3>& fn,
                                                         double min_cos) {
  std::vector<std::pair<EdgeKey, int>> half;  // chart edge, triangle
  half.reserve(3 * ch.tris.size());
  for (int t = 0; t < int(ch.tris.size()); ++t)
    for (int j = 0; j < 3; ++j) half.emplace_back(key(ch.tris[t][j], ch.tris[t][(j + 1) % 3]), t);
  std::sort(half.begin(), half.end());
  std::vector<std::pair<double, EdgeKey>> bent;
  for (std::size_t i = 0; i + 1 < half.size(); ++i) {
    if (half[i].first != half[i + 1].first) continue;
    const int f0 = ch.faces[half[i].second], f1 = ch.faces[half[i + 1].second];
    ++i;
    if (f0 == f1) continue;
    const double cs = OpenMesh::dot(fn[f0], fn[f1]);
    if (cs <= min_cos) bent.emplace_back(cs, half[i].first);
  }
  std::sort(bent.begin(), bent.end());
  return bent;
}

// The chart's finest edges (quad, corner j, corner j + 1), once each, in order of first
// appearance over the chart's quads `quads` (face order, corner order).
std::vector<std::array<int, 3>> chart_finest_edges(const std::vector<std::array<int, 4>>& faces,
                                                   const std::vector<int>& quads) {
  std::vector<std::array<int, 3>> fe;
  std::vector<std::pair<EdgeKey, int>> all;
  all.reserve(4 * quads.size());
  for (int f : quads)
    for (int j = 0; j < 4; ++j) all.emplace_back(key(faces[f][j], faces[f][(j + 1) % 4]), int(all.size()));
  std::sort(all.begin(), all.end());
  std::vector<int> first;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (i == 0 || all[i].first != all[i - 1].first) first.push_back(all[i].second);
  std::sort(first.begin(), first.end());
  for (int o : first) {
    const int f = quads[o / 4], j = o % 4;
    fe.push_back({f, j, (j + 1) % 4});
  }
  return fe;
}

}  // namespace

int snap_to_creases(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                    const std::vector<std::unique_ptr<ChartLocator>>& locators,
                    const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                    const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                    const VertexQuads& vq, const InputNormals& normal_at, const ClosestPointIndex& cpi, double min_deg,
                    std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size());
  const double min_cos = std::cos(min_deg * M_PI / 180.0);
  auto uv_at = [&](int f, int j, int moved, const Vec2& to) {
    const int v = faces[f][j];
    return v == moved ? to : on_border[v] ? corner_uv[f][j] : vuv[v];
  };
  auto convex_after = [&](int v, const Vec2& to) {
    for (int k = vq.start[v]; k < vq.start[v + 1]; ++k) {
      const int f = vq.inc[k] / 4;
      std::array<Vec2, 4> before, after;
      for (int j = 0; j < 4; ++j) before[j] = uv_at(f, j, -1, to), after[j] = uv_at(f, j, v, to);
      if (!strictly_convex(after, area2(before))) return false;
    }
    return true;
  };
  std::vector<Vec3> fn(mesh.num_faces());
  for (int f = 0; f < int(mesh.num_faces()); ++f) {
    const auto fv = mesh.face_vertices(f);
    const Vec3 n = OpenMesh::cross(mesh.point(fv[1]) - mesh.point(fv[0]), mesh.point(fv[2]) - mesh.point(fv[0]));
    fn[f] = n.norm() > 0 ? Vec3(n.normalized()) : n;
  }
  std::vector<std::vector<int>> quads_of(charts.size());
  for (int f = 0; f < int(faces.size()); ++f) quads_of[face_chart[f]].push_back(f);
  std::vector<Vec3> nrm(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 4096), [&](const auto& r) {
    for (int v = r.begin(); v < r.end(); ++v) nrm[v] = normal_at(where[v]);
  });
  std::vector<char> taken(nv, 0);  // each vertex belongs to one chart: disjoint writes
  // worst fold score / largest deviation over the quads of v
  auto quads_fold = [&](int v) {
    double m = 1;
    for (int k = vq.start[v]; k < vq.start[v + 1]; ++k) m = std::min(m, fold_score(faces[vq.inc[k] / 4], pos, nrm));
    return m;
  };
  // each quad's surface deviation, computed when first needed and kept while its corners stay
  // (a free vertex's quads all lie in its chart: disjoint writes)
  std::vector<double> qdev(faces.size(), -1.0);
  auto quads_deviation = [&](int v, const RegionChart& ch, bool cached, double* out, double bound) {
    double m = 0;
    const int hint = where[v].tri >= 0 ? ch.faces[where[v].tri] : -1;
    for (int k = vq.start[v], i = 0; k < vq.start[v + 1] && m <= bound; ++k, ++i) {
      const int f = vq.inc[k] / 4;
      const double d = cached && qdev[f] >= 0 ? qdev[f] : surface_deviation(faces[f], pos, cpi, hint, bound);
      if (cached) qdev[f] = d;
      if (out) out[i] = d;
      m = std::max(m, d);
    }
    return m;
  };
  std::vector<int> moved(charts.size(), 0);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    const RegionChart& ch = charts[c];
    std::vector<double> after;
    // the chart's bent interior edges, most bent first
    const std::vector<std::pair<double, EdgeKey>> bent = bent_chart_edges(ch, fn, min_cos);
    if (bent.empty()) return;
    // the chart's finest edges, once each, and a grid over their chart boxes
    const std::vector<std::array<int, 3>> fe = chart_finest_edges(faces, quads_of[c]);
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : ch.uv) lo.minimize(q), hi.maximize(q);
    const int g = std::clamp(int(std::sqrt(double(fe.size()) / 4.0)) + 1, 1, 1024);
    const double cell = std::max(std::max(hi[0] - lo[0], hi[1] - lo[1]) / g, 1e-12) * (1 + 1e-9);
    auto cell_range = [&](Vec2 a, Vec2 b, int& x0, int& x1, int& y0, int& y1) {
      Vec2 mn = a, mx = a;
      mn.minimize(b), mx.maximize(b);
      x0 = std::clamp(int((mn[0] - lo[0]) / cell), 0, g - 1), x1 = std::clamp(int((mx[0] - lo[0]) / cell), 0, g - 1);
      y0 = std::clamp(int((mn[1] - lo[1]) / cell), 0, g - 1), y1 = std::clamp(int((mx[1] - lo[1]) / cell), 0, g - 1);
    };
    std::vector<std::vector<int>> grid(std::size_t(g) * g);
    for (int i = 0; i < int(fe.size()); ++i) {
      int x0, x1, y0, y1;
      cell_range(uv_at(fe[i][0], fe[i][1], -1, Vec2()), uv_at(fe[i][0], fe[i][2], -1, Vec2()), x0, x1, y0, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) grid[std::size_t(y) * g + x].push_back(i);
    }
    std::vector<int> cand;
    for (const auto& [cs, e] : bent) {
      const Vec2 a = ch.uv[e.first], b = ch.uv[e.second];
      int x0, x1, y0, y1;
      cell_range(a, b, x0, x1, y0, y1);
      cand.clear();
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          for (int i : grid[std::size_t(y) * g + x]) cand.push_back(i);
      std::sort(cand.begin(), cand.end());
      cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
      for (int i : cand) {
        const int f = fe[i][0];
        const Vec2 p = uv_at(f, fe[i][1], -1, Vec2()), q = uv_at(f, fe[i][2], -1, Vec2());
        // proper crossing of the segments p-q and a-b
        const double d = cross2(q - p, b - a);
        if (!(std::fabs(d) > 0)) continue;
        const double s = cross2(a - p, b - a) / d, t = cross2(a - p, q - p) / d;
        if (!(s > 0.02 && s < 0.98 && t > 0 && t < 1)) continue;
        const Vec2 x = p + (q - p) * s;
        const int near = s < 0.5 ? faces[f][fe[i][1]] : faces[f][fe[i][2]];
        const int far = s < 0.5 ? faces[f][fe[i][2]] : faces[f][fe[i][1]];
        for (int v : {near, far}) {
          if (on_border[v] || where[v].tri < 0 || taken[v]) continue;
          if (!convex_after(v, x)) continue;
          // a vertex with a quad facing away from the input stays; else no quad may face away
          // after the move, nor get farther from the surface (the cheap check first: the
          // deviation makes 7 closest-point queries per quad)
          const double fold_before = quads_fold(v);
          const Vec2 u0 = vuv[v];
          const SurfacePoint w0 = where[v];
          const Vec3 p0 = pos[v], n0 = nrm[v];
          const SurfacePoint w1 = locators[c]->locate_hinted(mesh, x, where[v].tri);
          const Vec3 p1 = w1.position(mesh), n1 = normal_at(w1);
          auto set = [&](const Vec2& u, const SurfacePoint& w, const Vec3& p, const Vec3& n) {
            vuv[v] = u, where[v] = w, pos[v] = p, nrm[v] = n;
          };
          set(x, w1, p1, n1);
          if (fold_before < kFoldCos || quads_fold(v) < kFoldCos) {
            set(u0, w0, p0, n0);
            continue;
          }
          set(u0, w0, p0, n0);
          const double before = quads_deviation(v, ch, true, nullptr, 1e300);
          set(x, w1, p1, n1);
          after.resize(vq.start[v + 1] - vq.start[v]);
          if (quads_deviation(v, ch, false, after.data(), before) > before) {
            set(u0, w0, p0, n0);
            continue;
          }
          for (int k = vq.start[v], i = 0; k < vq.start[v + 1]; ++k, ++i) qdev[vq.inc[k] / 4] = after[i];
          taken[v] = 1;
          ++moved[c];
          break;
        }
      }
    }
  });
  int total = 0;
  for (int m : moved) total += m;
  return total;
}

int snap_chain_vertices(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                        const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                        std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                        const VertexQuads& vq, const ClosestPointIndex& cpi, double min_deg,
                        std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const double min_cos = std::cos(min_deg * M_PI / 180.0);
  const int nin = int(mesh.num_vertices());
  std::vector<double> bend(nin, 0.0);  // per input vertex: the largest 1 - cos of its edges' bends
  for (auto e : mesh.mesh.edges()) {
    if (mesh.mesh.is_boundary(e)) continue;
    const auto h = mesh.mesh.halfedge_handle(e, 0);
    const auto f0 = mesh.mesh.face_handle(h), f1 = mesh.mesh.face_handle(mesh.mesh.opposite_halfedge_handle(h));
    const double cs = OpenMesh::dot(mesh.mesh.normal(f0), mesh.mesh.normal(f1));
    if (cs > min_cos) continue;
    for (auto v : {mesh.mesh.from_vertex_handle(h), mesh.mesh.to_vertex_handle(h)})
      bend[v.idx()] = std::max(bend[v.idx()], 1 - cs);
  }
  // per chart, where each interior chain vertex sits in the chart
  std::vector<std::map<int, Vec2>> chain_uv(charts.size());
  std::vector<std::pair<double, int>> targets;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const RegionChart& ch = charts[c];
    for (int i = 0; i < int(ch.side_chain.size()); ++i) {
      const auto& chain = ch.side_chain[i];
      const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % ch.corners.size()];
      for (std::size_t j = 1; j + 1 < chain.size(); ++j) {
        // a vertex on two sides of one chart (a region along both sides of a chain) has two
        // chart positions there: it is left alone (NaN)
        const auto [it, fresh] = chain_uv[c].emplace(chain[j], a + (b - a) * ch.side_t[i][j]);
        if (!fresh) it->second = Vec2(std::nan(""), std::nan(""));
        if (bend[chain[j]] > 0) targets.emplace_back(-bend[chain[j]], chain[j]);
      }
    }
  }
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  // finest chain vertices by the chain vertices their chain edge ends at
  std::vector<std::vector<int>> on_chain_edge(nin);
  for (int v = 0; v < int(where.size()); ++v) {
    if (!on_border[v] || where[v].tri >= 0) continue;
    const auto& sp = where[v];
    if (sp.b[0] > 0 && sp.b[1] > 0) on_chain_edge[sp.v[0]].push_back(v), on_chain_edge[sp.v[1]].push_back(v);
  }
  std::vector<char> taken(where.size(), 0);
  auto uv_of = [&](int f, int j) {
    const int v = faces[f][j];
    return on_border[v] ? corner_uv[f][j] : vuv[v];
  };
  int count = 0;
  for (const auto& [negb, k] : targets) {
    std::vector<std::pair<double, int>> cand;
    for (int v : on_chain_edge[k]) cand.emplace_back((pos[v] - mesh.point(k)).norm(), v);
    std::sort(cand.begin(), cand.end());
    for (std::size_t n = 0; n < cand.size() && n < 2; ++n) {
      const int v = cand[n].second;
      if (taken[v]) continue;
      // the new chart position of v in each of its quads' charts
      bool ok = true;
      std::vector<std::pair<int, Vec2>> new_uv;  // (quad * 4 + corner, uv)
      for (int q = vq.start[v]; q < vq.start[v + 1] && ok; ++q) {
        const int f = vq.inc[q] / 4;
        const auto u = chain_uv[face_chart[f]].find(k);
        ok = u != chain_uv[face_chart[f]].end() && std::isfinite(u->second[0]);
        if (ok) new_uv.emplace_back(vq.inc[q], u->second);
      }
      if (!ok || new_uv.empty()) continue;
      // strictly convex quads in their charts after the move
      for (const auto& [fj, u] : new_uv) {
        std::array<Vec2, 4> before, after;
        for (int j = 0; j < 4; ++j) before[j] = uv_of(fj / 4, j), after[j] = j == fj % 4 ? u : before[j];
        if (!(ok = strictly_convex(after, area2(before)))) break;
      }
      if (!ok) continue;
      // no quad farther from the input
      double before = 0, after = 0;
      for (int q = vq.start[v]; q < vq.start[v + 1]; ++q)
        before = std::max(before, surface_deviation(faces[vq.inc[q] / 4], pos, cpi, -1, 1e300));
      const Vec3 p0 = pos[v];
      pos[v] = mesh.point(k);
      for (int q = vq.start[v]; q < vq.start[v + 1] && after <= before; ++q)
        after = std::max(after, surface_deviation(faces[vq.inc[q] / 4], pos, cpi, -1, before));
      if (after > before) {
        pos[v] = p0;
        continue;
      }
      for (const auto& [fj, u] : new_uv) corner_uv[fj / 4][fj % 4] = u;
      vuv[v] = new_uv.front().second;
      SurfacePoint sp;
      sp.v = {k, k, k};
      sp.b = Vec3(1, 0, 0);
      where[v] = sp;
      taken[v] = 1;
      ++count;
      break;
    }
  }
  return count;
}

}  // namespace patina::resample_detail
