#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/cleanup_internal.h"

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

using namespace cleanup_detail;

namespace {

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

// per region, the status and split kind of the previous round (`st`, `kinds` for `prev_labels`)
// when neither its face set nor any neighbour changed (check_all's reuse)
void reusable_statuses(const FaceAdjacency& adj, const std::vector<int>& labels, int n, const std::vector<int>& prev_labels,
                       const std::vector<RegionStatus>& st, const std::vector<Split>& kinds,
                       std::vector<const RegionStatus*>& reuse, std::vector<Split>& reuse_kind) {
  const int nf = int(labels.size());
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

// each region in `through` (fewer than 3 corners, small) cuts the neighbour sharing its longest
// non-constraint boundary, not split this round, in two through it (sub: 0 / 1 per face of that
// neighbour)
void cut_neighbours_through(const FaceGeometry& geo, const FaceAdjacency& adj, const LabelFaces& lf,
                            const std::vector<int>& labels, int n, const std::vector<int>& through,
                            const std::vector<Split>& kinds, std::vector<int>& sub) {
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
}

// the last-resort dissolution (see cleanup): up to kDissolvePasses passes
void dissolve_failing(const Setup& c, std::vector<int>& labels, int& n, const std::vector<int>& parent_face,
                      std::vector<RegionStatus>& st, CleanupResult& res) {
  const CleanupParams& p = c.p;
  const int nf = int(labels.size());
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
      if (!prev_labels.empty()) reusable_statuses(adj, labels, n, prev_labels, st, kinds, reuse, reuse_kind);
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
      cut_neighbours_through(geo, adj, lf, labels, n, through, kinds, sub);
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
    dissolve_failing(c, labels, n, parent_face, st, res);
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
