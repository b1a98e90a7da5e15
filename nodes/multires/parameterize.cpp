#include "nodes/multires/parameterize.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <numeric>
#include <string>
#include <unordered_map>

#include <Eigen/SparseLU>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

namespace {

std::string region_name(const PolyMesh& c, int cf) {
  return "coarse face " + std::to_string(cf) + " (region " + std::to_string(c.face_region[cf]) + ")";
}

// face of the input on the left of the directed input edge a -> b, -1 when none
int left_face(const TriMesh& m, int a, int b) {
  const auto h = m.mesh.find_halfedge(OMesh::VertexHandle(a), OMesh::VertexHandle(b));
  if (!h.is_valid()) return -2;
  const auto f = m.mesh.face_handle(h);
  return f.is_valid() ? f.idx() : -1;
}

// the three vertices of face f, in OpenMesh's circulation order (no dependency on types.cpp)
std::array<int, 3> tri(const TriMesh& m, int f) {
  std::array<int, 3> out{-1, -1, -1};
  int j = 0;
  for (auto v : m.mesh.fv_range(OMesh::FaceHandle(f))) {
    if (j == 3) throw InvalidInput("parameterize: face " + std::to_string(f) + " is not a triangle");
    out[j++] = v.idx();
  }
  return out;
}

double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }

// The chain points of each side of coarse face cf, oriented from corner i to corner i + 1;
// nullopt when a side's edge carries fewer than two points.
std::optional<std::vector<std::vector<Vec3>>> oriented_sides(const PolyMesh& c, int cf) {
  const int k = int(c.faces[cf].size());
  std::vector<std::vector<Vec3>> side(k);
  for (int i = 0; i < k; ++i) {
    const int e = i < int(c.face_edges[cf].size()) ? c.face_edges[cf][i] : -1;
    if (e < 0 || e >= int(c.edges.size()) || c.edges[e].chain_points.size() < 2) return std::nullopt;
    side[i] = c.edges[e].chain_points;
    const bool backward = cf < int(c.face_edge_forward.size()) && i < int(c.face_edge_forward[cf].size()) &&
                          !c.face_edge_forward[cf][i];
    if (backward) std::reverse(side[i].begin(), side[i].end());
  }
  return side;
}

// The ellipse of a region's boundary: the principal axes of its chain points projected onto
// the plane of the boundary's Newell normal (weighted by arc length), as an aspect ratio
// sqrt(l1 / l2) (capped) and the ellipse parameter of the first corner; nullopt when the
// chains carry no points.
struct RegionEllipse {
  double aspect = 1;
  double phase = 0;
};
std::optional<RegionEllipse> region_ellipse(const PolyMesh& c, int cf) {
  const auto sides = oriented_sides(c, cf);
  if (!sides) return std::nullopt;
  std::vector<Vec3> loop;
  for (const auto& cp : *sides) loop.insert(loop.end(), cp.begin(), cp.end() - 1);
  const int m = int(loop.size());
  if (m < 3) return std::nullopt;
  Vec3 nrm(0, 0, 0), cen(0, 0, 0);
  double total = 0;
  std::vector<double> w(m, 0.0);
  for (int j = 0; j < m; ++j) {
    const Vec3 &a = loop[j], &b = loop[(j + 1) % m];
    nrm += OpenMesh::cross(a, b);
    const double l = (b - a).norm();
    w[j] += 0.5 * l;
    w[(j + 1) % m] += 0.5 * l;
    total += l;
  }
  if (!(nrm.norm() > 0) || !(total > 0)) return std::nullopt;
  nrm.normalize();
  for (int j = 0; j < m; ++j) cen += loop[j] * (w[j] / total);
  Vec3 e1 = std::fabs(nrm[0]) < 0.9 ? OpenMesh::cross(nrm, Vec3(1, 0, 0)) : OpenMesh::cross(nrm, Vec3(0, 1, 0));
  e1.normalize();
  const Vec3 e2 = OpenMesh::cross(nrm, e1);  // (e1, e2, n) right-handed: the loop turns counter-clockwise
  double sxx = 0, sxy = 0, syy = 0;
  for (int j = 0; j < m; ++j) {
    const Vec3 d = loop[j] - cen;
    const double x = OpenMesh::dot(d, e1), y = OpenMesh::dot(d, e2);
    sxx += w[j] * x * x, sxy += w[j] * x * y, syy += w[j] * y * y;
  }
  // principal axis of the 2x2 covariance
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double l1 = 0.5 * tr + disc, l2 = std::max(0.5 * tr - disc, 0.0);
  if (!(l1 > 0)) return std::nullopt;
  const double ang = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const Vec3 u = e1 * std::cos(ang) + e2 * std::sin(ang);
  const Vec3 v = OpenMesh::cross(nrm, u);
  RegionEllipse r;
  constexpr double kMaxAspect = 40;
  r.aspect = l2 > l1 / (kMaxAspect * kMaxAspect) ? std::sqrt(l1 / l2) : kMaxAspect;
  const Vec3 d0 = loop[0] - cen;
  r.phase = std::atan2(OpenMesh::dot(d0, v) * r.aspect, OpenMesh::dot(d0, u));
  return r;
}

// A polygon with the region's corner angles (docs/resample.md, "Angle polygon"): the interior
// angle at each corner measured on the surface between its two chains (directions to the chain
// points a quarter of each chain's length away, signed about the boundary's Newell normal),
// scaled to sum to (k - 2) pi and kept in [10 deg, 135 deg]; side lengths as close to the
// chains' arc lengths as closing the polygon allows (least squares relative to each length,
// two linear constraints). nullopt when the chains carry no points or a side would shrink to
// under a fifth of its length.
std::optional<std::vector<Vec2>> angle_polygon(const PolyMesh& c, int cf, const std::vector<double>& len) {
  const int k = int(c.faces[cf].size());
  const auto sides = oriented_sides(c, cf);
  if (!sides) return std::nullopt;
  const auto& side = *sides;
  Vec3 nrm(0, 0, 0);
  for (const auto& cp : side)
    for (std::size_t j = 0; j + 1 < cp.size(); ++j) nrm += OpenMesh::cross(cp[j], cp[j + 1]);
  if (!(nrm.norm() > 0)) return std::nullopt;
  nrm.normalize();
  // the point at arc length `at` along a polyline
  auto along = [](const std::vector<Vec3>& pl, double at) {
    for (std::size_t j = 1; j < pl.size(); ++j) {
      const double l = (pl[j] - pl[j - 1]).norm();
      if (l >= at) return pl[j - 1] + (pl[j] - pl[j - 1]) * (l > 0 ? at / l : 0.0);
      at -= l;
    }
    return pl.back();
  };
  std::vector<double> theta(k);
  double sum = 0;
  for (int i = 0; i < k; ++i) {
    const auto& out = side[i];
    std::vector<Vec3> in(side[(i + k - 1) % k].rbegin(), side[(i + k - 1) % k].rend());
    const Vec3 o = along(out, 0.25 * len[i]) - out.front();
    const Vec3 n = along(in, 0.25 * len[(i + k - 1) % k]) - in.front();
    double t = std::atan2(OpenMesh::dot(OpenMesh::cross(o, n), nrm), OpenMesh::dot(o, n));
    if (t < 0) t += 2 * M_PI;
    theta[i] = std::isfinite(t) ? t : M_PI * (k - 2) / k;
    sum += theta[i];
  }
  // scale to (k - 2) pi, clamp to [lo, hi], the rest rescaled, until none moves
  const double lo = 10 * M_PI / 180, hi = 135 * M_PI / 180, want = M_PI * (k - 2);
  if (!(sum > 0) || want < k * lo || want > k * hi) return std::nullopt;
  std::vector<char> fixed(k, 0);
  for (int round = 0; round <= k; ++round) {
    double rest = want, free_sum = 0;
    for (int i = 0; i < k; ++i)
      if (fixed[i]) rest -= theta[i];
      else free_sum += theta[i];
    if (!(free_sum > 0)) break;
    bool changed = false;
    for (int i = 0; i < k; ++i)
      if (!fixed[i]) theta[i] *= rest / free_sum;
    for (int i = 0; i < k; ++i)
      if (!fixed[i] && (theta[i] < lo || theta[i] > hi)) theta[i] = std::clamp(theta[i], lo, hi), fixed[i] = 1, changed = true;
    if (!changed) break;
  }
  // side directions: side 0 along +x, turning left by pi - theta at each following corner
  std::vector<Vec2> u(k);
  double dir = 0;
  for (int i = 0; i < k; ++i) {
    if (i > 0) dir += M_PI - theta[i];
    u[i] = Vec2(std::cos(dir), std::sin(dir));
  }
  // l = L - W A^T (A W A^T)^-1 A L, W = diag(L^2): the closest closing lengths
  double m00 = 0, m01 = 0, m11 = 0, b0 = 0, b1 = 0;
  for (int i = 0; i < k; ++i) {
    const double w = len[i] * len[i];
    m00 += w * u[i][0] * u[i][0], m01 += w * u[i][0] * u[i][1], m11 += w * u[i][1] * u[i][1];
    b0 += len[i] * u[i][0], b1 += len[i] * u[i][1];
  }
  const double det = m00 * m11 - m01 * m01;
  if (!(std::abs(det) > 1e-300)) return std::nullopt;
  const double l0 = (m11 * b0 - m01 * b1) / det, l1 = (m00 * b1 - m01 * b0) / det;
  std::vector<Vec2> out(k);
  Vec2 p(0, 0), cen(0, 0);
  for (int i = 0; i < k; ++i) {
    const double l = len[i] - len[i] * len[i] * (u[i][0] * l0 + u[i][1] * l1);
    if (!(l > 0.2 * len[i])) return std::nullopt;
    out[i] = p;
    cen += p;
    p += u[i] * l;
  }
  cen /= double(k);
  double r = 0;
  for (auto& q : out) q -= cen, r = std::max(r, q.norm());
  if (!(r > 0)) return std::nullopt;
  for (auto& q : out) q /= r;
  return out;
}

}  // namespace

Vec2 polygon_corner(int k, int i) {
  const double a = 2.0 * M_PI * double(i % k) / double(k);
  return Vec2(std::cos(a), std::sin(a));
}

std::vector<Vec2> chart_polygon(const PolyMesh& c, int cf, ChartPolygon mode) {
  const auto& corners = c.faces.at(cf);
  const int k = int(corners.size());
  if (mode == ChartPolygon::Regular) {
    std::vector<Vec2> out(k);
    for (int i = 0; i < k; ++i) out[i] = polygon_corner(k, i);
    return out;
  }
  std::vector<double> len(k, 0.0);
  double total = 0;
  for (int i = 0; i < k; ++i) {
    const int e = i < int(c.face_edges[cf].size()) ? c.face_edges[cf][i] : -1;
    double l = 0;
    if (e >= 0 && e < int(c.edges.size()) && c.edges[e].chain_points.size() >= 2) {
      const auto& cp = c.edges[e].chain_points;
      for (std::size_t j = 1; j < cp.size(); ++j) l += (cp[j] - cp[j - 1]).norm();
    } else if (corners[i] >= 0 && corners[i] < int(c.points.size()) && corners[(i + 1) % k] >= 0 &&
               corners[(i + 1) % k] < int(c.points.size())) {
      l = (c.points[corners[(i + 1) % k]] - c.points[corners[i]]).norm();
    }
    len[i] = std::isfinite(l) ? l : 0.0;
    total += len[i];
  }
  // the angle polygon needs only the lengths; the perimeter shares below are for its fallback
  if (mode == ChartPolygon::Angles && total > 0) {
    if (auto a = angle_polygon(c, cf, len)) return *a;
    mode = ChartPolygon::Ellipse;  // fallback
  }
  // shares proportional to length, clamped to [lo, hi]: clamped sides are fixed and the rest
  // of the circle is shared by the others in proportion to their lengths, until none moves
  const double lo = 0.25 / k, hi = 0.4;
  std::vector<double> share(k, 1.0 / k);
  std::vector<char> fixed(k, 0);
  if (total > 0) {
    for (int round = 0; round <= k; ++round) {
      double rest = 1.0, free_len = 0;
      int nfree = 0;
      for (int i = 0; i < k; ++i)
        if (fixed[i]) rest -= share[i];
        else free_len += len[i], ++nfree;
      if (nfree == 0) break;
      for (int i = 0; i < k; ++i)
        if (!fixed[i]) share[i] = free_len > 0 ? rest * len[i] / free_len : rest / nfree;
      bool changed = false;  // fix the too long sides first; only then the too short ones
      for (int i = 0; i < k; ++i)
        if (!fixed[i] && share[i] > hi) share[i] = hi, fixed[i] = 1, changed = true;
      if (!changed)
        for (int i = 0; i < k; ++i)
          if (!fixed[i] && share[i] < lo) share[i] = lo, fixed[i] = 1, changed = true;
      if (!changed) break;
    }
  }
  std::vector<Vec2> out(k);
  if (mode == ChartPolygon::Ellipse) {
    if (auto e = region_ellipse(c, cf)) {
      // corners at the same perimeter fractions, on an ellipse shaped like the region
      const int n = 2048;
      std::vector<double> s_at(n + 1, 0.0);
      auto pt = [&](double t) { return Vec2(std::cos(t), std::sin(t) / e->aspect); };
      for (int j = 1; j <= n; ++j) s_at[j] = s_at[j - 1] + (pt(2 * M_PI * j / n) - pt(2 * M_PI * (j - 1) / n)).norm();
      const double per = s_at[n];
      auto s_of = [&](double t) {
        t = std::fmod(t, 2 * M_PI);
        if (t < 0) t += 2 * M_PI;
        const double x = t / (2 * M_PI) * n;
        const int j = std::min(n - 1, int(x));
        return s_at[j] + (s_at[j + 1] - s_at[j]) * (x - j);
      };
      auto t_of = [&](double s) {
        s = std::fmod(s, per);
        if (s < 0) s += per;
        const int j = std::clamp(int(std::upper_bound(s_at.begin(), s_at.end(), s) - s_at.begin()) - 1, 0, n - 1);
        const double span = s_at[j + 1] - s_at[j];
        return 2 * M_PI * (j + (span > 0 ? (s - s_at[j]) / span : 0.0)) / n;
      };
      const double s0 = s_of(e->phase);
      double acc = 0;
      for (int i = 0; i < k; ++i) {
        out[i] = pt(t_of(s0 + acc * per));
        acc += share[i];
      }
      return out;
    }
  }
  double acc = 0;
  for (int i = 0; i < k; ++i) {
    const double a = 2.0 * M_PI * acc;
    out[i] = Vec2(std::cos(a), std::sin(a));
    acc += share[i];
  }
  return out;
}

std::vector<int> side_chain(const TriMesh& mesh, const Partition& part, const PolyMesh& c, int cf, int side) {
  const auto& corners = c.faces[cf];
  const int k = int(corners.size());
  const int e = c.face_edges[cf][side];
  if (e < 0 || e >= int(c.edges.size()))
    throw InvalidInput("parameterize: " + region_name(c, cf) + " side " + std::to_string(side) +
                       " names coarse edge " + std::to_string(e) + " outside [0, " + std::to_string(c.edges.size()) + ")");
  const auto& edge = c.edges[e];
  const int a = corners[side], b = corners[(side + 1) % k];
  if (edge.chain.size() < 2)
    throw InvalidInput("parameterize: coarse edge " + std::to_string(e) + " has a chain of " +
                       std::to_string(edge.chain.size()) + " vertices (need >= 2)");
  const int region = c.face_region[cf];
  // the region lies on the left of its counter-clockwise boundary: orientation by the input
  // halfedge, which also settles chains whose two ends are the same corner
  const int lf = left_face(mesh, edge.chain[0], edge.chain[1]);
  const int rf = left_face(mesh, edge.chain[1], edge.chain[0]);
  const bool fwd_ok = lf >= 0 && part.labels[lf] == region;
  const bool rev_ok = rf >= 0 && part.labels[rf] == region;
  std::vector<int> chain = edge.chain;
  bool forward = fwd_ok && edge.v0 == a && edge.v1 == b;
  bool backward = rev_ok && edge.v1 == a && edge.v0 == b;
  if (forward && backward) backward = false;  // both sides in the region cannot happen on a disk; prefer forward
  if (!forward && !backward)
    throw InvalidInput("parameterize: " + region_name(c, cf) + " side " + std::to_string(side) + " (corners " +
                       std::to_string(a) + " -> " + std::to_string(b) + ") does not match coarse edge " +
                       std::to_string(e) + " (" + std::to_string(edge.v0) + " -> " + std::to_string(edge.v1) +
                       ") or its chain does not border the region");
  if (backward) std::reverse(chain.begin(), chain.end());
  return chain;
}

namespace {

// The boundary of cf's chart: the side chains, each by arc length onto its polygon side
// (`local`: input vertex -> chart vertex; fixed, side_of: per chart vertex, on the boundary and
// the polygon sides it lies on). Returns the boundary's length in edges.
std::size_t map_boundary(const TriMesh& mesh, const Partition& part, const PolyMesh& c, int cf,
                         const std::unordered_map<int, int>& local, RegionChart& ch, std::vector<char>& fixed,
                         std::vector<std::array<int, 2>>& side_of) {
  const int k = ch.sides;
  std::size_t loop_len = 0;
  for (int i = 0; i < k; ++i) {
    auto chain = side_chain(mesh, part, c, cf, i);
    if (chain.front() != c.point_input_vertex[c.faces[cf][i]] ||
        chain.back() != c.point_input_vertex[c.faces[cf][(i + 1) % k]])
      throw InvalidInput("parameterize: " + region_name(c, cf) + " side " + std::to_string(i) +
                         ": the chain does not start and end at the side's corner vertices");
    std::vector<double> t(chain.size(), 0.0);
    for (std::size_t j = 1; j < chain.size(); ++j) t[j] = t[j - 1] + (mesh.point(chain[j]) - mesh.point(chain[j - 1])).norm();
    const double total = t.back();
    for (std::size_t j = 0; j < chain.size(); ++j) t[j] = total > 0 ? t[j] / total : double(j) / double(chain.size() - 1);
    t.back() = 1.0;
    const Vec2 a = ch.corners[i], b = ch.corners[(i + 1) % k];
    for (std::size_t j = 0; j + 1 < chain.size(); ++j) {
      auto it = local.find(chain[j]);
      if (it == local.end())
        throw InvalidInput("parameterize: " + region_name(c, cf) + ": chain vertex " + std::to_string(chain[j]) +
                           " of side " + std::to_string(i) + " is not a vertex of the region");
      if (fixed[it->second])
        throw InvalidInput("parameterize: " + region_name(c, cf) + ": boundary vertex " + std::to_string(chain[j]) +
                           " appears twice on the region's boundary (the region is not a disk)");
      fixed[it->second] = 1;
      side_of[it->second] = {i, j == 0 ? (i + k - 1) % k : i};
      ch.uv[it->second] = a * (1.0 - t[j]) + b * t[j];
      ++loop_len;
    }
    ch.side_chain.push_back(std::move(chain));
    ch.side_t.push_back(std::move(t));
  }
  return loop_len;
}

// disk check: V - E + F = 1 and the region's boundary edges are exactly the loop of loop_len
// edges; returns how many triangles each edge has
std::map<std::pair<int, int>, int> check_disk(const PolyMesh& c, int cf, const RegionChart& ch,
                                              const std::vector<char>& fixed, std::size_t loop_len) {
  const int nv = int(ch.vertices.size());
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& t : ch.tris)
    for (int j = 0; j < 3; ++j) {
      const int a = t[j], b = t[(j + 1) % 3];
      edge_count[{std::min(a, b), std::max(a, b)}]++;
    }
  std::size_t boundary_edges = 0;
  for (const auto& [e, n] : edge_count) {
    if (n == 1) {
      ++boundary_edges;
      if (!fixed[e.first] || !fixed[e.second])
        throw InvalidInput("parameterize: " + region_name(c, cf) + " has a boundary edge " +
                           std::to_string(ch.vertices[e.first]) + "-" + std::to_string(ch.vertices[e.second]) +
                           " off its side chains (a hole, or chains that miss part of its boundary)");
    }
  }
  const long euler = long(nv) - long(edge_count.size()) + long(ch.tris.size());
  if (euler != 1 || boundary_edges != loop_len)
    throw InvalidInput("parameterize: " + region_name(c, cf) + " is not a disk bounded by its chains (Euler " +
                       "characteristic " + std::to_string(euler) + ", " + std::to_string(boundary_edges) +
                       " boundary edges, chains of total length " + std::to_string(loop_len) + ")");
  return edge_count;
}

// split the dividing edges: interior edges joining two vertices of one polygon side
void split_dividing_edges(RegionChart& ch, const std::map<std::pair<int, int>, int>& edge_count,
                          std::vector<char>& fixed, const std::vector<std::array<int, 2>>& side_of) {
  auto same_side = [&](int a, int b) {
    for (int x : side_of[a])
      for (int y : side_of[b])
        if (x >= 0 && x == y) return true;
    return false;
  };
  std::vector<std::pair<int, int>> dividing;
  for (const auto& [e, n] : edge_count)
    if (n == 2 && fixed[e.first] && fixed[e.second] && same_side(e.first, e.second)) dividing.push_back(e);
  if (!dividing.empty()) {
    std::map<std::pair<int, int>, std::vector<int>> edge_tris;
    auto ek = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    auto link = [&](int t) {
      for (int j = 0; j < 3; ++j) edge_tris[ek(ch.tris[t][j], ch.tris[t][(j + 1) % 3])].push_back(t);
    };
    auto unlink = [&](int t) {
      for (int j = 0; j < 3; ++j) {
        auto& v = edge_tris[ek(ch.tris[t][j], ch.tris[t][(j + 1) % 3])];
        v.erase(std::remove(v.begin(), v.end(), t), v.end());
      }
    };
    for (int t = 0; t < int(ch.tris.size()); ++t) link(t);
    for (const auto& e : dividing) {
      const std::vector<int> ts = edge_tris[e];
      const int m = int(ch.vertices.size());
      ch.vertices.push_back(-1);
      ch.uv.emplace_back(0, 0);
      ch.pos.push_back((ch.pos[e.first] + ch.pos[e.second]) * 0.5);
      fixed.push_back(0);
      for (int t : ts) {
        int j = 0;
        while (ek(ch.tris[t][j], ch.tris[t][(j + 1) % 3]) != e) ++j;
        const int x = ch.tris[t][j], y = ch.tris[t][(j + 1) % 3], z = ch.tris[t][(j + 2) % 3];
        const Vec3 bx = ch.face_bary[t][j], by = ch.face_bary[t][(j + 1) % 3], bz = ch.face_bary[t][(j + 2) % 3];
        const Vec3 bm = (bx + by) * 0.5;
        unlink(t);
        ch.tris[t] = {x, m, z};
        ch.face_bary[t] = {bx, bm, bz};
        link(t);
        const int t2 = int(ch.tris.size());
        ch.tris.push_back({m, y, z});
        ch.face_bary.push_back({bm, by, bz});
        ch.faces.push_back(ch.faces[t]);
        link(t2);
      }
      ++ch.split_edges;
    }
  }
}

// interior: sum_j w_ij (u_i - u_j) = 0, with the weights p.weights, then the stretch-minimizing
// reweighting rounds
void solve_interior(const PolyMesh& c, int cf, const std::vector<char>& fixed, const ParameterizeParams& p,
                    RegionChart& ch) {
  const int nc = int(ch.vertices.size());
  std::vector<int> unknown(nc, -1);
  int nu = 0;
  for (int i = 0; i < nc; ++i)
    if (!fixed[i]) unknown[i] = nu++;
  if (nu == 0) return;
  // base weights per directed edge (i, j): row i of sum_j w_ij (u_i - u_j) = 0
  std::map<std::pair<int, int>, double> w;
  for (const auto& t : ch.tris) {
    for (int j = 0; j < 3; ++j) {
      const int i0 = t[j], i1 = t[(j + 1) % 3], i2 = t[(j + 2) % 3];
      const Vec3 a = ch.pos[i1] - ch.pos[i0];
      const Vec3 b = ch.pos[i2] - ch.pos[i0];
      const double la = a.norm(), lb = b.norm();
      const double s = OpenMesh::cross(a, b).norm(), d = OpenMesh::dot(a, b);
      if (p.weights == ParamWeights::MeanValue) {
        // tan(theta/2) = (|a||b| - a.b) / |a x b|, at the corner i0
        const double tan_half = s > 1e-300 ? (la * lb - d) / s : 1.0;
        if (la > 0) w[{i0, i1}] += tan_half / la;
        if (lb > 0) w[{i0, i2}] += tan_half / lb;
      } else {
        // cotangent of the angle at i0 weights the opposite edge i1-i2
        const double cot = s > 1e-300 ? std::max(d / s, 1e-6) : 1e-6;
        w[{i1, i2}] += 0.5 * cot;
        w[{i2, i1}] += 0.5 * cot;
      }
    }
  }
  Eigen::SparseMatrix<double> a(nu, nu);
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  bool analyzed = false;
  auto solve = [&](const std::vector<double>& scale) {
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, 2);
    std::vector<double> diag(nu, 0.0);
    for (const auto& [e, w0] : w) {
      const int i = e.first, j = e.second;
      if (unknown[i] < 0) continue;
      const double wij = w0 * scale[j];
      diag[unknown[i]] += wij;
      if (unknown[j] >= 0) {
        trip.emplace_back(unknown[i], unknown[j], -wij);
      } else {
        rhs(unknown[i], 0) += wij * ch.uv[j][0];
        rhs(unknown[i], 1) += wij * ch.uv[j][1];
      }
    }
    for (int i = 0; i < nu; ++i) trip.emplace_back(i, i, diag[i] > 0 ? diag[i] : 1.0);
    a.setFromTriplets(trip.begin(), trip.end());
    if (!analyzed) lu.analyzePattern(a), analyzed = true;
    lu.factorize(a);
    if (lu.info() != Eigen::Success)
      throw SolverError("parameterize: " + region_name(c, cf) + ": the " + std::to_string(nu) +
                        "-unknown interior system is singular (disconnected interior vertices?)");
    const Eigen::MatrixXd x = lu.solve(rhs);
    if (!x.allFinite()) throw SolverError("parameterize: " + region_name(c, cf) + ": the solve produced NaN");
    for (int i = 0; i < nc; ++i)
      if (unknown[i] >= 0) ch.uv[i] = Vec2(x(unknown[i], 0), x(unknown[i], 1));
  };
  // L2 stretch per triangle (Sander et al. 2001) of the map chart -> surface, and per vertex
  // the surface-area-weighted RMS over its triangles; returns the chart's L2 stretch with the
  // chart area scaled to the surface area
  std::vector<double> vstretch(nc);
  auto stretch = [&]() {
    std::vector<double> num(nc, 0.0), den(nc, 0.0);
    double sum = 0, area3 = 0, area2 = 0;
    for (const auto& t : ch.tris) {
      const Vec2 &p1 = ch.uv[t[0]], &p2 = ch.uv[t[1]], &p3 = ch.uv[t[2]];
      const Vec3 &q1 = ch.pos[t[0]], &q2 = ch.pos[t[1]], &q3 = ch.pos[t[2]];
      const double A = 0.5 * ((p2[0] - p1[0]) * (p3[1] - p1[1]) - (p3[0] - p1[0]) * (p2[1] - p1[1]));
      const double A3 = 0.5 * OpenMesh::cross(q2 - q1, q3 - q1).norm();
      if (!(std::fabs(A) > 0) || !(A3 > 0)) continue;
      const Vec3 Ss = (q1 * (p2[1] - p3[1]) + q2 * (p3[1] - p1[1]) + q3 * (p1[1] - p2[1])) / (2 * A);
      const Vec3 St = (q1 * (p3[0] - p2[0]) + q2 * (p1[0] - p3[0]) + q3 * (p2[0] - p1[0])) / (2 * A);
      const double s2 = 0.5 * (Ss.sqrnorm() + St.sqrnorm());
      sum += s2 * A3;
      area3 += A3;
      area2 += std::fabs(A);
      for (int v : t) num[v] += s2 * A3, den[v] += A3;
    }
    for (int v = 0; v < nc; ++v) vstretch[v] = den[v] > 0 ? std::sqrt(num[v] / den[v]) : 1.0;
    return area3 > 0 ? std::sqrt(sum / area3 * area2 / area3) : 0.0;
  };
  std::vector<double> scale(nc, 1.0);
  solve(scale);
  ch.stretch = stretch();
  if (p.stretch_iterations > 0) {
    std::vector<Vec2> best = ch.uv;
    for (int it = 0; it < p.stretch_iterations; ++it) {
      for (int v = 0; v < nc; ++v) scale[v] /= vstretch[v] > 0 ? vstretch[v] : 1.0;
      solve(scale);
      const double s = stretch();
      if (!(s < ch.stretch)) break;
      ch.stretch = s;
      best = ch.uv;
    }
    ch.uv = best;
  }
}

}  // namespace

RegionChart parameterize_region(const TriMesh& mesh, const Partition& part, const PolyMesh& c, int cf,
                                const ParameterizeParams& p) {
  RegionChart ch;
  ch.coarse_face = cf;
  ch.region = c.face_region.at(cf);
  const int k = int(c.faces[cf].size());
  ch.sides = k;
  ch.corners = chart_polygon(c, cf, p.polygon);
  if (k < 3)
    throw InvalidInput("parameterize: " + region_name(c, cf) + " has " + std::to_string(k) +
                       " corners; the coarse mesh needs >= 3 per face (extract inserts them)");
  if (int(c.face_edges[cf].size()) != k)
    throw InvalidInput("parameterize: " + region_name(c, cf) + " has " + std::to_string(k) + " corners but " +
                       std::to_string(c.face_edges[cf].size()) + " side edges");
  // region faces and local vertex ids
  std::unordered_map<int, int> local;
  auto local_id = [&](int v) {
    auto [it, fresh] = local.emplace(v, int(ch.vertices.size()));
    if (fresh) ch.vertices.push_back(v);
    return it->second;
  };
  for (int f = 0; f < int(part.labels.size()); ++f) {
    if (part.labels[f] != ch.region) continue;
    const auto fv = tri(mesh, f);
    ch.faces.push_back(f);
    ch.tris.push_back({local_id(fv[0]), local_id(fv[1]), local_id(fv[2])});
  }
  if (ch.faces.empty()) throw InvalidInput("parameterize: " + region_name(c, cf) + " has no faces");
  const int nv = int(ch.vertices.size());
  ch.uv.assign(nv, Vec2(0, 0));
  std::vector<char> fixed(nv, 0);
  std::vector<std::array<int, 2>> side_of(nv, {-1, -1});  // polygon sides a boundary vertex lies on
  const std::size_t loop_len = map_boundary(mesh, part, c, cf, local, ch, fixed, side_of);
  const std::map<std::pair<int, int>, int> edge_count = check_disk(c, cf, ch, fixed, loop_len);
  // split the dividing edges: interior edges joining two vertices of one polygon side
  ch.pos.resize(nv);
  for (int i = 0; i < nv; ++i) ch.pos[i] = mesh.point(ch.vertices[i]);
  ch.face_bary.assign(ch.tris.size(), {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)});
  split_dividing_edges(ch, edge_count, fixed, side_of);
  solve_interior(c, cf, fixed, p, ch);
  return ch;
}

std::vector<RegionChart> parameterize(const TriMesh& mesh, const Partition& part, const PolyMesh& c,
                                      const ParameterizeParams& p) {
  if (part.labels.size() != mesh.num_faces())
    throw InvalidInput("parameterize: the partition has " + std::to_string(part.labels.size()) + " labels for " +
                       std::to_string(mesh.num_faces()) + " faces");
  if (c.face_region.size() != c.faces.size() || c.face_edges.size() != c.faces.size())
    throw InvalidInput("parameterize: the coarse mesh has " + std::to_string(c.faces.size()) + " faces but " +
                       std::to_string(c.face_region.size()) + " regions and " + std::to_string(c.face_edges.size()) +
                       " face-edge lists");
  std::vector<RegionChart> out(c.faces.size());
  tbb::parallel_for(std::size_t(0), c.faces.size(), [&](std::size_t f) { out[f] = parameterize_region(mesh, part, c, int(f), p); });
  return out;
}

ChartLocator::ChartLocator(const RegionChart& chart) : chart_(&chart) {
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& q : chart.uv) lo.minimize(q), hi.maximize(q);
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-12});
  n_ = std::clamp(int(std::sqrt(double(chart.tris.size()) / 2.0)) + 1, 1, 1024);
  cell_ = ext / n_ * (1 + 1e-9);
  lo_ = lo;
  std::vector<std::vector<int>> cells(std::size_t(n_) * n_);
  for (int t = 0; t < int(chart.tris.size()); ++t) {
    Vec2 a = chart.uv[chart.tris[t][0]], b = a;
    for (int j = 1; j < 3; ++j) a.minimize(chart.uv[chart.tris[t][j]]), b.maximize(chart.uv[chart.tris[t][j]]);
    const int x0 = std::clamp(int((a[0] - lo_[0]) / cell_), 0, n_ - 1), x1 = std::clamp(int((b[0] - lo_[0]) / cell_), 0, n_ - 1);
    const int y0 = std::clamp(int((a[1] - lo_[1]) / cell_), 0, n_ - 1), y1 = std::clamp(int((b[1] - lo_[1]) / cell_), 0, n_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[std::size_t(y) * n_ + x].push_back(t);
  }
  start_.assign(cells.size() + 1, 0);
  for (std::size_t i = 0; i < cells.size(); ++i) start_[i + 1] = start_[i] + int(cells[i].size());
  items_.reserve(start_.back());
  for (const auto& cl : cells) items_.insert(items_.end(), cl.begin(), cl.end());
}

SurfacePoint ChartLocator::locate(const TriMesh& mesh, const Vec2& uv) const {
  const RegionChart& ch = *chart_;
  auto bary = [&](int t) {
    const Vec2& a = ch.uv[ch.tris[t][0]];
    const Vec2& b = ch.uv[ch.tris[t][1]];
    const Vec2& c = ch.uv[ch.tris[t][2]];
    const double area = cross2(b - a, c - a);
    if (std::fabs(area) < 1e-300) return Vec3(-1e300, -1e300, -1e300);
    const double l1 = cross2(c - b, uv - b) / area, l2 = cross2(a - c, uv - c) / area;
    return Vec3(l1, l2, 1.0 - l1 - l2);
  };
  int best = -1;
  Vec3 best_b;
  double best_min = -1e300;
  auto scan = [&](int cell) {
    for (int i = start_[cell]; i < start_[cell + 1]; ++i) {
      const Vec3 b = bary(items_[i]);
      const double m = std::min({b[0], b[1], b[2]});
      if (m > best_min || (m == best_min && items_[i] < best)) best_min = m, best = items_[i], best_b = b;
    }
  };
  const int cx = std::clamp(int((uv[0] - lo_[0]) / cell_), 0, n_ - 1), cy = std::clamp(int((uv[1] - lo_[1]) / cell_), 0, n_ - 1);
  scan(cy * n_ + cx);
  // outside every triangle of the cell (rounding at the chart border): widen the search
  for (int r = 1; best_min < -1e-9 && r < n_; ++r) {
    for (int y = std::max(0, cy - r); y <= std::min(n_ - 1, cy + r); ++y)
      for (int x = std::max(0, cx - r); x <= std::min(n_ - 1, cx + r); ++x)
        if (std::max(std::abs(x - cx), std::abs(y - cy)) == r) scan(y * n_ + x);
  }
  SurfacePoint sp;
  if (best < 0) throw InvalidInput("parameterize: empty chart of coarse face " + std::to_string(ch.coarse_face));
  Vec3 b(std::max(best_b[0], 0.0), std::max(best_b[1], 0.0), std::max(best_b[2], 0.0));
  const double s = b[0] + b[1] + b[2];
  b = s > 0 ? b / s : Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);
  return ch.surface_point(mesh, best, b);
}

SurfacePoint ChartLocator::locate_hinted(const TriMesh& mesh, const Vec2& uv, int hint) const {
  const RegionChart& ch = *chart_;
  if (hint >= 0 && hint < int(ch.tris.size())) {
    const Vec2& a = ch.uv[ch.tris[hint][0]];
    const Vec2& b = ch.uv[ch.tris[hint][1]];
    const Vec2& c = ch.uv[ch.tris[hint][2]];
    const double area = cross2(b - a, c - a);
    if (std::fabs(area) >= 1e-300) {
      const double l1 = cross2(c - b, uv - b) / area, l2 = cross2(a - c, uv - c) / area, l3 = 1.0 - l1 - l2;
      if (l1 > 1e-12 && l2 > 1e-12 && l3 > 1e-12) {
        return ch.surface_point(mesh, hint, Vec3(l1, l2, l3));
      }
    }
  }
  return locate(mesh, uv);
}

SurfacePoint RegionChart::surface_point(const TriMesh& mesh, int t, const Vec3& b) const {
  SurfacePoint sp;
  sp.v = tri(mesh, faces[t]);
  const auto& fb = face_bary[t];
  sp.b = fb[0] * b[0] + fb[1] * b[1] + fb[2] * b[2];
  sp.tri = t;
  return sp;
}

SurfacePoint chain_point(const RegionChart& ch, int side, double t) {
  const auto& chain = ch.side_chain.at(side);
  const auto& ts = ch.side_t.at(side);
  SurfacePoint sp;
  if (t <= 0) {
    sp.v = {chain.front(), chain.front(), chain.front()};
    sp.b = Vec3(1, 0, 0);
    return sp;
  }
  if (t >= 1) {
    sp.v = {chain.back(), chain.back(), chain.back()};
    sp.b = Vec3(1, 0, 0);
    return sp;
  }
  const std::size_t j = std::upper_bound(ts.begin(), ts.end(), t) - ts.begin();  // ts[j-1] <= t < ts[j]
  const std::size_t i0 = std::min(j, ts.size() - 1) - 1;
  const double span = ts[i0 + 1] - ts[i0];
  const double s = span > 0 ? (t - ts[i0]) / span : 0.0;
  sp.v = {chain[i0], chain[i0 + 1], chain[i0 + 1]};
  sp.b = Vec3(1.0 - s, s, 0.0);
  return sp;
}

}  // namespace patina
