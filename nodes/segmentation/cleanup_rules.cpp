// cleanup: the checks of rules R1-R4 on a region (docs/segmentation.md) and the merge-back
// that relies on them (declarations: cleanup_internal.h).
#include "nodes/segmentation/cleanup_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina::cleanup_detail {

namespace {

struct BoundaryHalfedge {
  int from, to, side;  // side: label across, -1 = mesh boundary
  bool cut;
};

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

// the region's vertices (faces [fb, fe)), each once
std::vector<int> region_vertices(const Setup& c, Scratch& sc, const int* fb, const int* fe) {
  const std::size_t nv = c.mesh.n_vertices();
  const int nfr = int(fe - fb);
  std::vector<int> verts;
  verts.reserve(nfr + 2);
  const unsigned mark = sc.next(nv);
  for (const int* it = fb; it != fe; ++it)
    for (int k = 0; k < 3; ++k) {
      const int v = c.adj.from[3 * std::size_t(*it) + k];
      if (sc.stamp[v] != mark) sc.stamp[v] = mark, verts.push_back(v);
    }
  return verts;
}

// R1's plane distance: the plane through the mid-range of heights along h (the center of the
// region's box in a frame with third axis h); tolerance relative to the axis-aligned bbox diagonal
void check_plane(const Setup& c, const std::vector<int>& verts, const Vec3& h, RegionStatus& st) {
  auto fail = [&](bool& flag, const std::string& why) { add_failure(st, flag, why); };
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
}

// R2: Euler characteristic and boundary loops (nverts: the region's vertex count). bh: the
// region's boundary halfedges; loop: indices into bh of its first loop, in boundary order (region
// on the left).
template <class Lab>
void check_topology(const Setup& c, const Lab& lab, int r, const int* fb, const int* fe, std::size_t nverts,
                    Scratch& sc, RegionStatus& st, std::vector<BoundaryHalfedge>& bh, std::vector<int>& loop) {
  const std::size_t nv = c.mesh.n_vertices();
  const int nfr = int(fe - fb);
  auto fail = [&](bool& flag, const std::string& why) { add_failure(st, flag, why); };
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
  const long long chi = (long long)nverts - (3LL * nfr + nb) / 2 + nfr;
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
}

// R3's corners of the region's boundary loop: positions in loop (the corner is bh[loop[i]].from)
template <class Lab>
std::vector<int> region_corners(const Setup& c, const Lab& lab, const std::vector<BoundaryHalfedge>& bh,
                                const std::vector<int>& loop) {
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
  return corner;
}

// R3's convexity and approximation of a boundary loop with at least 3 corners, in the plane of
// axes fu, fw
void check_polygon(const Setup& c, const std::vector<BoundaryHalfedge>& bh, const std::vector<int>& loop,
                   const std::vector<int>& corner, const Vec3& fu, const Vec3& fw, RegionStatus& st) {
  const int n = int(loop.size());
  const int ncorners = int(corner.size());
  auto fail = [&](bool& flag, const std::string& why) { add_failure(st, flag, why); };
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


// `lab(f)`: the label of face f (cleanup's merge pass evaluates unions through a relabelling view)
template <class Lab>
RegionStatus evaluate(const Setup& c, const Lab& lab, int r, const int* fb, const int* fe, const Vec3& h,
                      Split& split, bool quick = false) {
  // quick: stop at the first failing rule (the merge pass only needs pass / fail)
  RegionStatus st;
  Scratch& sc = tl_scratch;
  split = Split::None;
  auto fail = [&](bool& flag, const std::string& why) { add_failure(st, flag, why); };
  for (const int* it = fb; it != fe; ++it) st.area += c.geo.area[*it];
  // R1: normals and plane distance
  const double cosmin = std::cos(c.p.normal_tol_deg * M_PI / 180.0);
  int off = 0;
  for (const int* it = fb; it != fe; ++it)
    if (c.geo.area[*it] > 0 && !(OpenMesh::dot(c.geo.normal[*it], h) > cosmin)) ++off;
  if (off) fail(st.r1, "R1: " + std::to_string(off) + " face normals outside " + fmt(c.p.normal_tol_deg) + " deg of h");
  if (quick && !st.r1) return st;
  const std::vector<int> verts = region_vertices(c, sc, fb, fe);
  const Vec3 axis = std::abs(h[0]) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 fu = OpenMesh::cross(h, axis).normalized(), fw = OpenMesh::cross(h, fu);
  check_plane(c, verts, h, st);
  if (quick && !st.r1) return st;
  // R2: Euler characteristic and boundary loops
  std::vector<BoundaryHalfedge> bh;
  std::vector<int> loop;  // indices into bh, in boundary order (region on the left)
  check_topology(c, lab, r, fb, fe, verts.size(), sc, st, bh, loop);
  if (quick && !st.r2) return st;
  // R3: corners, convexity, approximation
  int ncorners = 0;
  if (st.r2) {
    const std::vector<int> corner = region_corners(c, lab, bh, loop);
    ncorners = int(corner.size());
    if (ncorners < 3) {
      fail(st.r3, "R3: " + std::to_string(ncorners) + " corners");
    } else {
      check_polygon(c, bh, loop, corner, fu, fw, st);
    }
  }
  st.corners = ncorners;
  check_size(c, st);
  if (!st.r1) split = Split::Normal;
  else if (!st.r2 || !st.r3 || !st.r4) split = (st.r2 && ncorners < 3) ? Split::Spatial3 : Split::Spatial2;
  return st;
}

}  // namespace

std::vector<RegionStatus> check_all(const Setup& c, const std::vector<int>& labels, int n,
                                    std::vector<Split>* kinds, std::vector<Partition::Region>* table_out,
                                    const std::vector<const RegionStatus*>& reuse,
                                    const std::vector<Split>& reuse_kind) {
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

}  // namespace patina::cleanup_detail
