#include "nodes/segmentation/sample_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"

namespace patina {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// uniform double in [0, 1) from 53 random bits (same on every platform, unlike
// std::uniform_real_distribution)
double unit(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finalizer: one stream per region
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct RegionGraph {
  const FaceAdjacency& adj;
  const FaceGeometry& geo;
  const std::vector<int>& labels;
  // Dijkstra from `sources` (local ids, distance 0); lowers dist only where it decreases and
  // visits only those faces. local: global face -> local id within the region.
  template <class Local>
  void relax(const std::vector<int>& faces, const Local& local, std::vector<double>& dist,
             const std::vector<int>& sources) const {
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    for (int s : sources) {
      dist[s] = 0;
      q.emplace(0.0, s);
    }
    while (!q.empty()) {
      auto [d, i] = q.top();
      q.pop();
      if (d > dist[i]) continue;
      const int f = faces[i];
      const int r = labels[f];
      for (int k = 0; k < 3; ++k) {
        const int g = adj.pass(f, k);
        if (g < 0 || labels[g] != r) continue;
        const int j = local(g);
        const double nd = d + (geo.centroid[f] - geo.centroid[g]).norm();
        if (nd < dist[j]) {
          dist[j] = nd;
          q.emplace(nd, j);
        }
      }
    }
  }
};

}  // namespace

Generators sample_regions(const TriMesh& tm, const Partition& part, const Constraints* constraints,
                          const SampleRegionsParams& p, SampleRegionsInfo* info) {
  const OMesh& mesh = tm.mesh;
  const int nf = int(mesh.n_faces());
  const std::string where = "sample-regions";
  if (nf == 0) throw InvalidInput(where + ": the mesh has no faces");
  if (int(part.labels.size()) != nf) {
    throw InvalidInput(where + ": the partition labels " + std::to_string(part.labels.size()) +
                       " faces but the mesh has " + std::to_string(nf) +
                       "; connect a partition of the same mesh");
  }
  for (int f = 0; f < nf; ++f) {
    if (part.labels[f] < 0 || part.labels[f] >= part.num_regions) {
      throw InvalidInput(where + ": face " + std::to_string(f) + " has label " +
                         std::to_string(part.labels[f]) + " outside [0, " +
                         std::to_string(part.num_regions) + ")");
    }
  }
  sample_regions_params().check(p);
  const int nr = part.num_regions;
  std::vector<std::vector<Generators::Seed>> per_region(nr);
  std::vector<std::vector<double>> dseq(nr);
  std::vector<int> kept(nr, 0);
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    const FaceGeometry geo = face_geometry(mesh);
    const FaceAdjacency adj = face_adjacency(mesh, constraints);
    const LabelFaces lf = label_faces(part.labels, nr);
    std::vector<int> local_id(nf, -1);  // regions are disjoint: safe to fill in parallel
    const RegionGraph graph{adj, geo, part.labels};
    tbb::parallel_for(tbb::blocked_range<int>(0, nr, 1), [&](const tbb::blocked_range<int>& rr) {
      for (int r = rr.begin(); r < rr.end(); ++r) {
        const std::vector<int> faces(lf.begin(r), lf.end(r));
        const int fr = int(faces.size());
        if (fr == 0) continue;
        for (int i = 0; i < fr; ++i) local_id[faces[i]] = i;
        auto local = [&](int g) { return local_id[g]; };
        // boundary faces: an edge on the mesh boundary, a constraint or another region
        std::vector<int> boundary, interior;
        for (int i = 0; i < fr; ++i) {
          const int f = faces[i];
          bool b = false;
          for (int k = 0; k < 3; ++k) {
            const int g = adj.pass(f, k);
            if (g < 0 || part.labels[g] != r) b = true;
          }
          (b ? boundary : interior).push_back(i);
        }
        std::vector<double> d_boundary(fr, kInf);
        if (!boundary.empty()) graph.relax(faces, local, d_boundary, boundary);
        const std::vector<int>& pool = interior.empty() ? boundary : interior;
        // area-uniform samples on the pool
        std::vector<double> cum(pool.size());
        double acc = 0;
        for (std::size_t i = 0; i < pool.size(); ++i) cum[i] = acc += geo.area[faces[pool[i]]] + 1e-300;
        std::mt19937_64 rng(mix(std::uint64_t(p.seed) ^ mix(std::uint64_t(r))));
        const int ns = std::max(1, int(std::floor(p.sample_fraction * fr)));
        std::vector<int> sface(ns);
        std::vector<Vec3> spoint(ns);
        for (int s = 0; s < ns; ++s) {
          const double u = unit(rng) * acc;
          const std::size_t i = std::min<std::size_t>(
              std::upper_bound(cum.begin(), cum.end(), u) - cum.begin(), pool.size() - 1);
          sface[s] = pool[i];
          double a = unit(rng), b = unit(rng);
          if (a + b > 1) a = 1 - a, b = 1 - b;
          const auto fh = OMesh::FaceHandle(faces[pool[i]]);
          Vec3 q[3];
          int k = 0;
          for (auto v : mesh.fv_range(fh)) q[k++ % 3] = mesh.point(v);
          spoint[s] = q[0] + a * (q[1] - q[0]) + b * (q[2] - q[0]);
        }
        // s_0: farthest from the boundary (closed regions without boundary: the first sample)
        int s0 = 0;
        for (int s = 1; s < ns; ++s)
          if (d_boundary[sface[s]] > d_boundary[sface[s0]]) s0 = s;
        const int nmax = std::max(1, std::min(ns, int(std::floor(p.max_fraction * fr))));
        std::vector<int> chosen = {s0};
        std::vector<double> d = {d_boundary[sface[s0]]};
        std::vector<double> d_sel(fr, kInf);
        graph.relax(faces, local, d_sel, {sface[s0]});
        using Item = std::pair<double, int>;  // max-heap, lazy: stale entries re-pushed
        auto cmp = [](const Item& a, const Item& b) {
          return a.first < b.first || (a.first == b.first && a.second > b.second);
        };
        std::priority_queue<Item, std::vector<Item>, decltype(cmp)> heap(cmp);
        for (int s = 0; s < ns; ++s)
          if (s != s0) heap.emplace(d_sel[sface[s]], s);
        while (int(chosen.size()) < nmax && !heap.empty()) {
          auto [ds, s] = heap.top();
          heap.pop();
          const double cur = d_sel[sface[s]];
          if (cur < ds) {
            heap.emplace(cur, s);
            continue;
          }
          if (!(cur > 0) || !std::isfinite(cur)) break;  // every sample is on a chosen face
          chosen.push_back(s);
          d.push_back(cur);
          graph.relax(faces, local, d_sel, {sface[s]});
        }
        // N_0: keep the samples before the largest drop of the max-min distance
        int n0 = 1;
        double best = -kInf;
        for (std::size_t i = 1; i < d.size(); ++i) {
          const double prev = std::isfinite(d[i - 1]) ? d[i - 1] : 0.0;
          const double jump = prev - d[i];
          if (jump > best) best = jump, n0 = int(i);
        }
        if (d.size() <= 1) n0 = 1;
        for (int i = 0; i < n0; ++i) {
          const int s = chosen[i];
          per_region[r].push_back({faces[sface[s]], r, spoint[s]});
        }
        dseq[r] = std::move(d);
        kept[r] = n0;
      }
    });
  });
  Generators out;
  for (auto& v : per_region) out.seeds.insert(out.seeds.end(), v.begin(), v.end());
  if (info) {
    info->distances = std::move(dseq);
    info->kept = std::move(kept);
  }
  return out;
}

const ParamBinding<SampleRegionsParams>& sample_regions_params() {
  using P = SampleRegionsParams;
  static const auto b = ParamBinding<P>("sample-regions")
      .integer("seed", &P::seed, std::nullopt, std::nullopt, "random seed")
      .real("sample_fraction", &P::sample_fraction, 1e-6, 4, "candidate samples per region face (F_R/2)")
      .real("max_fraction", &P::max_fraction, 1e-6, 1, "farthest-first samples per region face (F_R/4)")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_sample_regions_spec() {
  NodeSpec s;
  s.type = "sample-regions";
  s.doc = "spatial-CVT generators per region: farthest-first samples cut at the largest jump (Algorithm 2)";
  s.inputs = {{"mesh", "TriMesh", "input mesh"}, {"partition", "Partition", "P_N"},
              {"constraints", "Constraints", "distances do not cross these edges", true}};
  s.outputs = {{"generators", "Generators", "N_0 seeds per region"}};
  s.params = sample_regions_params().specs();
  s.bound_params = sample_regions_params().echo();
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    const auto p = sample_regions_params().read(ps);
    return NodeOutputs{{"generators", share_value(sample_regions(i.get<TriMesh>("mesh"), i.get<Partition>("partition"),
                                                                  i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

}  // namespace patina
