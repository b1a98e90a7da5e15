// resample: the M_H0 quads laid out in their coarse faces' chart polygons, and the balancing
// of that layout (balance_layout: resample_internal.h).
#include "nodes/multires/resample_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <Eigen/SparseCholesky>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

namespace resample_detail {

void balance_layout(const TriMesh& mesh, const std::vector<RegionChart>& charts,
                    const std::vector<std::unique_ptr<ChartLocator>>& locators, const QuadMesh& quads, int sweeps,
                    double step, std::vector<std::array<Vec2, 4>>& cuv) {
  const int nq = int(quads.faces.size()), nv = int(quads.points.size());
  std::vector<std::vector<std::pair<int, int>>> inc(nv);
  for (int f = 0; f < nq; ++f)
    for (int j = 0; j < 4; ++j) inc[quads.faces[f][j]].push_back({f, j});
  std::vector<std::vector<int>> free_of(charts.size());
  for (int v = 0; v < nv; ++v) {
    if (inc[v].empty()) continue;
    const int c = quads.face_coarse[inc[v][0].first];
    bool ok = c >= 0 && c < int(charts.size());
    for (const auto& [f, j] : inc[v]) ok = ok && quads.face_coarse[f] == c;
    if (ok && inside_chart(charts[c], cuv[inc[v][0].first][inc[v][0].second])) free_of[c].push_back(v);
  }
  std::vector<double> sigma(nq);
  for (int f = 0; f < nq; ++f) sigma[f] = cross2(cuv[f][2] - cuv[f][0], cuv[f][3] - cuv[f][1]) >= 0 ? 1.0 : -1.0;
  tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t c) {
    if (free_of[c].empty()) return;
    const RegionChart& ch = charts[c];
    const ChartLocator& loc = *locators[c];
    auto convex = [&](int f) {
      const auto& q = cuv[f];
      for (int j = 0; j < 4; ++j)
        if (!(sigma[f] * cross2(q[(j + 1) % 4] - q[j], q[(j + 3) % 4] - q[j]) > 0)) return false;
      return true;
    };
    auto surface_area = [&](int f) {
      const auto& q = cuv[f];
      Vec3 x[3][3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double s = 0.5 * a, t = 0.5 * b;
          const Vec2 u = q[0] * ((1 - s) * (1 - t)) + q[1] * (s * (1 - t)) + q[2] * (s * t) + q[3] * ((1 - s) * t);
          x[a][b] = loc.locate(mesh, u).position(mesh);
        }
      double A = 0;
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          A += 0.5 * OpenMesh::cross(x[a + 1][b + 1] - x[a][b], x[a][b + 1] - x[a + 1][b]).norm();
      return A;
    };
    for (int it = 0; it < sweeps; ++it)
      for (int v : free_of[c]) {
        Vec2 target(0, 0);
        double wsum = 0;
        const Vec2 old = cuv[inc[v][0].first][inc[v][0].second];
        for (const auto& [f, j] : inc[v]) {
          const auto& q = cuv[f];
          const double a = 0.5 * std::abs(cross2(q[2] - q[0], q[3] - q[1]));
          if (!(a > 0)) continue;
          const double A = surface_area(f);
          const double w = A * A / a;
          target += (q[0] + q[1] + q[2] + q[3]) * (0.25 * w);
          wsum += w;
        }
        if (!(wsum > 0)) continue;
        Vec2 du = (target / wsum - old) * step;
        for (int s = 0; s < 5; ++s, du *= 0.5) {
          const Vec2 nu = old + du;
          if (!inside_chart(ch, nu)) continue;
          for (const auto& [f, j] : inc[v]) cuv[f][j] = nu;
          bool ok = true;
          for (const auto& [f, j] : inc[v]) ok = ok && convex(f);
          if (ok) break;
          for (const auto& [f, j] : inc[v]) cuv[f][j] = old;
        }
      }
  });
}

}  // namespace resample_detail

using resample_detail::EdgeKey;
using resample_detail::key;

namespace {

// The adjacency of the M_H0 quads that the layout of every coarse face reads.
struct PatchTopology {
  std::map<EdgeKey, std::vector<int>> edge_faces;   // M_H0 edge -> its quads
  std::vector<std::vector<int>> coarse_edge_faces;  // coarse edge -> coarse faces
  std::vector<std::vector<int>> patch;              // coarse face -> its M_H0 quads
  std::vector<char> fan;                            // coarse face split with new vertices (below)
};

PatchTopology patch_topology(const PolyMesh& c, const QuadMesh& q) {
  PatchTopology t;
  const int nf = int(q.faces.size());
  if (int(q.face_coarse.size()) != nf)
    throw InvalidInput("resample: M_H0 has " + std::to_string(nf) + " quads but " +
                       std::to_string(q.face_coarse.size()) + " face_coarse entries");
  auto& edge_faces = t.edge_faces;
  for (int f = 0; f < nf; ++f) {
    const int cf = q.face_coarse[f];
    if (cf < 0 || cf >= int(c.faces.size()))
      throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " lies in coarse face " + std::to_string(cf) +
                         ", outside [0, " + std::to_string(c.faces.size()) + ")");
    for (int j = 0; j < 4; ++j) {
      const int v = q.faces[f][j];
      if (v < 0 || v >= int(q.points.size()))
        throw InvalidInput("resample: M_H0 quad " + std::to_string(f) + " has vertex id " + std::to_string(v) +
                           " outside [0, " + std::to_string(q.points.size()) + ")");
      edge_faces[key(v, q.faces[f][(j + 1) % 4])].push_back(f);
    }
  }
  // coarse edge -> coarse faces
  auto& coarse_edge_faces = t.coarse_edge_faces;
  coarse_edge_faces.resize(c.edges.size());
  for (int cf = 0; cf < int(c.faces.size()); ++cf)
    for (int e : c.face_edges[cf])
      if (e >= 0 && e < int(c.edges.size())) coarse_edge_faces[e].push_back(cf);
  auto& patch = t.patch;
  patch.resize(c.faces.size());
  for (int f = 0; f < nf; ++f) patch[q.face_coarse[f]].push_back(f);
  // coarse faces quadrangulate split with new vertices, as a fan around a centre or a ring
  // around an inner polygon (a split face with a vertex after the coarse ones), keep the Tutte
  // layout below: measured against their straight-edged split, it spreads the spokes more
  // evenly (docs/resample.md)
  auto& fan = t.fan;
  fan.assign(c.faces.size(), 0);
  for (std::size_t sf = 0; sf < q.split_faces.size() && sf < q.split_face_coarse.size(); ++sf)
    for (int v : q.split_faces[sf])
      if (v >= int(c.points.size()) && q.split_face_coarse[sf] >= 0 && q.split_face_coarse[sf] < int(c.faces.size()))
        fan[q.split_face_coarse[sf]] = 1;
  return t;
}

// The boundary of coarse face cf's patch: its 2 k vertices in order (the patch on the left) and,
// for each, the coarse face across the boundary edge starting there.
struct PatchBoundary {
  std::vector<int> loop;
  std::map<int, int> across;  // start vertex -> coarse face on the other side (-1: mesh boundary)
};

PatchBoundary patch_boundary(const QuadMesh& q, PatchTopology& t, int cf, int k, const std::string& where) {
  auto& edge_faces = t.edge_faces;
  const auto& patch = t.patch;
  PatchBoundary pb;
  auto& across = pb.across;
  // directed boundary edges of the patch (the patch on the left)
  std::map<int, int> next;
  for (int f : patch[cf])
    for (int j = 0; j < 4; ++j) {
      const int a = q.faces[f][j], b = q.faces[f][(j + 1) % 4];
      const auto& ef = edge_faces[key(a, b)];
      int other = -1;
      bool inside = false;
      for (int g : ef)
        if (g != f) {
          if (q.face_coarse[g] == cf) inside = true;
          else other = q.face_coarse[g];
        }
      if (inside) continue;
      if (!next.emplace(a, b).second)
        throw InvalidInput(where + " do not form a disk: vertex " + std::to_string(a) +
                           " appears twice on their boundary");
      across[a] = other;
    }
  if (int(next.size()) != 2 * k)
    throw InvalidInput(where + " have " + std::to_string(next.size()) + " boundary edges; a " + std::to_string(k) +
                       "-sided coarse face needs " + std::to_string(2 * k) + " (two per side)");
  auto& loop = pb.loop;
  loop.push_back(next.begin()->first);
  while (int(loop.size()) < 2 * k) {
    auto it = next.find(loop.back());
    if (it == next.end() || it->second == loop.front())
      throw InvalidInput(where + ": their boundary is not a single loop");
    loop.push_back(it->second);
  }
  if (next[loop.back()] != loop.front()) throw InvalidInput(where + ": their boundary is not a single loop");
  return pb;
}

// what each side of coarse face cf borders: the coarse face across it (cf itself for a side
// the face meets twice, -1: mesh boundary)
std::vector<int> side_neighbours(const PolyMesh& c, const PatchTopology& t, int cf, int k, const std::string& where) {
  const auto& coarse_edge_faces = t.coarse_edge_faces;
  std::vector<int> side_other(k, -1);
  for (int i = 0; i < k; ++i) {
    const int e = c.face_edges[cf][i];
    if (e < 0 || e >= int(c.edges.size())) throw InvalidInput(where + ": side edge id out of range");
    int other = -1;
    int self = 0;
    for (int g : coarse_edge_faces[e]) {
      if (g == cf) ++self;
      else other = g;
    }
    if (self > 1 && other < 0) other = cf;
    side_other[i] = other;
  }
  return side_other;
}

// The cyclic shift that puts corner 0 on the loop: neighbours must match side by side;
// among matching shifts, the one whose corners are nearest M_B's corners.
int loop_shift(const PolyMesh& c, const QuadMesh& q, int cf, int k, PatchBoundary& pb, const std::vector<int>& side_other,
               const std::string& where) {
  const auto& loop = pb.loop;
  auto& across = pb.across;
  int best = -1;
  double best_cost = 1e300;
  for (int s = 0; s < 2 * k; ++s) {
    bool ok = true;
    double cost = 0;
    for (int i = 0; i < k && ok; ++i) {
      const int v0 = loop[(s + 2 * i) % (2 * k)], v1 = loop[(s + 2 * i + 1) % (2 * k)];
      ok = across[v0] == side_other[i] && across[v1] == side_other[i];
      cost += (q.points[v0] - c.points[c.faces[cf][i]]).sqrnorm();
    }
    if (ok && cost < best_cost) best_cost = cost, best = s;
  }
  if (best < 0)
    throw InvalidInput(where + ": their boundary does not follow the coarse face's sides (neighbouring coarse "
                       "faces do not match); check face_coarse and the orientation of M_H0");
  return best;
}

// Boundary on the k-gon, interior by a uniform (Tutte) embedding: sets uv of the patch's
// vertices and out of its quads (`local`: all -1, and so again on return).
void tutte_layout(const QuadMesh& q, const std::vector<int>& patch, const std::vector<int>& loop, int best, int k,
                  const std::vector<Vec2>& poly, const std::string& where, std::vector<Vec2>& uv, std::vector<int>& local,
                  std::vector<std::array<Vec2, 4>>& out) {
  std::vector<int> verts;
  for (int f : patch)
    for (int v : q.faces[f])
      if (local[v] < 0) local[v] = int(verts.size()), verts.push_back(v);
  std::vector<char> fixed(verts.size(), 0);
  for (int i = 0; i < k; ++i) {
    const int v0 = loop[(best + 2 * i) % (2 * k)], v1 = loop[(best + 2 * i + 1) % (2 * k)];
    uv[v0] = poly[i];
    uv[v1] = (poly[i] + poly[(i + 1) % k]) * 0.5;
    fixed[local[v0]] = fixed[local[v1]] = 1;
  }
  std::vector<int> unknown(verts.size(), -1);
  int nu = 0;
  for (std::size_t i = 0; i < verts.size(); ++i)
    if (!fixed[i]) unknown[i] = nu++;
  if (nu > 0) {
    std::map<EdgeKey, int> pe;
    for (int f : patch)
      for (int j = 0; j < 4; ++j) pe[key(local[q.faces[f][j]], local[q.faces[f][(j + 1) % 4]])] = 1;
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, 2);
    std::vector<double> deg(nu, 0);
    auto add = [&](int i, int j) {
      if (unknown[i] < 0) return;
      deg[unknown[i]] += 1;
      if (unknown[j] >= 0) trip.emplace_back(unknown[i], unknown[j], -1.0);
      else rhs(unknown[i], 0) += uv[verts[j]][0], rhs(unknown[i], 1) += uv[verts[j]][1];
    };
    for (const auto& [e, one] : pe) add(e.first, e.second), add(e.second, e.first);
    for (int i = 0; i < nu; ++i) trip.emplace_back(i, i, deg[i] > 0 ? deg[i] : 1.0);
    Eigen::SparseMatrix<double> a(nu, nu);
    a.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
    const Eigen::MatrixXd x = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !x.allFinite())
      throw SolverError(where + ": the layout of their interior vertices failed");
    for (std::size_t i = 0; i < verts.size(); ++i)
      if (unknown[i] >= 0) uv[verts[i]] = Vec2(x(unknown[i], 0), x(unknown[i], 1));
  }
  for (int f : patch)
    for (int j = 0; j < 4; ++j) out[f][j] = uv[q.faces[f][j]];
  for (int v : verts) local[v] = -1;
}

// The layout of coarse face cf's quads from where quadrangulate recorded each M_H0 vertex on M_B
// (the straight-edged split of the k-gon) into out, when every location resolves.
void recorded_layout(const PolyMesh& c, const QuadMesh& q, int cf, int k, const std::vector<Vec2>& poly,
                     const std::vector<int>& patch, std::vector<std::array<Vec2, 4>>& out) {
  bool ok = true;
  std::vector<std::array<Vec2, 4>> loc(patch.size());
  for (std::size_t pf = 0; pf < patch.size() && ok; ++pf)
    for (int j = 0; j < 4 && ok; ++j) {
      const auto& L = q.vertex_location[q.faces[patch[pf]][j]];
      const auto& corners = c.faces[cf];
      if (L.kind == QuadVertexLocation::Kind::Corner) {
        const auto it = std::find(corners.begin(), corners.end(), L.id);
        ok = it != corners.end() && std::count(corners.begin(), corners.end(), L.id) == 1;
        if (ok) loc[pf][j] = poly[int(it - corners.begin())];
      } else if (L.kind == QuadVertexLocation::Kind::Edge) {
        const auto& fe = c.face_edges[cf];
        const auto it = std::find(fe.begin(), fe.end(), L.id);
        ok = it != fe.end() && std::count(fe.begin(), fe.end(), L.id) == 1 && L.id < int(c.edges.size());
        if (ok) {
          const int i = int(it - fe.begin());
          const bool fwd = c.edges[L.id].v0 == corners[i];
          const double t = fwd ? L.weight[0] : 1.0 - L.weight[0];
          loc[pf][j] = poly[i] * (1.0 - t) + poly[(i + 1) % k] * t;
        }
      } else {
        ok = L.id == cf;
        Vec2 u(0, 0);
        double wsum = 0;
        for (int m = 0; m < kLocationCorners && ok; ++m) {
          if (L.corner[m] < 0) continue;
          ok = L.corner[m] < k;
          u += poly[L.corner[m]] * L.weight[m];
          wsum += L.weight[m];
        }
        ok = ok && std::fabs(wsum - 1.0) < 1e-9;
        loc[pf][j] = u;
      }
    }
  if (ok)
    for (std::size_t pf = 0; pf < patch.size(); ++pf) out[patch[pf]] = loc[pf];
}

}  // namespace

std::vector<std::array<Vec2, 4>> layout_quads_in_charts(const PolyMesh& c, const QuadMesh& q, ChartPolygon polygon) {
  const int nf = int(q.faces.size());
  PatchTopology t = patch_topology(c, q);
  std::vector<std::array<Vec2, 4>> out(nf);
  std::vector<Vec2> uv(q.points.size());
  std::vector<int> local(q.points.size(), -1);
  for (int cf = 0; cf < int(c.faces.size()); ++cf) {
    const int k = int(c.faces[cf].size());
    const std::vector<Vec2> poly = chart_polygon(c, cf, polygon);
    const std::string where = "resample: the M_H0 quads of coarse face " + std::to_string(cf);
    if (t.patch[cf].empty()) throw InvalidInput(where + ": there are none (face_coarse never names it)");
    PatchBoundary pb = patch_boundary(q, t, cf, k, where);
    const std::vector<int> side_other = side_neighbours(c, t, cf, k, where);
    const int best = loop_shift(c, q, cf, k, pb, side_other, where);
    tutte_layout(q, t.patch[cf], pb.loop, best, k, poly, where, uv, local, out);
    // where quadrangulate recorded each M_H0 vertex on M_B, use that layout instead (the
    // straight-edged split of the k-gon); the Tutte layout above stays as the check of the
    // patch structure and as the fallback for a face whose locations do not resolve
    if (q.vertex_location.size() == q.points.size() && !t.fan[cf]) recorded_layout(c, q, cf, k, poly, t.patch[cf], out);
  }
  return out;
}

}  // namespace patina
