// cleanup: the splits of failing regions and the smoothing of region borders
// (declarations: cleanup_internal.h).
#include "nodes/segmentation/cleanup_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina::cleanup_detail {

namespace {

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

}  // namespace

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

int smooth_borders(const Setup& c, std::vector<int>& labels, int passes, double base_cos,
                   std::vector<std::pair<int, int>>* record) {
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

}  // namespace patina::cleanup_detail
