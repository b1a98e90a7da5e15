// Certified bounds of the directed Hausdorff distances (nodes/metrics/hausdorff.h,
// certified_hausdorff; docs/metrics.md, "Certified bounds").
//
// For a source soup S and the other soup O, h(S, O) = sup_{p in S} d(p, O). Two facts make a
// triangle T of S checkable from a few exact values:
//   - d(., O) is 1-Lipschitz: sup_T d <= max_i d(v_i, O) + r, r the covering radius of T by
//     its vertices (<= the circumradius, <= the longest edge);
//   - d(., t) for one fixed triangle t of O is convex and d(., O) <= d(., t): on any convex
//     polygon K, sup_K d(., O) <= max over K's corners of d(corner, t).
// A triangle passes when one of these bounds is <= thr = L + tol, L the largest exact
// distance found so far (both directions, or its own with per_direction), tol =
// max(tolerance L, tolerance_diag diag). Otherwise it is cut into convex pieces along the
// planes that bound t's Voronoi prism (the plane through an edge of t, perpendicular to t),
// the piece inside checked against t, the one beyond against t's edge neighbour there (or
// the triangle closest to the worst corner when there is nothing to cut along); a piece whose
// worst corner is really farther than thr, or a triangle that needs too many pieces, makes
// the triangle fail. Failing triangles are split 1-to-4 (the exact
// distances at the new midpoints raise L) and checked again in the next round. The final
// upper bound is max(L, the largest bound of a passed triangle, the Lipschitz or corner
// bound of triangles left at max_depth), so upper - lower <= tol when nothing hit max_depth.
//
// Determinism: a round checks every triangle against the same thr, each check depends only
// on the triangle; maxima are reduced with ties broken by index and failing triangles are
// sorted by index, so any thread count gives the same numbers.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "framework/errors.h"
#include "nodes/metrics/hausdorff.h"

namespace patina {

namespace {

constexpr int kMaxCorners = 16;     // corners of a piece (each cut adds at most one)
constexpr int kMaxPieces = 256;     // pieces checked per triangle before it is split instead
constexpr int kMaxStack = 64;       // pieces waiting (depth of the cuts)
constexpr int kMaxAttempts = 6;     // candidate triangles tried per piece
constexpr std::size_t kMaxItems = std::size_t(1) << 21;  // triangles alive in one round (~250 MB)

struct Piece {
  std::array<Vec3, kMaxCorners> v;
  int n = 0;
  int hint = -1;  // triangle of O to try first
};

// A (sub)triangle of S with the exact distances at its corners.
struct Item {
  std::array<Vec3, 3> v;
  std::array<double, 3> d;
  std::array<int, 3> near;  // closest triangle of O at each corner
  int base = 0;             // triangle of S it lies in
  int depth = 0;
};

// Largest value with ties broken by the smaller key: associative and commutative, so a TBB
// reduction gives the same winner whatever the split.
struct Best {
  double value = -1;
  std::uint64_t key = ~std::uint64_t(0);
  Vec3 at{0, 0, 0};
  int closest = -1;
  int triangle = -1;
  void offer(double v, std::uint64_t k, const Vec3& p, int c, int t) {
    if (v > value || (v == value && k < key)) {
      value = v;
      key = k;
      at = p;
      closest = c;
      triangle = t;
    }
  }
  void merge(const Best& o) { offer(o.value, o.key, o.at, o.closest, o.triangle); }
};

struct RoundResult {
  Best upper;   // largest bound of a passed or abandoned item
  Best lower;   // largest exact distance found by a query
  std::vector<std::uint32_t> failing;
  std::size_t cuts = 0, queries = 0, unresolved = 0;
  void merge(RoundResult& o) {
    upper.merge(o.upper);
    lower.merge(o.lower);
    if (failing.empty()) failing.swap(o.failing);
    else failing.insert(failing.end(), o.failing.begin(), o.failing.end());
    cuts += o.cuts;
    queries += o.queries;
    unresolved += o.unresolved;
  }
};

class Checker {
 public:
  Checker(const CertifiedInput& in, const std::vector<int>& adj)
      : soup_(*in.soup), other_(*in.other), o_(*in.other_soup), adj_(adj) {}

  double dist(const Vec3& x, int t) const {
    const auto& f = o_.triangles[t];
    return point_triangle_distance(x, o_.points[f[0]], o_.points[f[1]], o_.points[f[2]]);
  }

  Item base(std::size_t t, const CertifiedInput& in) const {
    Item it;
    const auto& f = soup_.triangles[t];
    for (int k = 0; k < 3; ++k) {
      it.v[k] = soup_.points[f[k]];
      it.d[k] = in.vertex_distance[f[k]];
      it.near[k] = in.vertex_closest[f[k]];
    }
    it.base = int(t);
    it.depth = 0;
    return it;
  }

  // Lipschitz bound: max corner distance + covering radius of the triangle by its corners.
  static double lipschitz(const Item& it) {
    const double a = (it.v[1] - it.v[0]).norm(), b = (it.v[2] - it.v[1]).norm(),
                 c = (it.v[0] - it.v[2]).norm();
    const double longest = std::max({a, b, c});
    const double twice_area = OpenMesh::cross(it.v[1] - it.v[0], it.v[2] - it.v[0]).norm();
    double r = longest;
    if (twice_area > 0) r = std::min(r, a * b * c / (2 * twice_area));  // circumradius
    return std::max({it.d[0], it.d[1], it.d[2]}) + r;
  }

  // The best single-triangle convex bound among the corners' closest triangles.
  double corner_bound(const Item& it, int* best_t) const {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const int t = it.near[k];
      if (t < 0 || (k > 0 && t == it.near[0]) || (k > 1 && t == it.near[1])) continue;
      double b = 0;
      for (int j = 0; j < 3 && b < best; ++j) b = std::max(b, j == k ? it.d[j] : dist(it.v[j], t));
      if (b < best) {
        best = b;
        *best_t = t;
      }
    }
    return best;
  }

  // Checks one item against thr. Returns true with `upper` a bound of sup over the item when
  // it passes; false when it must be split (then `upper` is the best bound found). Exact
  // distances found on the way go to `lower`.
  bool check(const Item& it, std::uint64_t key, double thr, double& upper, RoundResult& acc) const {
    const double lip = lipschitz(it);
    if (lip <= thr) {
      upper = lip;
      return true;
    }
    int t0 = -1;
    const double cb = corner_bound(it, &t0);
    upper = std::min(lip, cb);
    if (cb <= thr) return true;
    if (t0 < 0) return false;
    // pieces, depth first (a fixed order: the result does not depend on timing)
    std::array<Piece, kMaxStack> stack;
    int top = 0;
    stack[top].v[0] = it.v[0];
    stack[top].v[1] = it.v[1];
    stack[top].v[2] = it.v[2];
    stack[top].n = 3;
    stack[top].hint = t0;
    ++top;
    double got = 0;
    int pieces = 0;
    while (top > 0) {
      if (++pieces > kMaxPieces) return false;
      Piece k = stack[--top];
      bool done = false;
      for (int attempt = 0; attempt < kMaxAttempts && !done; ++attempt) {
        const int t = k.hint;
        double b = 0;
        int worst = 0;
        for (int i = 0; i < k.n; ++i) {
          const double d = dist(k.v[i], t);
          if (d > b) {
            b = d;
            worst = i;
          }
        }
        if (b <= thr) {
          got = std::max(got, b);
          done = true;
          break;
        }
        // the Voronoi-prism planes of t (through an edge, perpendicular to t): cut along the
        // one the piece reaches furthest beyond while keeping corners inside; a piece wholly
        // beyond one moves on to the neighbour across that edge
        const auto& f = o_.triangles[t];
        const Vec3 P[3] = {o_.points[f[0]], o_.points[f[1]], o_.points[f[2]]};
        const Vec3 n = OpenMesh::cross(P[1] - P[0], P[2] - P[0]);
        int cut_edge = -1, out_edge = -1;
        double cut_reach = 0, out_reach = 0;
        std::array<double, kMaxCorners> s_cut{};
        Vec3 m_cut{0, 0, 0};
        if (n.sqrnorm() > 0) {
          for (int e = 0; e < 3; ++e) {
            const Vec3& a = P[e];
            Vec3 m = OpenMesh::cross(P[(e + 1) % 3] - a, n);
            if (OpenMesh::dot(P[(e + 2) % 3] - a, m) > 0) m = -m;
            const double len = m.norm();
            if (!(len > 0)) continue;
            m /= len;
            std::array<double, kMaxCorners> sv;
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            for (int i = 0; i < k.n; ++i) {
              sv[i] = OpenMesh::dot(k.v[i] - a, m);
              lo = std::min(lo, sv[i]);
              hi = std::max(hi, sv[i]);
            }
            if (!(hi > 0)) continue;
            if (lo < 0) {
              if (hi > cut_reach) {
                cut_reach = hi;
                cut_edge = e;
                s_cut = sv;
                m_cut = m;
              }
            } else if (lo > out_reach) {
              out_reach = lo;
              out_edge = e;
            }
          }
        }
        if (out_edge >= 0) {  // wholly beyond an edge: the neighbour there
          const int nb = adj_[3 * t + out_edge];
          if (nb >= 0 && nb != t) {
            k.hint = nb;
            continue;
          }
        }
        if (cut_edge >= 0) {
          Piece in, out;
          bool overflow = false;
          auto push = [&](Piece& q, const Vec3& p) {
            if (q.n == kMaxCorners) overflow = true;
            else q.v[q.n++] = p;
          };
          for (int i = 0; i < k.n && !overflow; ++i) {
            const int j = (i + 1) % k.n;
            if (s_cut[i] <= 0) push(in, k.v[i]);
            if (s_cut[i] >= 0) push(out, k.v[i]);
            if ((s_cut[i] < 0 && s_cut[j] > 0) || (s_cut[i] > 0 && s_cut[j] < 0)) {
              const Vec3 p = k.v[i] + (k.v[j] - k.v[i]) * (s_cut[i] / (s_cut[i] - s_cut[j]));
              push(in, p);
              push(out, p);
            }
          }
          if (overflow || top + 2 > kMaxStack) return false;
          const int nb = adj_[3 * t + cut_edge];
          in.hint = t;
          out.hint = nb >= 0 ? nb : t;
          stack[top++] = out;
          stack[top++] = in;
          ++acc.cuts;
          done = true;
          break;
        }
        // nothing to cut along: the worst corner's own closest triangle
        const Vec3 x = k.v[worst];
        int tq = -1;
        const double dq = other_.distance_hinted(x, t, &tq);
        ++acc.queries;
        acc.lower.offer(dq, key, x, tq, it.base);
        if (dq > thr || tq == t) return false;  // a real distance above thr: L must grow first
        k.hint = tq;
      }
      if (!done) return false;
    }
    upper = std::min(upper, got);
    return true;
  }

 private:
  const TriangleSoup& soup_;
  const ClosestPointIndex& other_;
  const TriangleSoup& o_;
  const std::vector<int>& adj_;  // per triangle of O and edge e (f[e], f[e+1]): the neighbour, or -1
};

// Edge neighbours of a soup: adj[3t + e] = another triangle using the undirected edge
// (f[e], f[e+1]) of t (the next one in triangle order around the edge, so non-manifold
// edges cycle through all their triangles), -1 on a boundary.
std::vector<int> edge_neighbours(const TriangleSoup& s) {
  const std::size_t n = s.triangles.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> e(3 * n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t t) {
    const auto& f = s.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = std::uint32_t(f[k]), v = std::uint32_t(f[(k + 1) % 3]);
      e[3 * t + k] = {(std::uint64_t(std::min(u, v)) << 32) | std::max(u, v), std::uint32_t(3 * t + k)};
    }
  });
  tbb::parallel_sort(e.begin(), e.end());
  std::vector<int> adj(3 * n, -1);
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    while (j < e.size() && e[j].first == e[i].first) ++j;
    if (j - i >= 2)
      for (std::size_t q = i; q < j; ++q) adj[e[q].second] = int(e[q + 1 < j ? q + 1 : i].second / 3);
    i = j;
  }
  return adj;
}

struct Direction {
  const CertifiedInput* in = nullptr;
  std::unique_ptr<Checker> checker;
  std::vector<int> adj;  // edge neighbours of the other soup
  std::vector<Item> items;  // round >= 1
  bool base_round = true;
  Best lower, upper;
  DirectedBound* out = nullptr;
  std::size_t count() const { return base_round ? in->soup->triangles.size() : items.size(); }
};

// The directions' bounds into their DirectedBound (mag: the magnitude of coordinates and the
// diagonal). Every distance is a double-precision computation on points within a few ulps of the
// surfaces (midpoints and cut corners are rounded); the upper bound is rounded up by 1e-12 of
// (value + magnitude), which covers that rounding with a wide margin.
void record_bounds(Direction (&dirs)[2], double mag) {
  for (auto& d : dirs) {
    DirectedBound& o = *d.out;
    const double lo = std::max(0.0, d.lower.value);
    o.lower = lo;  // a computed distance at a computed point, like every sample's
    o.lower_at = d.lower.at;
    o.lower_closest = d.lower.closest;
    o.lower_triangle = d.lower.triangle;
    const double up = std::max(lo, d.upper.value);
    o.upper = up + 1e-12 * (up + mag);
    o.upper_triangle = d.upper.value > lo ? d.upper.triangle : -1;
  }
  // the triangle of S holding a lower-bound point found at a vertex or sample: S's own index
  // is the other direction's `other`
  for (int k = 0; k < 2; ++k) {
    DirectedBound& o = *dirs[k].out;
    if (o.lower_triangle < 0) dirs[1 - k].in->other->distance(o.lower_at, &o.lower_triangle);
  }
}

}  // namespace

void certified_hausdorff(const CertifiedInput& forward, const CertifiedInput& backward, double diag,
                         const HausdorffParams& p, DirectedBound& fwd, DirectedBound& bwd) {
  if (!(p.tolerance > 0) || !(p.tolerance_diag >= 0) || p.max_depth < 0) {
    throw InvalidInput("hausdorff: certified tolerance must be > 0 (got " + std::to_string(p.tolerance) +
                       "), tolerance_diag >= 0 (got " + std::to_string(p.tolerance_diag) +
                       ") and max_depth >= 0 (got " + std::to_string(p.max_depth) + ")");
  }
  Direction dirs[2];
  dirs[0].in = &forward;
  dirs[1].in = &backward;
  dirs[0].out = &fwd;
  dirs[1].out = &bwd;
  // magnitude for the rounding slack: coordinates and the diagonal
  double mag = diag;
  for (auto& d : dirs) {
    d.adj = edge_neighbours(*d.in->other_soup);
    d.checker = std::make_unique<Checker>(*d.in, d.adj);
    const auto& S = *d.in->soup;
    *d.out = DirectedBound{};
    d.out->triangles = S.triangles.size();
    for (const auto& f : S.triangles)
      for (int v : f) {
        for (int c = 0; c < 3; ++c) mag = std::max(mag, std::abs(S.points[v][c]));
        d.lower.offer(d.in->vertex_distance[v], 0, S.points[v], d.in->vertex_closest[v], -1);
      }
    if (d.in->seed_lower > d.lower.value) d.lower.offer(d.in->seed_lower, 0, d.in->seed_at, d.in->seed_closest, -1);
  }
  const double tol_abs = p.tolerance_diag * diag;
  // the direction with the larger starting lower bound goes first in each round: its
  // refinement raises L, which lets the other prune more
  const int order[2] = {dirs[1].lower.value > dirs[0].lower.value ? 1 : 0,
                        dirs[1].lower.value > dirs[0].lower.value ? 0 : 1};
  for (int round = 0;; ++round) {
    bool any = false;
    for (int which : order) {
      Direction& d = dirs[which];
      const double L = p.per_direction ? d.lower.value : std::max(dirs[0].lower.value, dirs[1].lower.value);
      const double thr = L + std::max(p.tolerance * L, tol_abs);
      const std::size_t n = d.count();
      if (n == 0) continue;
      any = true;
      ++d.out->rounds;
      RoundResult r = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, n, 256), RoundResult{},
          [&](const tbb::blocked_range<std::size_t>& range, RoundResult acc) {
            for (std::size_t i = range.begin(); i < range.end(); ++i) {
              const Item it = d.base_round ? d.checker->base(i, *d.in) : d.items[i];
              const std::uint64_t key = (std::uint64_t(round) << 40) | i;
              double upper = 0;
              if (d.checker->check(it, key, thr, upper, acc)) {
                acc.upper.offer(upper, key, Vec3(0, 0, 0), -1, it.base);
              } else if (it.depth >= p.max_depth) {
                acc.upper.offer(upper, key, Vec3(0, 0, 0), -1, it.base);
                ++acc.unresolved;
              } else {
                acc.failing.push_back(std::uint32_t(i));
              }
            }
            return acc;
          },
          [](RoundResult a, RoundResult b) {
            a.merge(b);
            return a;
          });
      std::sort(r.failing.begin(), r.failing.end());
      d.upper.merge(r.upper);
      d.lower.merge(r.lower);
      d.out->cuts += r.cuts;
      d.out->queries += r.queries;
      if (r.unresolved) d.out->converged = false;
      // children of the failing items, with exact distances at the new midpoints
      const std::size_t nf = r.failing.size();
      if (4 * nf > kMaxItems) {
        // too many to refine: their Lipschitz / corner bounds stand
        d.out->converged = false;
        for (std::uint32_t i : r.failing) {
          const Item it = d.base_round ? d.checker->base(i, *d.in) : d.items[i];
          int t = -1;
          const double b = std::min(Checker::lipschitz(it), d.checker->corner_bound(it, &t));
          d.upper.offer(b, (std::uint64_t(round) << 40) | i, Vec3(0, 0, 0), -1, it.base);
        }
        d.items.clear();
        d.base_round = false;
        continue;
      }
      std::vector<Item> next(4 * nf);
      const Best mid = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, nf, 64), Best{},
          [&](const tbb::blocked_range<std::size_t>& range, Best acc) {
            for (std::size_t j = range.begin(); j < range.end(); ++j) {
              const std::size_t i = r.failing[j];
              const Item it = d.base_round ? d.checker->base(i, *d.in) : d.items[i];
              Vec3 m[3];
              double dm[3];
              int nm[3];
              for (int e = 0; e < 3; ++e) {
                const int a = e, b = (e + 1) % 3;
                m[e] = (it.v[a] + it.v[b]) * 0.5;
                dm[e] = d.in->other->distance_hinted(m[e], it.near[a], &nm[e]);
                acc.offer(dm[e], (std::uint64_t(round + 1) << 40) | (3 * j + e), m[e], nm[e], it.base);
              }
              // m0 = mid(v0, v1), m1 = mid(v1, v2), m2 = mid(v2, v0)
              auto child = [&](Item& c, int k0, int k1, int k2, bool mid0, bool mid1, bool mid2) {
                const int ks[3] = {k0, k1, k2};
                const bool ms[3] = {mid0, mid1, mid2};
                for (int q = 0; q < 3; ++q) {
                  c.v[q] = ms[q] ? m[ks[q]] : it.v[ks[q]];
                  c.d[q] = ms[q] ? dm[ks[q]] : it.d[ks[q]];
                  c.near[q] = ms[q] ? nm[ks[q]] : it.near[ks[q]];
                }
                c.base = it.base;
                c.depth = it.depth + 1;
              };
              child(next[4 * j + 0], 0, 0, 2, false, true, true);
              child(next[4 * j + 1], 0, 1, 1, true, false, true);
              child(next[4 * j + 2], 2, 1, 2, true, true, false);
              child(next[4 * j + 3], 0, 1, 2, true, true, true);
            }
            return acc;
          },
          [](Best a, const Best& b) {
            a.merge(b);
            return a;
          });
      d.lower.merge(mid);
      d.out->splits += nf;
      d.out->queries += 3 * nf;
      d.items = std::move(next);
      d.base_round = false;
    }
    if (!any) break;
  }
  record_bounds(dirs, mag);
}

}  // namespace patina
