#include "nodes/segmentation/cleanup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"

namespace patina {
namespace {

enum class Split { None, Normal, Spatial2, Spatial3 };

struct Setup {
  const OMesh& mesh;
  const FaceGeometry& geo;
  const FaceAdjacency& adj;
  double mean_edge;
  const CleanupParams& p;
  double max_quad_area = 0;  // R4 bound (absolute), 0 = not applied
};

// M_H0 quads quadrangulate makes of a k-gon: (k - 2) / 2 quads (k even) or (k - 3) / 2 and a
// triangle (k odd), then one Catmull-Clark step
int quads_of_polygon(int k) { return k < 3 ? 0 : k % 2 == 0 ? 2 * (k - 2) : 2 * (k - 3) + 3; }

struct BoundaryHalfedge {
  int from, to, side;  // side: label across, -1 = mesh boundary
  bool cut;
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// marks a rule as failed and appends why to the status' reason
void add_failure(RegionStatus& st, bool& flag, const std::string& why) {
  flag = false;
  if (!st.reason.empty()) st.reason += "; ";
  st.reason += why;
}

// R4 on a status whose area and corners are known: fails a region with more area per M_H0
// quad its polygon will get than c.max_quad_area (0 = not applied yet)
void check_size(const Setup& c, RegionStatus& st) {
  if (c.max_quad_area > 0 && st.r4 && st.corners >= 3 && st.area / quads_of_polygon(st.corners) > c.max_quad_area)
    add_failure(st, st.r4,
                "R4: area " + fmt(st.area / quads_of_polygon(st.corners)) + " per M_H0 quad > " + fmt(c.max_quad_area));
}

// per-thread vertex marks (stamped, so no clearing between regions); results never depend on them
struct Scratch {
  std::vector<unsigned> stamp;
  std::vector<int> slot;
  unsigned cur = 0;
  unsigned next(std::size_t nv) {
    if (stamp.size() < nv) stamp.assign(nv, 0), slot.assign(nv, 0), cur = 0;
    if (++cur == 0) std::fill(stamp.begin(), stamp.end(), 0u), cur = 1;
    return cur;
  }
};
thread_local Scratch tl_scratch;

// `lab(f)`: the label of face f (cleanup's merge pass evaluates unions through a relabelling view)
template <class Lab>
RegionStatus evaluate(const Setup& c, const Lab& lab, int r, const int* fb, const int* fe, const Vec3& h,
                      Split& split, bool quick = false) {
  // quick: stop at the first failing rule (the merge pass only needs pass / fail)
  RegionStatus st;
  Scratch& sc = tl_scratch;
  const std::size_t nv = c.mesh.n_vertices();
  split = Split::None;
  const int nfr = int(fe - fb);
  auto fail = [&](bool& flag, const std::string& why) { add_failure(st, flag, why); };
  for (const int* it = fb; it != fe; ++it) st.area += c.geo.area[*it];
  // R1: normals and plane distance
  const double cosmin = std::cos(c.p.normal_tol_deg * M_PI / 180.0);
  int off = 0;
  for (const int* it = fb; it != fe; ++it)
    if (c.geo.area[*it] > 0 && !(OpenMesh::dot(c.geo.normal[*it], h) > cosmin)) ++off;
  if (off) fail(st.r1, "R1: " + std::to_string(off) + " face normals outside " + fmt(c.p.normal_tol_deg) + " deg of h");
  if (quick && !st.r1) return st;
  std::vector<int> verts;
  verts.reserve(nfr + 2);
  {
    const unsigned mark = sc.next(nv);
    for (const int* it = fb; it != fe; ++it)
      for (int k = 0; k < 3; ++k) {
        const int v = c.adj.from[3 * std::size_t(*it) + k];
        if (sc.stamp[v] != mark) sc.stamp[v] = mark, verts.push_back(v);
      }
  }
  // plane through the mid-range of heights along h (the center of the region's box in a
  // frame with third axis h); tolerance relative to the axis-aligned bbox diagonal
  const Vec3 axis = std::abs(h[0]) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 fu = OpenMesh::cross(h, axis).normalized(), fw = OpenMesh::cross(h, fu);
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  double hlo = 1e300, hhi = -1e300;
  for (int v : verts) {
    const Vec3 q = c.mesh.point(OMesh::VertexHandle(v));
    lo.minimize(q);
    hi.maximize(q);
    const double z = OpenMesh::dot(q, h);
    hlo = std::min(hlo, z), hhi = std::max(hhi, z);
  }
  const double dmax = 0.5 * (hhi - hlo);
  const double diag = (hi - lo).norm();
  if (dmax > std::max(c.p.plane_tol_rel * diag, c.p.plane_tol_edges * c.mean_edge))
    fail(st.r1, "R1: plane distance " + fmt(dmax / std::max(diag, 1e-300)) + " x bbox diagonal = " +
                    fmt(dmax / std::max(c.mean_edge, 1e-300)) + " mean edges > max(" + fmt(c.p.plane_tol_rel) +
                    " x diagonal, " + fmt(c.p.plane_tol_edges) + " mean edges)");
  if (quick && !st.r1) return st;
  // R2: Euler characteristic and boundary loops
  std::vector<BoundaryHalfedge> bh;
  int inner_cuts = 0;
  for (const int* it = fb; it != fe; ++it) {
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = 3 * std::size_t(*it) + k;
      const int g = c.adj.nbr[i];
      if (g >= 0 && lab(g) == r) {
        if (c.adj.cut[i]) ++inner_cuts;
        continue;
      }
      bh.push_back({c.adj.from[i], c.adj.to[i], g < 0 ? -1 : lab(g), c.adj.cut[i] != 0});
    }
  }
  if (inner_cuts) fail(st.r2, "R2: " + std::to_string(inner_cuts / 2) + " constraint edges inside");
  const long long nb = (long long)bh.size();
  const long long chi = (long long)verts.size() - (3LL * nfr + nb) / 2 + nfr;
  if (chi != 1) fail(st.r2, "R2: Euler characteristic " + std::to_string(chi));
  // outgoing boundary halfedge of each boundary vertex (two = the loop passes it twice)
  const unsigned mark = sc.next(nv);
  bool pinched = false;
  for (std::size_t i = 0; i < bh.size(); ++i) {
    const int v = bh[i].from;
    if (sc.stamp[v] == mark) pinched = true;
    sc.stamp[v] = mark, sc.slot[v] = int(i);
  }
  if (pinched) fail(st.r2, "R2: boundary passes a vertex twice");
  std::vector<int> loop;  // indices into bh, in boundary order (region on the left)
  int loops = 0;
  if (!pinched && !bh.empty()) {
    std::vector<char> used(bh.size(), 0);
    for (std::size_t s = 0; s < bh.size(); ++s) {
      if (used[s]) continue;
      ++loops;
      std::size_t i = s;
      while (!used[i]) {
        used[i] = 1;
        if (loops == 1) loop.push_back(int(i));
        const int v = bh[i].to;
        if (sc.stamp[v] != mark) break;
        i = std::size_t(sc.slot[v]);
      }
    }
  }
  if (bh.empty()) fail(st.r2, "R2: no boundary (closed surface)");
  else if (loops > 1) fail(st.r2, "R2: " + std::to_string(loops) + " boundary loops");
  if (quick && !st.r2) return st;
  // R3: corners, convexity, approximation
  int ncorners = 0;
  if (st.r2) {
    const int n = int(loop.size());
    std::vector<int> corner;  // positions in loop; the corner is bh[loop[i]].from
    for (int i = 0; i < n; ++i) {
      const auto& in = bh[loop[(i + n - 1) % n]];
      const auto& out = bh[loop[i]];
      bool is_corner = in.side != out.side || in.cut != out.cut;
      if (!is_corner) {
        const auto vh = OMesh::VertexHandle(out.from);
        int seen[3];
        int ns = 0;
        if (c.mesh.is_boundary(vh)) seen[ns++] = -1;
        for (auto f : c.mesh.vf_range(vh)) {
          const int l = lab(f.idx());
          if (std::find(seen, seen + ns, l) == seen + ns) seen[ns++] = l;
          if (ns == 3) break;
        }
        is_corner = ns >= 3;
      }
      if (is_corner) corner.push_back(i);
    }
    // A region enclosed by constraints (every boundary edge a constraint or the mesh
    // boundary: typically one or two faces inside a pocket of detected feature edges) can be
    // neither merged nor usefully split. With two corners it is judged on the polygon extract
    // builds for it (docs/domain.md, inserted corners, rule 3): a third corner on the chain
    // with more edges, at its vertex farthest from both ends.
    // With fewer corners (a small island of a scan, a piece cut off by repair), extract's rules
    // 1 and 2 come first: a loop without corners gets one at its vertex farthest from the
    // loop's centroid, a chain closing on itself is split at its vertex farthest from its end.
    const bool enclosed =
        std::all_of(loop.begin(), loop.end(), [&](int h) { return bh[h].cut || bh[h].side < 0; });
    auto P = [&](int i) { return c.mesh.point(OMesh::VertexHandle(bh[loop[i % n]].from)); };
    if (enclosed && corner.empty() && n >= 3) {
      Vec3 mid(0, 0, 0);
      for (int i = 0; i < n; ++i) mid += P(i);
      mid /= double(n);
      int best = 0;
      double bd = -1;
      for (int i = 0; i < n; ++i)
        if (const double d = (P(i) - mid).sqrnorm(); d > bd) bd = d, best = i;
      corner.push_back(best);
    }
    if (enclosed && corner.size() == 1 && n >= 3) {
      std::vector<Vec3> chain;
      for (int i = corner[0]; i <= corner[0] + n; ++i) chain.push_back(P(i));
      if (const int best = farthest_from_ends(chain); best >= 0) {
        corner.push_back((corner[0] + best) % n);
        std::sort(corner.begin(), corner.end());
      }
    }
    if (corner.size() == 2 && enclosed) {
      const int a = corner[0], b = corner[1];
      const int lo = b - a >= n - (b - a) ? a : b, hi = lo == a ? b : a + n;  // the longer chain
      std::vector<Vec3> chain;
      for (int i = lo; i <= hi; ++i) chain.push_back(P(i));
      if (const int best = farthest_from_ends(chain); best >= 0) {
        corner.push_back((lo + best) % n);
        std::sort(corner.begin(), corner.end());
      }
    }
    ncorners = int(corner.size());
    if (ncorners < 3) {
      fail(st.r3, "R3: " + std::to_string(ncorners) + " corners");
    } else {
      const Vec3& u = fu;
      const Vec3& w = fw;
      std::vector<Vec2> q(n);
      for (int i = 0; i < n; ++i) {
        const Vec3 x = c.mesh.point(OMesh::VertexHandle(bh[loop[i]].from));
        q[i] = Vec2(OpenMesh::dot(x, u), OpenMesh::dot(x, w));
      }
      const double sin_tol = std::sin(c.p.convex_tol_deg * M_PI / 180.0);
      int reflex = 0;
      double worst = 0;
      for (int k = 0; k < ncorners; ++k) {
        const Vec2 a = q[corner[k]] - q[corner[(k + ncorners - 1) % ncorners]];
        const Vec2 b = q[corner[(k + 1) % ncorners]] - q[corner[k]];
        if (a[0] * b[1] - a[1] * b[0] < -sin_tol * a.norm() * b.norm()) {
          // depth of the corner behind the chord joining its neighbours
          const Vec2 P = q[corner[(k + ncorners - 1) % ncorners]], ch = q[corner[(k + 1) % ncorners]] - P;
          const Vec2 x = q[corner[k]] - P;
          const double lc = ch.norm();
          const double depth = lc > 0 ? std::abs(ch[0] * x[1] - ch[1] * x[0]) / lc : x.norm();
          if (depth > c.p.convex_tol_edges * c.mean_edge) ++reflex;
        }
        const int i0 = corner[k], i1 = corner[(k + 1) % ncorners] + (k + 1 == ncorners ? n : 0);
        const Vec2 A = q[i0], d = q[i1 % n] - A;
        const double l2 = d.sqrnorm();
        for (int i = i0 + 1; i < i1; ++i) {
          const Vec2 x = q[i % n] - A;
          const double t = l2 > 0 ? std::clamp(OpenMesh::dot(x, d) / l2, 0.0, 1.0) : 0.0;
          worst = std::max(worst, (x - t * d).norm());
        }
      }
      if (reflex) fail(st.r3, "R3: " + std::to_string(reflex) + " reflex corners");
      if (worst > c.p.boundary_c * c.mean_edge)
        fail(st.r3, "R3: boundary " + fmt(worst / c.mean_edge) + " mean edges from its polygon > " + fmt(c.p.boundary_c));
    }
  }
  st.corners = ncorners;
  check_size(c, st);
  if (!st.r1) split = Split::Normal;
  else if (!st.r2 || !st.r3 || !st.r4) split = (st.r2 && ncorners < 3) ? Split::Spatial3 : Split::Spatial2;
  return st;
}

// farthest-first seeds among pts (first: farthest from their mean)
std::vector<Vec3> farthest_seeds(const std::vector<Vec3>& pts, int k) {
  Vec3 mean(0, 0, 0);
  for (const auto& x : pts) mean += x;
  mean /= double(pts.size());
  std::vector<double> d(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) d[i] = (pts[i] - mean).sqrnorm();
  std::vector<Vec3> seeds;
  for (int s = 0; s < k; ++s) {
    const std::size_t best = std::size_t(std::max_element(d.begin(), d.end()) - d.begin());
    if (s > 0 && !(d[best] > 0)) break;
    seeds.push_back(pts[best]);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double e = (pts[i] - pts[best]).sqrnorm();
      d[i] = s == 0 ? e : std::min(d[i], e);
    }
  }
  return seeds;
}

// sub-labels (0..k-1) for the faces [fb, fe) of a failing region
void split_region(const Setup& c, const int* fb, const int* fe, const Vec3& h, Split kind,
                  std::vector<int>& sub) {
  const int n = int(fe - fb);
  std::vector<Vec3> pts(n);
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = c.geo.area[fb[i]] + 1e-300;
  std::vector<Vec3> seeds;
  if (kind == Split::Normal) {
    for (int i = 0; i < n; ++i) pts[i] = c.geo.normal[fb[i]];
    seeds = farthest_seeds(pts, 2);
  }
  if (seeds.size() < 2) {
    for (int i = 0; i < n; ++i) pts[i] = c.geo.centroid[fb[i]];
    seeds = farthest_seeds(pts, kind == Split::Spatial3 ? 3 : 2);
  }
  std::vector<int> lab;
  if (seeds.size() < 2) {
    lab.assign(n, 0);
  } else {
    online_kmeans(pts, w, {}, {}, seeds, lab, 30);
  }
  if (kind == Split::Normal && seeds.size() == 2) {
    // a few stray normals (a fold in a scan) form a normal cluster too small to stand as a
    // region (it would rejoin its sibling and the split would be undone): bisect in space
    // instead, from the small cluster's centroid and the barycenter farthest from it, so the
    // stray faces end up in ever smaller regions whose average normal follows them
    int cnt[2] = {0, 0};
    for (int i = 0; i < n; ++i) ++cnt[lab[i]];
    const int small = cnt[0] <= cnt[1] ? 0 : 1;
    if (cnt[small] < c.p.min_region_faces && n >= 2) {
      Vec3 cs(0, 0, 0);
      double ws = 0;
      for (int i = 0; i < n; ++i)
        if (lab[i] == small) cs += w[i] * c.geo.centroid[fb[i]], ws += w[i];
      cs /= ws;
      int far = 0;
      double dfar = -1;
      for (int i = 0; i < n; ++i) {
        pts[i] = c.geo.centroid[fb[i]];
        const double d = (pts[i] - cs).sqrnorm();
        if (d > dfar) dfar = d, far = i;
      }
      seeds = {cs, pts[far]};
      online_kmeans(pts, w, {}, {}, seeds, lab, 30);
      for (int i = 0; i < n; ++i) sub[fb[i]] = lab[i];
      return;
    }
  }
  if (kind == Split::Normal && seeds.size() == 2) {
    // normal clusters can be scattered on noisy scans: if they fall apart into more than
    // two pieces, split in space instead, from the centroids of the two normal clusters
    for (int i = 0; i < n; ++i) sub[fb[i]] = lab[i];
    int pieces = 0;
    std::vector<int> stack;
    std::vector<char> seen(n, 0);
    auto local = [&](int f) { return int(std::lower_bound(fb, fe, f) - fb); };
    for (int s = 0; s < n && pieces <= 2; ++s) {
      if (seen[s]) continue;
      ++pieces;
      seen[s] = 1;
      stack.assign({s});
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const int g = c.adj.pass(fb[i], k);
          if (g < 0) continue;
          const int j = local(g);
          if (j >= n || fb[j] != g || seen[j] || lab[j] != lab[i]) continue;
          seen[j] = 1;
          stack.push_back(j);
        }
      }
    }
    if (pieces > 2) {
      Vec3 cs[2] = {Vec3(0, 0, 0), Vec3(0, 0, 0)};
      double ws[2] = {0, 0};
      for (int i = 0; i < n; ++i) {
        cs[lab[i]] += w[i] * c.geo.centroid[fb[i]];
        ws[lab[i]] += w[i];
      }
      if (ws[0] > 0 && ws[1] > 0) {
        for (int i = 0; i < n; ++i) pts[i] = c.geo.centroid[fb[i]];
        seeds = {cs[0] / ws[0], cs[1] / ws[1]};
        online_kmeans(pts, w, {}, {}, seeds, lab, 30);
      }
    }
  }
  for (int i = 0; i < n; ++i) sub[fb[i]] = lab[i];
}

double mean_edge_length(const FaceAdjacency& adj) {
  double s = 0;
  long long n = 0;
  for (int f = 0; f < adj.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = 3 * std::size_t(f) + k;
      if (adj.nbr[i] < 0 || adj.nbr[i] > f) s += adj.length[i], ++n;
    }
  return n ? s / double(n) : 0.0;
}

// Region borders run along input edges; where one turns sharply at a vertex, a single face (a
// "tooth") sits between its two border edges. A chart maps both of them onto one straight side,
// which squeezes that face to nothing and its neighbours nearly so. A tooth whose apex lies
// inside the other region (every other face around the apex has that label) moves across:
// the border then runs along its third edge. Never across a constraint edge, never at a mesh
// boundary, sequential in face order (deterministic). Returns the number of moves.
int smooth_borders(const Setup& c, std::vector<int>& labels, int passes, double base_cos = 2.0,
                   std::vector<std::pair<int, int>>* record = nullptr) {
  const FaceAdjacency& adj = c.adj;
  const int nf = adj.num_faces;
  std::vector<int> count(*std::max_element(labels.begin(), labels.end()) + 1, 0);
  for (int l : labels) ++count[l];
  int moves = 0;
  for (int pass = 0; pass < passes; ++pass) {
    int moved = 0;
    for (int f = 0; f < nf; ++f) {
      const int a = labels[f];
      int other = -1, n_other = 0, k_same = -1;
      bool ok = true;
      for (int k = 0; k < 3 && ok; ++k) {
        const int g = adj.nbr[3 * std::size_t(f) + k];
        if (g < 0) ok = false;
        else if (labels[g] == a) k_same = k;
        else if (adj.cut[3 * std::size_t(f) + k] || (other >= 0 && labels[g] != other)) ok = false;
        else other = labels[g], ++n_other;
      }
      if (!ok || n_other < 2 || count[a] <= c.p.min_region_faces) continue;
      // only teeth whose third edge is bent by more than acos(base_cos): the border moves onto it
      if (k_same >= 0 && base_cos < 1.5 &&
          OpenMesh::dot(c.geo.normal[f], c.geo.normal[adj.nbr[3 * std::size_t(f) + k_same]]) > base_cos)
        continue;
      // the apex: the vertex opposite the edge to its own region (any vertex for an island)
      const int apex = k_same >= 0 ? adj.to[3 * std::size_t(f) + (k_same + 1) % 3] : adj.from[3 * std::size_t(f)];
      const auto vh = OMesh::VertexHandle(apex);
      if (c.mesh.is_boundary(vh)) continue;
      for (auto fh : c.mesh.vf_range(vh))
        if (fh.idx() != f && labels[fh.idx()] != other) ok = false;
      if (!ok) continue;
      labels[f] = other;
      if (record) record->emplace_back(f, a);
      --count[a], ++count[other], ++moved;
    }
    moves += moved;
    if (moved == 0) break;
  }
  return moves;
}

// After the rounds: teeth whose third edge is bent by at least tooth_deg move across (the
// border then runs on that crease), but no region that passed may fail: the moves next to a
// region that fails after them (sharing a vertex with it) are undone, until none fails anew.
// `st` is updated to the final labels. Returns the number of teeth moved.
int smooth_teeth(const Setup& c, std::vector<int>& labels, int n, std::vector<RegionStatus>& st);

void validate(const TriMesh& tm, const Partition& part, const CleanupParams& p) {
  const int nf = int(tm.mesh.n_faces());
  if (nf == 0) throw InvalidInput("cleanup: the mesh has no faces");
  if (int(part.labels.size()) != nf)
    throw InvalidInput("cleanup: the partition labels " + std::to_string(part.labels.size()) +
                       " faces but the mesh has " + std::to_string(nf) + "; connect a partition of the same mesh");
  for (int f = 0; f < nf; ++f)
    if (part.labels[f] < 0 || part.labels[f] >= part.num_regions)
      throw InvalidInput("cleanup: face " + std::to_string(f) + " has label " + std::to_string(part.labels[f]) +
                         " outside [0, " + std::to_string(part.num_regions) + ")");
  cleanup_params().check(p);
}

// `reuse` (may be empty): per region, its status and split kind from the previous round when
// neither it nor any neighbour changed (the checks only see a region and its neighbours)
std::vector<RegionStatus> check_all(const Setup& c, const std::vector<int>& labels, int n,
                                    std::vector<Split>* kinds, std::vector<Partition::Region>* table_out,
                                    const std::vector<const RegionStatus*>& reuse = {},
                                    const std::vector<Split>& reuse_kind = {}) {
  const auto table = region_table(c.geo, labels, n);
  const LabelFaces lf = label_faces(labels, n);
  std::vector<RegionStatus> st(n);
  std::vector<Split> k(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& rr) {
    for (int r = rr.begin(); r < rr.end(); ++r) {
      if (!reuse.empty() && reuse[r]) {
        st[r] = *reuse[r];
        k[r] = reuse_kind[r];
        continue;
      }
      st[r] = evaluate(c, [&](int f) { return labels[f]; }, r, lf.begin(r), lf.end(r), table[r].normal, k[r]);
    }
  });
  if (kinds) *kinds = std::move(k);
  if (table_out) *table_out = table;
  return st;
}

int smooth_teeth(const Setup& c, std::vector<int>& labels, int n, std::vector<RegionStatus>& st) {
  std::vector<std::pair<int, int>> moves;  // face, its label before
  smooth_borders(c, labels, 5, std::cos(c.p.tooth_deg * M_PI / 180.0), &moves);
  if (moves.empty()) return 0;
  const auto& mesh = c.mesh;
  // every round either ends or undoes at least one move, so this ends, with `st` for the final labels
  for (;;) {
    std::vector<RegionStatus> now = check_all(c, labels, n, nullptr, nullptr);
    std::vector<char> bad(n, 0);
    bool any = false;
    for (int r = 0; r < n; ++r)
      if (!now[r].ok() && st[r].ok()) bad[r] = 1, any = true;
    if (!any) {
      st = std::move(now);
      break;
    }
    std::vector<char> near_bad(mesh.n_vertices(), 0);
    for (int f = 0; f < int(labels.size()); ++f)
      if (bad[labels[f]])
        for (auto vh : mesh.fv_range(OMesh::FaceHandle(f))) near_bad[vh.idx()] = 1;
    std::vector<std::pair<int, int>> kept;
    for (const auto& [f, old] : moves) {
      bool touch = false;
      for (auto vh : mesh.fv_range(OMesh::FaceHandle(f))) touch = touch || near_bad[vh.idx()];
      if (touch) labels[f] = old;
      else kept.emplace_back(f, old);
    }
    if (kept.size() == moves.size()) {  // the failures are not next to any move
      st = std::move(now);
      break;
    }
    moves = std::move(kept);
  }
  return int(moves.size());
}

// Merge-back (a deviation from the report, docs/segmentation.md): two edge-adjacent regions
// with the same parent (any two with `across_parents`) are merged when their union passes R1-R3 and no region that passed
// before (the merge removes corners of the regions touching the second one) fails after.
// Candidates are taken smallest first (by the smaller region, then the union), in passes until
// a pass merges nothing; the union checks are pre-screened in parallel against the labels at
// the start of the pass and re-checked, with the neighbours, in order. A union that failed the
// pre-screen is only checked again once a region touching it changed (its check reads only the
// labels around its own vertices). Deterministic. Returns the number of merges; `labels` are
// compacted, `n` updated.
int merge_back(const Setup& c, std::vector<int>& labels, int& n, const std::vector<int>& parent_face, int max_passes,
               bool across_parents) {
  const int nf = c.adj.num_faces;
  auto view = [&](int f) { return labels[f]; };
  auto normal_of = [&](const std::vector<int>& fs) {
    Vec3 h(0, 0, 0);
    for (int f : fs) h += c.geo.area[f] * c.geo.normal[f];
    return h.norm() > 0 ? h.normalized() : h;
  };
  // region ids stay fixed during the passes (the union keeps the smaller id, a < b)
  std::vector<std::vector<int>> faces(n);
  {
    const LabelFaces lf = label_faces(labels, n);
    for (int r = 0; r < n; ++r) faces[r].assign(lf.begin(r), lf.end(r));
  }
  std::vector<char> ok(n, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& rr) {
    for (int r = rr.begin(); r < rr.end(); ++r) {
      Split kk;
      ok[r] = evaluate(c, view, r, faces[r].data(), faces[r].data() + faces[r].size(), normal_of(faces[r]), kk, true).ok();
    }
  });
  std::vector<char> dirty(n, 1);  // regions whose surroundings changed since the last pre-screen
  std::vector<std::pair<int, int>> known_bad;  // unions that failed the pre-screen, sorted
  int merges = 0;
  for (int pass = 0; pass < max_passes; ++pass) {
    // candidate pairs: edge-adjacent, no constraint edge between them, same parent
    std::vector<std::tuple<int, int, char>> adjp;
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::size_t i = 3 * std::size_t(f) + k;
        const int g = c.adj.nbr[i];
        if (g < 0 || labels[g] <= labels[f]) continue;
        adjp.emplace_back(labels[f], labels[g], char(c.adj.cut[i]));
      }
    std::sort(adjp.begin(), adjp.end());
    std::vector<std::pair<int, int>> cand;
    for (std::size_t i = 0; i < adjp.size();) {
      std::size_t j = i;
      bool cut = false;
      while (j < adjp.size() && std::get<0>(adjp[j]) == std::get<0>(adjp[i]) &&
             std::get<1>(adjp[j]) == std::get<1>(adjp[i]))
        cut |= std::get<2>(adjp[j++]) != 0;
      const int a = std::get<0>(adjp[i]), b = std::get<1>(adjp[i]);
      // a region still failing may merge into any neighbour: passing beats staying in the parent
      if (!cut && (across_parents || parent_face[faces[a].front()] == parent_face[faces[b].front()] || !ok[a] || !ok[b]))
        cand.emplace_back(a, b);
      i = j;
    }
    // unions known to fail, with nothing changed around them, are not checked again
    std::erase_if(cand, [&](const auto& e) {
      return !dirty[e.first] && !dirty[e.second] && std::binary_search(known_bad.begin(), known_bad.end(), e);
    });
    auto size_key = [&](const std::pair<int, int>& e) {
      const int sa = int(faces[e.first].size()), sb = int(faces[e.second].size());
      return std::make_tuple(std::min(sa, sb), sa + sb, e.first, e.second);
    };
    std::sort(cand.begin(), cand.end(), [&](const auto& x, const auto& y) { return size_key(x) < size_key(y); });
    // parallel pre-screen of the unions
    std::vector<char> pre(cand.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cand.size(), 4), [&](const tbb::blocked_range<std::size_t>& rr) {
      std::vector<int> uni;
      for (std::size_t i = rr.begin(); i < rr.end(); ++i) {
        const auto [a, b] = cand[i];
        uni.resize(faces[a].size() + faces[b].size());
        std::merge(faces[a].begin(), faces[a].end(), faces[b].begin(), faces[b].end(), uni.begin());
        Split kk;
        const auto uview = [&, a = a, b = b](int f) { const int l = labels[f]; return l == b ? a : l; };
        pre[i] = evaluate(c, uview, a, uni.data(), uni.data() + uni.size(), normal_of(uni), kk, true).ok();
      }
    });
    std::vector<std::pair<int, int>> bad;
    for (std::size_t i = 0; i < cand.size(); ++i)
      if (!pre[i]) bad.push_back(cand[i]);
    for (const auto& e : known_bad)
      if (!dirty[e.first] && !dirty[e.second]) bad.push_back(e);
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
    known_bad.swap(bad);
    std::fill(dirty.begin(), dirty.end(), 0);
    // sequential commits
    std::vector<char> changed(n, 0);
    std::vector<int> nb, uni;
    int merged = 0;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      if (!pre[i]) continue;
      const auto [a, b] = cand[i];
      if (changed[a] || changed[b]) continue;  // retried next pass with the new face sets
      uni.resize(faces[a].size() + faces[b].size());
      std::merge(faces[a].begin(), faces[a].end(), faces[b].begin(), faces[b].end(), uni.begin());
      for (int f : faces[b]) labels[f] = a;
      auto eval = [&](int r, const std::vector<int>& fs) {
        Split kk;
        return evaluate(c, view, r, fs.data(), fs.data() + fs.size(), normal_of(fs), kk, true).ok();
      };
      bool good = eval(a, uni);
      // every region touching a vertex of b may lose a corner
      nb.clear();
      for (int f : faces[b])
        for (int k = 0; k < 3; ++k)
          for (auto g : c.mesh.vf_range(OMesh::VertexHandle(c.adj.from[3 * std::size_t(f) + k]))) {
            const int l = labels[g.idx()];
            if (l != a) nb.push_back(l);
          }
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      std::vector<char> onb;
      for (std::size_t j = 0; good && j < nb.size(); ++j) {
        onb.push_back(eval(nb[j], faces[nb[j]]));
        if (ok[nb[j]] && !onb.back()) good = false;
      }
      if (!good) {
        for (int f : faces[b]) labels[f] = b;
        continue;
      }
      faces[a].swap(uni);
      faces[b].clear();
      ok[a] = 1;
      ok[b] = 0;
      dirty[a] = 1;
      for (std::size_t j = 0; j < nb.size(); ++j) ok[nb[j]] = onb[j], dirty[nb[j]] = 1;
      changed[a] = changed[b] = 1;
      ++merged;
    }
    merges += merged;
    if (!merged) break;
  }
  n = compact_labels(labels);
  return merges;
}

// passes of the last-resort dissolution (each dissolves every region still failing R1-R3)
constexpr int kDissolvePasses = 8;

double median_quad_area(const std::vector<RegionStatus>& st) {
  std::vector<double> a;
  for (const auto& s : st)
    if (s.corners >= 3) a.push_back(s.area / quads_of_polygon(s.corners));
  if (a.empty()) return 0;
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return a[a.size() / 2];
}

// R4's bound from the statuses of the input partition (the median area per M_H0 quad times
// max_quad_area_ratio), applied to those statuses, which were evaluated without it
void set_size_bound(Setup& c, std::vector<RegionStatus>& st, std::vector<Split>& kinds) {
  if (!(c.p.max_quad_area_ratio > 0)) return;
  c.max_quad_area = c.p.max_quad_area_ratio * median_quad_area(st);
  for (std::size_t r = 0; r < st.size(); ++r) {
    check_size(c, st[r]);
    if (!st[r].r4 && kinds[r] == Split::None) kinds[r] = Split::Spatial2;
  }
}

}  // namespace

std::vector<RegionStatus> check_regions(const TriMesh& tm, const Partition& part,
                                        const Constraints* constraints, const CleanupParams& p) {
  validate(tm, part, p);
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  std::vector<RegionStatus> st;
  arena.execute([&] {
    const FaceGeometry geo = face_geometry(tm.mesh);
    const FaceAdjacency adj = face_adjacency(tm.mesh, constraints);
    Setup c{tm.mesh, geo, adj, mean_edge_length(adj), p};
    std::vector<Split> kinds;
    st = check_all(c, part.labels, part.num_regions, &kinds, nullptr);
    set_size_bound(c, st, kinds);
  });
  return st;
}

CleanupResult cleanup(const TriMesh& tm, const Partition& part, const Constraints* constraints,
                      const CleanupParams& p) {
  validate(tm, part, p);
  const int nf = int(tm.mesh.n_faces());
  CleanupResult res;
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    const FaceGeometry geo = face_geometry(tm.mesh);
    const FaceAdjacency adj = face_adjacency(tm.mesh, constraints);
    Setup c{tm.mesh, geo, adj, mean_edge_length(adj), p};
    // each face keeps the parent of the input region it started in
    std::vector<int> parent_face(nf);
    for (int f = 0; f < nf; ++f) {
      const int l = part.labels[f];
      parent_face[f] = l < int(part.regions.size()) ? part.regions[l].parent : -1;
    }
    std::vector<int> labels = part.labels;
    int n = compact_labels(labels);
    std::vector<Split> kinds;
    std::vector<RegionStatus> st;
    std::vector<int> prev_labels;
    std::vector<std::pair<int, int>> history;
    int stalled = 0;
    for (int round = 0;; ++round) {
      if (p.smooth_borders > 0 && n > 1) smooth_borders(c, labels, p.smooth_borders);
      std::vector<const RegionStatus*> reuse;
      std::vector<Split> reuse_kind;
      if (!prev_labels.empty()) {
        // old id of each new region whose face set is unchanged, else -1
        std::vector<int> same(n, -2), count(n, 0);
        std::vector<int> old_count(*std::max_element(prev_labels.begin(), prev_labels.end()) + 1, 0);
        for (int f = 0; f < nf; ++f) {
          ++old_count[prev_labels[f]];
          ++count[labels[f]];
          int& s = same[labels[f]];
          if (s == -2) s = prev_labels[f];
          else if (s != prev_labels[f]) s = -1;
        }
        for (int r = 0; r < n; ++r)
          if (same[r] >= 0 && old_count[same[r]] != count[r]) same[r] = -1;
        std::vector<char> dirty(n, 0);
        for (int r = 0; r < n; ++r) dirty[r] = same[r] < 0;
        for (int f = 0; f < nf; ++f)
          for (int k = 0; k < 3; ++k) {
            const int g = adj.nbr[3 * std::size_t(f) + k];
            if (g >= 0 && labels[g] != labels[f] && same[labels[g]] < 0) dirty[labels[f]] = 1;
          }
        reuse.assign(n, nullptr);
        reuse_kind.assign(n, Split::None);
        for (int r = 0; r < n; ++r)
          if (!dirty[r]) reuse[r] = &st[same[r]], reuse_kind[r] = kinds[same[r]];
      }
      std::vector<RegionStatus> next_st = check_all(c, labels, n, &kinds, nullptr, reuse, reuse_kind);
      st = std::move(next_st);
      if (round == 0) set_size_bound(c, st, kinds);
      const int failing = int(std::count_if(st.begin(), st.end(), [](const auto& s) { return !s.ok(); }));
      res.rounds = round;
      // a cycle of length 1 or 2 (same failures, same region count) means no progress
      history.emplace_back(failing, n);
      const std::size_t hs = history.size();
      const bool cycle = (hs >= 2 && history[hs - 2] == history[hs - 1]) ||
                         (hs >= 3 && history[hs - 3] == history[hs - 1]);
      stalled = cycle ? stalled + 1 : 0;
      if (failing == 0 || round >= p.max_rounds || stalled >= p.stall_rounds) break;
      prev_labels = labels;
      const LabelFaces lf = label_faces(labels, n);
      // a small region with fewer than 3 corners (two neighbours around it, often a fold of a
      // scan) cannot be split usefully: its neighbour is cut in two through it instead
      std::vector<int> through;
      for (int r = 0; r < n; ++r)
        if (kinds[r] == Split::Spatial3 && lf.count(r) < 4 * p.min_region_faces) through.push_back(r);
      for (int r : through) kinds[r] = Split::None;
      std::vector<int> sub(nf, 0);
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& rr) {
        for (int r = rr.begin(); r < rr.end(); ++r)
          if (kinds[r] != Split::None) {
            Vec3 h(0, 0, 0);
            for (const int* it = lf.begin(r); it != lf.end(r); ++it) h += geo.area[*it] * geo.normal[*it];
            split_region(c, lf.begin(r), lf.end(r), h.norm() > 0 ? h.normalized() : h, kinds[r], sub);
          }
      });
      std::vector<char> cut_nb(n, 0);
      for (int r : through) {
        // the neighbour sharing the longest non-constraint boundary, not split this round
        std::vector<std::pair<int, double>> shared;
        for (const int* it = lf.begin(r); it != lf.end(r); ++it)
          for (int k = 0; k < 3; ++k) {
            const int g = adj.pass(*it, k);
            if (g >= 0 && labels[g] != r) shared.emplace_back(labels[g], adj.length[3 * std::size_t(*it) + k]);
          }
        std::sort(shared.begin(), shared.end());
        int best = -1;
        double best_len = -1;
        for (std::size_t i = 0; i < shared.size();) {
          std::size_t j = i;
          double len = 0;
          while (j < shared.size() && shared[j].first == shared[i].first) len += shared[j++].second;
          const int x = shared[i].first;
          if (kinds[x] == Split::None && !cut_nb[x] && lf.count(x) >= 2 && len > best_len) best_len = len, best = x;
          i = j;
        }
        if (best < 0) continue;
        cut_nb[best] = 1;
        // Voronoi cut of the neighbour by two seeds on either side of r: the bisector passes
        // through r's centroid and the neighbour's centroid
        Vec3 hn(0, 0, 0), cn(0, 0, 0), cr(0, 0, 0);
        double an = 0, ar = 0;
        Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
        for (const int* it = lf.begin(best); it != lf.end(best); ++it) {
          hn += geo.area[*it] * geo.normal[*it], cn += geo.area[*it] * geo.centroid[*it], an += geo.area[*it];
          lo.minimize(geo.centroid[*it]), hi.maximize(geo.centroid[*it]);
        }
        for (const int* it = lf.begin(r); it != lf.end(r); ++it) cr += geo.area[*it] * geo.centroid[*it], ar += geo.area[*it];
        cn = an > 0 ? cn / an : geo.centroid[*lf.begin(best)];
        cr = ar > 0 ? cr / ar : geo.centroid[*lf.begin(r)];
        Vec3 t = OpenMesh::cross(hn, cr - cn);
        if (!(t.norm() > 0)) t = OpenMesh::cross(hn, std::abs(hn[0]) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0));
        if (!(t.norm() > 0)) t = Vec3(1, 0, 0);
        t.normalize();
        const double d = std::max((hi - lo).norm(), 1e-300);
        const Vec3 s0 = cr + d * t, s1 = cr - d * t;
        for (const int* it = lf.begin(best); it != lf.end(best); ++it)
          sub[*it] = (geo.centroid[*it] - s1).sqrnorm() < (geo.centroid[*it] - s0).sqrnorm() ? 1 : 0;
      }
      std::vector<int> raw(nf);
      for (int f = 0; f < nf; ++f) raw[f] = 3 * labels[f] + sub[f];
      // a failing single face that is not handled above joins its longest-edge neighbour
      for (int r = 0; r < n; ++r) {
        if (kinds[r] == Split::None || lf.count(r) != 1) continue;
        const int f = *lf.begin(r);
        int best = -1;
        double len = -1;
        for (int k = 0; k < 3; ++k) {
          const int g = adj.pass(f, k);
          if (g >= 0 && adj.length[3 * std::size_t(f) + k] > len) len = adj.length[3 * std::size_t(f) + k], best = g;
        }
        if (best >= 0) raw[f] = raw[best];
      }
      // pieces below min_region_faces rejoin a sibling, unless the split region was itself
      // small (then the pieces stay, or the split would be undone every round)
      std::vector<int> comp;
      int nc = connected_components(adj, raw, comp);
      nc = split_constraint_crossings(adj, comp, nc);
      {
        const std::vector<int> tmp = comp;
        nc = connected_components(adj, tmp, comp);
      }
      std::vector<int> group(nc, -1);
      std::vector<char> mergeable(nc, 0);
      for (int f = 0; f < nf; ++f) {
        if (group[comp[f]] >= 0) continue;
        group[comp[f]] = labels[f];
        mergeable[comp[f]] = lf.count(labels[f]) >= 4 * p.min_region_faces;
      }
      n = merge_small_components(adj, comp, nc, p.min_region_faces, group, mergeable);
      labels = std::move(comp);
    }
    if (p.merge_back && n > 1) {
      res.merges = merge_back(c, labels, n, parent_face, 1000, p.merge_across_parents);
      if (res.merges) st = check_all(c, labels, n, nullptr, nullptr);
    }
    if (p.tooth_deg > 0 && n > 1) res.teeth = smooth_teeth(c, labels, n, st);
    // Last resort: a region still failing R1-R3 (a fold, a pinch or a tangle of a damaged scan
    // that the splits did not resolve) is dissolved into single faces — each passes R1 and R2
    // on its own — and merge-back regrows them into regions that pass, never making a passing
    // region fail. Neighbours the dissolution breaks (it adds corners to their borders) are
    // dissolved in the next pass. Only runs when something fails, so passing partitions are
    // left exactly as they are.
    for (int pass = 0; pass < kDissolvePasses; ++pass) {
      std::vector<char> bad(n, 0);
      bool any = false;
      for (int r = 0; r < n; ++r)
        if (!st[r].r1 || !st[r].r2 || !st[r].r3) bad[r] = 1, any = true;
      if (!any) break;
      std::vector<int> id(n, -1);
      int next = 0;
      for (int r = 0; r < n; ++r)
        if (!bad[r]) id[r] = next++;
      for (int f = 0; f < nf; ++f) {
        if (bad[labels[f]]) {
          labels[f] = next++;
          ++res.dissolved;
        } else {
          labels[f] = id[labels[f]];
        }
      }
      n = compact_labels(labels);
      res.merges += merge_back(c, labels, n, parent_face, 1000, p.merge_across_parents);
      st = check_all(c, labels, n, nullptr, nullptr);
      ++res.dissolve_passes;
    }
    std::vector<int> parents(n, -1);
    std::vector<char> set(n, 0);
    for (int f = 0; f < nf; ++f)
      if (!set[labels[f]]) set[labels[f]] = 1, parents[labels[f]] = parent_face[f];
    res.partition.labels = std::move(labels);
    res.partition.num_regions = n;
    res.partition.regions = region_table(geo, res.partition.labels, n, parents);
    res.status = std::move(st);
    res.failing = int(std::count_if(res.status.begin(), res.status.end(), [](const auto& s) { return !s.ok(); }));
  });
  return res;
}

Metrics CleanupResult::report() const {
  Metrics m;
  auto& d = m.data;
  d["regions"] = partition.num_regions;
  d["rounds"] = rounds;
  d["failing"] = failing;
  d["merges"] = merges;
  d["teeth"] = teeth;
  d["dissolved"] = dissolved;
  d["dissolve_passes"] = dissolve_passes;
  nlohmann::json table = nlohmann::json::array(), fails = nlohmann::json::array();
  for (int r = 0; r < partition.num_regions; ++r) {
    const auto& g = partition.regions[r];
    const RegionStatus s = r < int(status.size()) ? status[r] : RegionStatus{};
    table.push_back({{"region", r}, {"faces", g.faces}, {"area", g.area},
                     {"normal", {g.normal[0], g.normal[1], g.normal[2]}}, {"parent", g.parent},
                     {"R1", s.r1}, {"R2", s.r2}, {"R3", s.r3}, {"R4", s.r4}});
    if (!s.ok()) fails.push_back({{"region", r}, {"reason", s.reason}});
  }
  d["table"] = std::move(table);
  d["failures"] = std::move(fails);
  return m;
}

const ParamBinding<CleanupParams>& cleanup_params() {
  using P = CleanupParams;
  static const auto b =
      ParamBinding<P>("cleanup")
          .real("normal_tol_deg", &P::normal_tol_deg, 1e-3, 180, "deg; R1 cone of face normals around h")
          .real("plane_tol_rel", &P::plane_tol_rel, 1e-6, 1, "R1 plane distance / region bbox diagonal")
          .real("boundary_c", &P::boundary_c, 1e-6, 1e6, "R3 boundary distance to its polygon / mean edge length")
          .real("convex_tol_deg", &P::convex_tol_deg, 0, 90, "deg; R3 allowed excess over 180 of an interior angle")
          .real("plane_tol_edges", &P::plane_tol_edges, 0, 1e6,
                "R1 plane distance always allowed / mean edge length (scan noise)")
          .real("convex_tol_edges", &P::convex_tol_edges, 0, 1e6,
                "R3 reflex corners within this x mean edge of their neighbours' chord are staircase")
          .boolean("merge_back", &P::merge_back, "merge neighbours (same parent) whose union passes R1-R3")
          .boolean("merge_across_parents", &P::merge_across_parents,
                   "merge-back may join regions of different P_N regions")
          .integer("max_rounds", &P::max_rounds, 0, 1000, "split rounds")
          .integer("stall_rounds", &P::stall_rounds, 1, 1000, "stop after this many cycling rounds")
          .integer("min_region_faces", &P::min_region_faces, 1, 1e6, "faces; smaller split pieces rejoin a sibling")
          .real("max_quad_area_ratio", &P::max_quad_area_ratio, 0, 1e6,
                "R4: split a region whose area per M_H0 quad exceeds this x the input regions' median (0 = off)")
          .integer("smooth_borders", &P::smooth_borders, 0, 1000,
                   "passes moving border teeth (a face with two border edges to one region around its apex) "
                   "across (0 = off)")
          .real("tooth_deg", &P::tooth_deg, 0, 180,
                "after the rounds, teeth whose third edge is bent by at least this many degrees move across, "
                "unless a region would fail (0 = off)")
          .integer("threads", &P::threads, 0, 1024, "0 = all cores")
          .no_effect();
  return b;
}

NodeSpec make_cleanup_spec() {
  NodeSpec s;
  s.type = "cleanup";
  s.version = 4;  // CHANGELOG.md
  s.doc = "split regions until each is a height field (R1), a disk (R2) with a convex coarse polygon (R3)";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}, {"partition", "Partition", "P_S"},
              {"constraints", "Constraints", "clip boundaries", true}};
  s.outputs = {{"partition", "Partition", "cleaned partition"},
               {"report", "Metrics", "region table with R1/R2/R3 status; regions still failing, with reasons"}};
  s.params = cleanup_params().specs();
  s.bound_params = cleanup_params().echo();
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context& ctx) {
    const auto p = cleanup_params().read(ps);
    CleanupResult r = cleanup(i.get<TriMesh>("mesh"), i.get<Partition>("partition"),
                              i.get_opt<Constraints>("constraints"), p);
    for (int k = 0; k < r.partition.num_regions; ++k)
      if (!r.status[k].ok()) ctx.log("region " + std::to_string(k) + " still fails: " + r.status[k].reason);
    Metrics report = r.report();
    return NodeOutputs{{"partition", share_value(std::move(r.partition))}, {"report", share_value(std::move(report))}};
  };
  return s;
}

}  // namespace patina
