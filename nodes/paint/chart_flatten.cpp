#include "nodes/paint/chart_flatten.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

Vec3 chart_height_direction(const MeshArrays& m, const std::vector<int>& faces) {
  Vec3 s(0, 0, 0);
  double total = 0;
  int biggest = faces.front();
  for (int f : faces) {
    s += m.normals[f] * m.areas[f];
    total += m.areas[f];
    if (m.areas[f] > m.areas[biggest]) biggest = f;
  }
  double len = s.norm();
  if (len <= 1e-9 * total || len == 0) return m.normals[biggest];
  return s / len;
}

namespace {

double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
double signed_area(const std::array<Vec2, 3>& t) { return 0.5 * cross2(t[1] - t[0], t[2] - t[0]); }

void build_adjacency(MeshArrays& m) {
  struct HalfEdge {
    int a, b, face, k;
  };
  std::vector<HalfEdge> he;
  he.reserve(m.faces.size() * 3);
  for (int f = 0; f < int(m.faces.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      he.push_back({std::min(a, b), std::max(a, b), f, k});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.a, x.b, x.face, x.k) < std::tie(y.a, y.b, y.face, y.k);
  });
  m.adjacent.assign(m.faces.size(), {-1, -1, -1});
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].a == he[i].a && he[j].b == he[i].b) ++j;
    if (j - i == 2) {  // manifold edge; boundary and non-manifold edges stay cuts
      m.adjacent[he[i].face][he[i].k] = he[i + 1].face;
      m.adjacent[he[i + 1].face][he[i + 1].k] = he[i].face;
    }
    i = j;
  }
}

void compute_face_data(MeshArrays& m) {
  m.normals.resize(m.faces.size());
  m.areas.resize(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& t = m.faces[f];
    Vec3 n = OpenMesh::cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]);
    double len = n.norm();
    m.areas[f] = 0.5 * len;
    m.normals[f] = len > 0 ? Vec3(n / len) : Vec3(0, 0, 0);
  }
}

// Orthonormal (a, b) with a x b = h.
void frame(const Vec3& h, Vec3& a, Vec3& b) {
  Vec3 e(1, 0, 0);
  if (std::abs(h[0]) > std::abs(h[1]) && std::abs(h[0]) > std::abs(h[2])) e = Vec3(0, 1, 0);
  if (std::abs(h[2]) < std::abs(h[0]) && std::abs(h[2]) < std::abs(h[1])) e = Vec3(0, 0, 1);
  a = OpenMesh::cross(e, h);
  a.normalize();
  b = OpenMesh::cross(h, a);
}

bool contains(const std::vector<int>& sorted, int v) {
  return std::binary_search(sorted.begin(), sorted.end(), v);
}

// Edge-connected components of `faces` (sorted), in order of their smallest face.
std::vector<std::vector<int>> components(const MeshArrays& m, const std::vector<int>& faces) {
  std::vector<std::vector<int>> out;
  std::vector<char> seen(faces.size(), 0);
  std::vector<int> stack;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (seen[i]) continue;
    std::vector<int> comp;
    seen[i] = 1;
    stack.assign(1, faces[i]);
    while (!stack.empty()) {
      int f = stack.back();
      stack.pop_back();
      comp.push_back(f);
      for (int g : m.adjacent[f]) {
        if (g < 0) continue;
        auto it = std::lower_bound(faces.begin(), faces.end(), g);
        if (it == faces.end() || *it != g) continue;
        std::size_t gi = std::size_t(it - faces.begin());
        if (!seen[gi]) {
          seen[gi] = 1;
          stack.push_back(g);
        }
      }
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(std::move(comp));
  }
  return out;
}


FlatChart project(const MeshArrays& m, const std::vector<int>& faces, const Vec3& h, int region) {
  FlatChart c;
  c.region = region;
  c.normal = h;
  c.faces = faces;
  Vec3 a, b;
  frame(h, a, b);
  c.uv.resize(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.points[m.faces[faces[i]][k]];
      c.uv[i][k] = Vec2(OpenMesh::dot(p, a), OpenMesh::dot(p, b));
    }
    c.area_3d += m.areas[faces[i]];
  }
  return c;
}


// LSCM (Levy et al. 2002) with two pinned vertices taken from the projection; true if solved.
bool relax_lscm(const MeshArrays& m, FlatChart& c) {
  const int nf = int(c.faces.size());
  if (nf < 2) return false;
  std::vector<int> verts;
  for (int f : c.faces)
    for (int v : m.faces[f]) verts.push_back(v);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  const int nv = int(verts.size());
  auto local = [&](int v) { return int(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin()); };
  std::vector<Vec2> proj(nv);
  for (int i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) proj[local(m.faces[c.faces[i]][k])] = c.uv[i][k];
  // pins: extreme vertices along the projection's longest bbox axis
  Vec2 lo = proj[0], hi = proj[0];
  for (const auto& p : proj) lo.minimize(p), hi.maximize(p);
  int axis = (hi[0] - lo[0]) >= (hi[1] - lo[1]) ? 0 : 1;
  int p0 = 0, p1 = 0;
  for (int i = 0; i < nv; ++i) {
    if (proj[i][axis] < proj[p0][axis]) p0 = i;
    if (proj[i][axis] > proj[p1][axis]) p1 = i;
  }
  if (p0 == p1) return false;
  // unknown index of vertex i: u -> 2*free(i), v -> 2*free(i)+1
  std::vector<int> free_id(nv, -1);
  int nfree = 0;
  for (int i = 0; i < nv; ++i)
    if (i != p0 && i != p1) free_id[i] = nfree++;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(std::size_t(nf) * 12);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * nf);
  for (int i = 0; i < nf; ++i) {
    const auto& t = m.faces[c.faces[i]];
    Vec3 p[3] = {m.points[t[0]], m.points[t[1]], m.points[t[2]]};
    Vec3 e1 = p[1] - p[0];
    double l = e1.norm();
    double area2 = 2 * m.areas[c.faces[i]];
    if (l <= 0 || area2 <= 0) continue;
    e1 /= l;
    Vec3 e2 = OpenMesh::cross(m.normals[c.faces[i]], e1);
    double x[3], y[3];
    for (int k = 0; k < 3; ++k) x[k] = OpenMesh::dot(p[k] - p[0], e1), y[k] = OpenMesh::dot(p[k] - p[0], e2);
    const double s = 1.0 / std::sqrt(area2);
    for (int k = 0; k < 3; ++k) {
      const double wr = (x[(k + 2) % 3] - x[(k + 1) % 3]) * s;
      const double wi = (y[(k + 2) % 3] - y[(k + 1) % 3]) * s;
      const int v = local(t[k]);
      // real row: wr*u - wi*v ; imaginary row: wi*u + wr*v
      if (free_id[v] >= 0) {
        trip.emplace_back(2 * i, 2 * free_id[v], wr);
        trip.emplace_back(2 * i, 2 * free_id[v] + 1, -wi);
        trip.emplace_back(2 * i + 1, 2 * free_id[v], wi);
        trip.emplace_back(2 * i + 1, 2 * free_id[v] + 1, wr);
      } else {
        const Vec2& q = proj[v];
        rhs[2 * i] -= wr * q[0] - wi * q[1];
        rhs[2 * i + 1] -= wi * q[0] + wr * q[1];
      }
    }
  }
  Eigen::SparseMatrix<double> A(2 * nf, 2 * nfree);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::VectorXd Atb = A.transpose() * rhs;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(AtA);
  if (solver.info() != Eigen::Success) return false;
  Eigen::VectorXd x = solver.solve(Atb);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
  std::vector<Vec2> uv(nv);
  for (int i = 0; i < nv; ++i)
    uv[i] = free_id[i] >= 0 ? Vec2(x[2 * free_id[i]], x[2 * free_id[i] + 1]) : proj[i];
  FlatChart r = c;
  double area_uv = 0;
  for (int i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) r.uv[i][k] = uv[local(m.faces[c.faces[i]][k])];
    area_uv += signed_area(r.uv[i]);
  }
  if (!(area_uv > 0)) return false;
  // keep surface area: one texels-per-unit scale for all charts
  const double scale = std::sqrt(c.area_3d / area_uv);
  for (auto& t : r.uv)
    for (auto& q : t) q *= scale;
  r.relaxed = true;
  std::swap(c, r);
  return true;
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double o1 = cross2(b - a, c - a), o2 = cross2(b - a, d - a);
  const double o3 = cross2(d - c, a - c), o4 = cross2(d - c, b - c);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r, double o) {  // r on segment pq?
    return o == 0 && std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) &&
           std::min(p[1], q[1]) <= r[1] && r[1] <= std::max(p[1], q[1]);
  };
  return on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4);
}

// The projection of `faces` along h, relaxed by LSCM when asked and the relaxed layout is
// injective and squeezes no face badly. False (c.faces = faces) when the projection is not
// injective.
bool project_and_relax(const MeshArrays& m, std::vector<int> faces, const Vec3& h, int region, ChartRelax relax,
                       FlatChart& c, std::string* why) {
  c = project(m, faces, h, region);
  const double min_area = 1e-9 * c.area_3d / faces.size();
  if (!chart_is_injective(m, c, min_area, why)) return false;
  if (relax == ChartRelax::Lscm) {
    FlatChart relaxed = c;
    if (relax_lscm(m, relaxed)) {
      bool ok = chart_is_injective(m, relaxed, min_area);
      for (std::size_t i = 0; ok && i < relaxed.faces.size(); ++i)
        ok = signed_area(relaxed.uv[i]) >= 0.05 * m.areas[relaxed.faces[i]];
      if (ok) c = std::move(relaxed);
    }
  }
  return true;
}

}  // namespace

std::array<std::vector<int>, 2> bisect_faces(const MeshArrays& m, const std::vector<int>& faces) {
  auto centroid = [&](int f) {
    const auto& t = m.faces[f];
    return (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
  };
  auto farthest = [&](const Vec3& from) {
    int best = faces.front();
    double bd = -1;
    for (int f : faces) {
      double d = (centroid(f) - from).sqrnorm();
      if (d > bd) bd = d, best = f;
    }
    return best;
  };
  int s0 = farthest(centroid(faces.front()));
  int s1 = farthest(centroid(s0));
  std::vector<int> owner(faces.size(), -1);
  auto index = [&](int f) { return int(std::lower_bound(faces.begin(), faces.end(), f) - faces.begin()); };
  std::vector<int> queue = {s0, s1};
  owner[index(s0)] = 0;
  owner[index(s1)] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    int f = queue[q];
    int o = owner[index(f)];
    for (int g : m.adjacent[f]) {
      if (g < 0 || !contains(faces, g)) continue;
      int gi = index(g);
      if (owner[gi] < 0) {
        owner[gi] = o;
        queue.push_back(g);
      }
    }
  }
  std::array<std::vector<int>, 2> out;
  for (std::size_t i = 0; i < faces.size(); ++i) out[owner[i] == 1 ? 1 : 0].push_back(faces[i]);
  return out;
}

bool flatten_whole_chart(const MeshArrays& m, const std::vector<int>& faces, const ChartFlattenParams& p,
                         FlatChart& chart, std::string* why) {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (faces.empty()) return fail("no faces");
  if (!std::is_sorted(faces.begin(), faces.end()) || faces.front() < 0 || faces.back() >= int(m.faces.size()))
    throw InvalidInput("flatten_whole_chart: faces must be sorted mesh face ids");
  double mean_area = 0;
  for (double a : m.areas) mean_area += a;
  mean_area /= double(m.faces.size());
  const Vec3 h = chart_height_direction(m, faces);
  for (int f : faces) {
    if (!(m.areas[f] > 1e-12 * mean_area)) return fail("face " + std::to_string(f) + " is degenerate");
    if (OpenMesh::dot(m.normals[f], h) < p.min_cos)
      return fail("face " + std::to_string(f) + " has n.h = " + std::to_string(OpenMesh::dot(m.normals[f], h)) +
                  " below min_cos");
  }
  if (components(m, faces).size() != 1) return fail("faces are not edge-connected");
  return project_and_relax(m, faces, h, -1, p.relax, chart, why);
}

MeshArrays MeshArrays::from(std::vector<Vec3> points, std::vector<std::array<int, 3>> faces) {
  MeshArrays m;
  m.points = std::move(points);
  m.faces = std::move(faces);
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int v : m.faces[f])
      if (v < 0 || v >= int(m.points.size()))
        throw InvalidInput("face " + std::to_string(f) + " references vertex " + std::to_string(v) +
                           " of " + std::to_string(m.points.size()));
  compute_face_data(m);
  build_adjacency(m);
  return m;
}

MeshArrays MeshArrays::from(const TriMesh& mesh) {
  std::vector<Vec3> points(mesh.mesh.n_vertices());
  for (auto v : mesh.mesh.vertices()) points[v.idx()] = mesh.mesh.point(v);
  std::vector<std::array<int, 3>> faces(mesh.mesh.n_faces());
  for (auto f : mesh.mesh.faces()) {
    if (mesh.mesh.valence(f) != 3)
      throw InvalidInput(mesh.source_name + ": face " + std::to_string(f.idx()) + " has " +
                         std::to_string(mesh.mesh.valence(f)) + " vertices; the atlas needs a triangle mesh");
    faces[f.idx()] = mesh.face_vertices(f.idx());  // stored order: corner_uvs follow it
  }
  return from(std::move(points), std::move(faces));
}

bool chart_is_injective(const MeshArrays& m, const FlatChart& c, double min_area, std::string* why) {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  std::vector<int> verts;
  for (int f : c.faces)
    for (int v : m.faces[f]) verts.push_back(v);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto local = [&](int v) { return std::size_t(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin()); };
  std::vector<double> angle(verts.size(), 0.0);
  std::vector<char> on_boundary(verts.size(), 0);
  struct Seg {
    Vec2 a, b;
    int va, vb;
  };
  std::vector<Seg> segs;
  for (std::size_t i = 0; i < c.faces.size(); ++i) {
    const auto& t = c.uv[i];
    if (!(signed_area(t) > min_area))
      return fail("face " + std::to_string(c.faces[i]) + " flipped or degenerate (area " +
                  std::to_string(signed_area(t)) + ")");
    const int f = c.faces[i];
    for (int k = 0; k < 3; ++k) {
      Vec2 e1 = t[(k + 1) % 3] - t[k], e2 = t[(k + 2) % 3] - t[k];
      angle[local(m.faces[f][k])] += std::atan2(cross2(e1, e2), OpenMesh::dot(e1, e2));
      int g = m.adjacent[f][k];
      if (g < 0 || !contains(c.faces, g)) {
        int va = m.faces[f][k], vb = m.faces[f][(k + 1) % 3];
        on_boundary[local(va)] = on_boundary[local(vb)] = 1;
        segs.push_back({t[k], t[(k + 1) % 3], va, vb});
      }
    }
  }
  const double two_pi = 2 * M_PI;
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (on_boundary[i] ? angle[i] >= two_pi - 1e-9 : angle[i] > two_pi + 1e-6)
      return fail("vertex " + std::to_string(verts[i]) + " is wound over itself (angle sum " +
                  std::to_string(angle[i]) + ")");
  }
  if (segs.size() < 4) return true;
  // uniform grid over the boundary segments
  Vec2 lo = segs[0].a, hi = segs[0].a;
  double len = 0;
  for (const auto& s : segs) {
    lo.minimize(s.a), lo.minimize(s.b), hi.maximize(s.a), hi.maximize(s.b);
    len += (s.b - s.a).norm();
  }
  const double cell = std::max(len / segs.size(), 1e-300);
  const int gx = std::clamp(int((hi[0] - lo[0]) / cell) + 1, 1, 2048);
  const int gy = std::clamp(int((hi[1] - lo[1]) / cell) + 1, 1, 2048);
  const double sx = gx / std::max(hi[0] - lo[0], 1e-300), sy = gy / std::max(hi[1] - lo[1], 1e-300);
  std::vector<std::pair<int, int>> cells;  // (cell, segment)
  for (int i = 0; i < int(segs.size()); ++i) {
    const auto& s = segs[i];
    int x0 = std::clamp(int((std::min(s.a[0], s.b[0]) - lo[0]) * sx), 0, gx - 1);
    int x1 = std::clamp(int((std::max(s.a[0], s.b[0]) - lo[0]) * sx), 0, gx - 1);
    int y0 = std::clamp(int((std::min(s.a[1], s.b[1]) - lo[1]) * sy), 0, gy - 1);
    int y1 = std::clamp(int((std::max(s.a[1], s.b[1]) - lo[1]) * sy), 0, gy - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells.emplace_back(y * gx + x, i);
  }
  std::sort(cells.begin(), cells.end());
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j < cells.size() && cells[j].first == cells[i].first) ++j;
    for (std::size_t p = i; p < j; ++p)
      for (std::size_t q = p + 1; q < j; ++q) {
        const Seg& s = segs[cells[p].second];
        const Seg& t = segs[cells[q].second];
        if (s.va == t.va || s.va == t.vb || s.vb == t.va || s.vb == t.vb) continue;
        if (segments_cross(s.a, s.b, t.a, t.b))
          return fail("boundary edges " + std::to_string(s.va) + "-" + std::to_string(s.vb) + " and " +
                      std::to_string(t.va) + "-" + std::to_string(t.vb) + " cross");
      }
    i = j;
  }
  return true;
}

std::vector<FlatChart> flatten_charts(const MeshArrays& m, const std::vector<int>& labels,
                                      const ChartFlattenParams& p) {
  const int nf = int(m.faces.size());
  if (nf == 0) throw InvalidInput("atlas: the mesh has no faces");
  if (int(labels.size()) != nf)
    throw InvalidInput("atlas: partition has " + std::to_string(labels.size()) + " labels for " +
                       std::to_string(nf) + " faces; the partition must come from the same mesh");
  if (!(p.min_cos > 0 && p.min_cos < 1))
    throw InvalidInput("atlas: min_cos must be in (0, 1), got " + std::to_string(p.min_cos));
  int nregions = 0;
  for (int f = 0; f < nf; ++f) {
    if (labels[f] < 0)
      throw InvalidInput("atlas: face " + std::to_string(f) + " has no region (label " +
                         std::to_string(labels[f]) + "); every face must be labeled");
    nregions = std::max(nregions, labels[f] + 1);
  }
  std::vector<std::vector<int>> region_faces(nregions);
  for (int f = 0; f < nf; ++f) region_faces[labels[f]].push_back(f);
  double mean_area = 0;
  for (double a : m.areas) mean_area += a;
  mean_area /= nf;
  const double degenerate_area = 1e-12 * mean_area;

  std::vector<std::vector<FlatChart>> per_region(nregions);
  auto run_region = [&](int r) {
    std::vector<FlatChart>& out = per_region[r];
    std::vector<int> regular;
    for (int f : region_faces[r]) {
      if (m.areas[f] > degenerate_area) {
        regular.push_back(f);
        continue;
      }
      // a degenerate input face cannot be mapped injectively: it gets a small right triangle
      // of its own (documented in docs/atlas.md)
      FlatChart c;
      c.region = r;
      c.faces = {f};
      const double l = std::sqrt(mean_area);
      c.uv = {{Vec2(0, 0), Vec2(l, 0), Vec2(0, l)}};
      c.area_3d = m.areas[f];
      out.push_back(std::move(c));
    }
    if (regular.empty()) return;
    std::vector<std::vector<int>> work = components(m, regular);
    std::reverse(work.begin(), work.end());
    while (!work.empty()) {
      std::vector<int> faces = std::move(work.back());
      work.pop_back();
      Vec3 h = chart_height_direction(m, faces);
      int seed = faces.front();
      for (int f : faces)
        if (OpenMesh::dot(m.normals[f], h) > OpenMesh::dot(m.normals[seed], h)) seed = f;
      if (OpenMesh::dot(m.normals[seed], h) < p.min_cos) h = m.normals[seed];
      std::vector<int> good;
      for (int f : faces)
        if (OpenMesh::dot(m.normals[f], h) >= p.min_cos) good.push_back(f);
      std::vector<int> piece;
      if (good.size() == faces.size()) {
        piece = faces;
      } else {
        // grow the piece holding the seed; what is left is processed on its own
        for (auto& comp : components(m, good))
          if (contains(comp, seed)) piece = std::move(comp);
        std::vector<int> rest;
        std::set_difference(faces.begin(), faces.end(), piece.begin(), piece.end(), std::back_inserter(rest));
        auto comps = components(m, rest);
        for (auto it = comps.rbegin(); it != comps.rend(); ++it) work.push_back(std::move(*it));
      }
      FlatChart c;
      if (!project_and_relax(m, std::move(piece), h, r, p.relax, c, nullptr)) {
        auto halves = bisect_faces(m, c.faces);
        for (auto& half : halves)
          for (auto& comp : components(m, half)) work.push_back(std::move(comp));
        continue;
      }
      out.push_back(std::move(c));
    }
  };
  {
    std::unique_ptr<tbb::global_control> limit;
    if (p.threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, p.threads);
    tbb::parallel_for(0, nregions, [&](int r) { run_region(r); });
  }
  std::vector<FlatChart> charts;
  for (auto& v : per_region)
    for (auto& c : v) charts.push_back(std::move(c));
  return charts;
}

Partition direction_partition(const MeshArrays& m, const std::vector<Vec3>& normals,
                              const std::vector<std::array<int, 2>>& cut_edges) {
  const int nf = int(m.faces.size());
  if (!normals.empty() && int(normals.size()) != nf)
    throw InvalidInput("direction_partition: " + std::to_string(normals.size()) + " normals for " +
                       std::to_string(nf) + " faces");
  std::vector<Vec3> dirs;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) dirs.push_back(Vec3(x, y, z).normalized());
  std::vector<int> dir(nf, 0);
  for (int f = 0; f < nf; ++f) {
    const Vec3& n = normals.empty() ? m.normals[f] : normals[f];
    double best = -2;
    for (int d = 0; d < int(dirs.size()); ++d) {
      double c = OpenMesh::dot(n, dirs[d]);
      if (c > best) best = c, dir[f] = d;
    }
  }
  std::vector<std::array<int, 2>> cuts;
  for (auto e : cut_edges) cuts.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
  std::sort(cuts.begin(), cuts.end());
  Partition part;
  part.labels.assign(nf, -1);
  std::vector<int> stack;
  for (int s = 0; s < nf; ++s) {
    if (part.labels[s] >= 0) continue;
    const int r = part.num_regions++;
    part.labels[s] = r;
    stack.assign(1, s);
    while (!stack.empty()) {
      int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        int g = m.adjacent[f][k];
        if (g < 0 || part.labels[g] >= 0 || dir[g] != dir[f]) continue;
        std::array<int, 2> e = {std::min(m.faces[f][k], m.faces[f][(k + 1) % 3]),
                                std::max(m.faces[f][k], m.faces[f][(k + 1) % 3])};
        if (std::binary_search(cuts.begin(), cuts.end(), e)) continue;
        part.labels[g] = r;
        stack.push_back(g);
      }
    }
  }
  part.regions.resize(part.num_regions);
  for (int f = 0; f < nf; ++f) {
    auto& reg = part.regions[part.labels[f]];
    const auto& t = m.faces[f];
    reg.normal += m.normals[f] * m.areas[f];
    reg.center += (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) * (m.areas[f] / 3.0);
    reg.area += m.areas[f];
    reg.faces += 1;
  }
  for (auto& reg : part.regions) {
    if (reg.area > 0) reg.center /= reg.area;
    double l = reg.normal.norm();
    if (l > 0) reg.normal /= l;
  }
  return part;
}

}  // namespace patina
