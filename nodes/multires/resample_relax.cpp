// resample: relaxation and untangling of the finest vertices in their charts
// (declarations and their descriptions: resample_internal.h).
#include "nodes/multires/resample_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <tbb/parallel_for.h>

namespace patina::resample_detail {

void relax_in_charts(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                     const std::vector<std::unique_ptr<ChartLocator>>& locators,
                     const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                     const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<int>& vchart,
                     const std::vector<char>& on_border, const VertexQuads& vq, int iterations, std::vector<Vec2>& vuv,
                     std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size()), nf = int(faces.size());
  const auto& start = vq.start;
  const auto& inc = vq.inc;
  auto corner = [&](int f, int j) {
    const int w = faces[f][j];
    return on_border[w] ? corner_uv[f][j] : vuv[w];
  };
  // orientation of each chart's layout (+1: quads counter-clockwise in the chart)
  std::vector<double> area(charts.size(), 0.0);
  for (int f = 0; f < nf; ++f) {
    const Vec2 c0 = corner(f, 0), c1 = corner(f, 1), c2 = corner(f, 2), c3 = corner(f, 3);
    area[face_chart[f]] += cross2(c2 - c0, c3 - c1);
  }
  std::vector<std::vector<int>> free_of(charts.size());
  for (int v = 0; v < nv; ++v)
    if (!on_border[v] && where[v].tri >= 0) free_of[vchart[v]].push_back(v);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    if (free_of[c].empty()) return;
    const RegionChart& ch = charts[c];
    const double sigma = area[c] >= 0 ? 1.0 : -1.0;
    auto score = [&](int f) {  // smallest corner cross product of quad f in the chart
      std::array<Vec2, 4> q{corner(f, 0), corner(f, 1), corner(f, 2), corner(f, 3)};
      double m = 1e300;
      for (int j = 0; j < 4; ++j) m = std::min(m, sigma * cross2(q[(j + 1) % 4] - q[j], q[(j + 3) % 4] - q[j]));
      return m;
    };
    std::vector<double> before;
    for (int it = 0; it < iterations; ++it)
      for (int v : free_of[c]) {
        const int tri = where[v].tri;
        Vec2 du;
        if (!chart_step(ch, tri, vq.neighbour_centroid(v, faces, pos) - pos[v], du)) continue;
        const Vec2 old = vuv[v];
        before.clear();
        for (int i = start[v]; i < start[v + 1]; ++i) before.push_back(score(inc[i] / 4));
        for (int s = 0; s < 4; ++s, du *= 0.5) {
          const Vec2 nu = old + du;
          if (!inside_chart(ch, nu)) continue;
          vuv[v] = nu;
          bool ok = true;
          for (int i = start[v]; i < start[v + 1] && ok; ++i) {
            const double sc = score(inc[i] / 4);
            ok = sc > 0 || sc >= before[i - start[v]];
          }
          if (ok) {
            where[v] = locators[c]->locate_hinted(mesh, nu, tri);
            pos[v] = where[v].position(mesh);
            break;
          }
          vuv[v] = old;
        }
      }
  });
}

namespace {

// Chart positions of quad f's corners: a chart-border vertex's from the quad's own corner (it
// has one per chart), a free vertex's from vuv.
std::array<Vec2, 4> quad_chart_uv(const std::array<int, 4>& q, const std::array<Vec2, 4>& corner,
                                  const std::vector<char>& on_border, const std::vector<Vec2>& vuv) {
  std::array<Vec2, 4> u;
  for (int j = 0; j < 4; ++j) u[j] = on_border[q[j]] ? corner[j] : vuv[q[j]];
  return u;
}

// How far quad q's triangles leave the surface: the largest distance of a triangle's centroid or
// edge midpoint to the surface point at the same chart position (quv: q's corners in the chart
// of `loc`). `hint` carries the chart triangle of the last located sample between calls
// (locate_hinted returns what locate would). Untangle's measure.
double chart_deviation(const TriMesh& mesh, const std::array<int, 4>& q, const std::array<Vec2, 4>& quv,
                       const std::vector<Vec3>& pos, const ChartLocator& loc, int& hint) {
  static constexpr double w[4][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}};
  double m = 0;
  for (const auto& t : split_quad(q, pos)) {
    Vec2 u[3] = {Vec2(0, 0), Vec2(0, 0), Vec2(0, 0)};  // every triangle corner is a corner of q
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        if (q[j] == t[i]) u[i] = quv[j];
    for (const auto& s : w) {
      const Vec2 uu = u[0] * s[0] + u[1] * s[1] + u[2] * s[2];
      const Vec3 c = pos[t[0]] * s[0] + pos[t[1]] * s[1] + pos[t[2]] * s[2];
      const SurfacePoint sp = loc.locate_hinted(mesh, uu, hint);
      hint = sp.tri;
      m = std::max(m, (sp.position(mesh) - c).norm());
    }
  }
  return m;
}

}  // namespace

int untangle_in_charts(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                       const std::vector<std::unique_ptr<ChartLocator>>& locators,
                       const std::vector<std::array<int, 4>>& faces, const std::vector<int>& face_chart,
                       const std::vector<std::array<Vec2, 4>>& corner_uv, const std::vector<char>& on_border,
                       const VertexQuads& vq, const InputNormals& normal_at, int sweeps, double reach_factor,
                       std::vector<Vec2>& vuv, std::vector<SurfacePoint>& where, std::vector<Vec3>& pos) {
  const int nv = int(vuv.size()), nf = int(faces.size());
  std::vector<Vec3> nrm(nv);
  for (int v = 0; v < nv; ++v) nrm[v] = normal_at(where[v]);
  const auto& start = vq.start;
  const auto& inc = vq.inc;
  std::vector<std::vector<int>> quads_of(charts.size());
  for (int f = 0; f < nf; ++f) quads_of[face_chart[f]].push_back(f);
  auto score = [&](int f) { return fold_score(faces[f], pos, nrm); };
  // each vertex stays within reach_factor x its shortest incident edge of its first position
  std::vector<Vec3> pos0 = pos;
  std::vector<double> reach(nv, 1e300);
  for (const auto& q : faces)
    for (int j = 0; j < 4; ++j) {
      const double l = (pos[q[j]] - pos[q[(j + 1) % 4]]).norm();
      if (reach_factor > 0)
        reach[q[j]] = std::min(reach[q[j]], reach_factor * l),
        reach[q[(j + 1) % 4]] = std::min(reach[q[(j + 1) % 4]], reach_factor * l);
    }
  auto deviation = [&](int f, const ChartLocator& loc) {
    int hint = -1;
    return chart_deviation(mesh, faces[f], quad_chart_uv(faces[f], corner_uv[f], on_border, vuv), pos, loc, hint);
  };
  auto energy = [&](int f) {  // how far quad f is from fold-free
    const double s = kFoldCos - score(f);
    return s > 0 ? s * s : 0.0;
  };
  std::vector<int> moved(charts.size(), 0);
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    const RegionChart& ch = charts[c];
    std::vector<int> todo, check = quads_of[c];  // sweep 0 checks every quad, later sweeps those around the last todo
    for (int it = 0; it < sweeps; ++it) {
      todo.clear();
      for (int f : check)
        if (score(f) < kFoldCos)
          for (int v : faces[f])
            if (!on_border[v] && where[v].tri >= 0) todo.push_back(v);
      if (todo.empty()) break;
      std::sort(todo.begin(), todo.end());
      todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
      int moves = 0;
      for (int v : todo) {
        double worst = 0, dev = 0;
        for (int i = start[v]; i < start[v + 1]; ++i) {
          worst += energy(inc[i] / 4);
          dev = std::max(dev, deviation(inc[i] / 4, *locators[c]));
        }
        const int tri = where[v].tri;
        // chart step towards the centroid of the edge neighbours
        Vec2 du;
        if (!chart_step(ch, tri, vq.neighbour_centroid(v, faces, pos) - pos[v], du)) continue;
        const Vec2 old_uv = vuv[v];
        const SurfacePoint old_where = where[v];
        const Vec3 old_pos = pos[v], old_n = nrm[v];
        for (int s = 0; s < 7; ++s, du *= 0.5) {
          const Vec2 nu = old_uv + du;
          if (!inside_chart(ch, nu)) continue;
          const SurfacePoint sp = locators[c]->locate_hinted(mesh, nu, tri);
          if (sp.tri < 0) continue;
          const Vec3 np = sp.position(mesh);
          if ((np - pos0[v]).sqrnorm() > reach[v] * reach[v]) continue;
          vuv[v] = nu, where[v] = sp, pos[v] = np, nrm[v] = normal_at(sp);
          double now = 0, ndev = 0;
          for (int i = start[v]; i < start[v + 1]; ++i) now += energy(inc[i] / 4);
          if (now < worst)
            for (int i = start[v]; i < start[v + 1]; ++i) ndev = std::max(ndev, deviation(inc[i] / 4, *locators[c]));
          if (now < worst && ndev <= dev) {
            ++moves;
            break;
          }
          vuv[v] = old_uv, where[v] = old_where, pos[v] = old_pos, nrm[v] = old_n;
        }
      }
      moved[c] += moves;
      if (moves == 0) break;
      check.clear();
      for (int v : todo)
        for (int i = start[v]; i < start[v + 1]; ++i) check.push_back(inc[i] / 4);
      std::sort(check.begin(), check.end());
      check.erase(std::unique(check.begin(), check.end()), check.end());
    }
  });
  int total = 0;
  for (int m : moved) total += m;
  return total;
}

}  // namespace patina::resample_detail
