#include "nodes/paint/merge_charts.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"
#include "nodes/paint/atlas_metrics.h"

namespace patina {

namespace {

// (a): edge-connected (checked by the flattening), one boundary loop, V - E + F = 1, and
// every boundary vertex on exactly two boundary edges (no pinch). `faces` sorted.
bool is_disk(const MeshArrays& m, const std::vector<int>& faces) {
  std::vector<int> verts;
  verts.reserve(faces.size() * 3);
  for (int f : faces)
    for (int v : m.faces[f]) verts.push_back(v);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto local = [&](int v) { return int(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin()); };
  long long interior_half = 0;
  std::vector<std::array<int, 2>> boundary;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int g = m.adjacent[f][k];
      if (g >= 0 && std::binary_search(faces.begin(), faces.end(), g))
        ++interior_half;
      else
        boundary.push_back({local(m.faces[f][k]), local(m.faces[f][(k + 1) % 3])});
    }
  if (boundary.empty()) return false;  // closed: not a disk
  const long long edges = interior_half / 2 + static_cast<long long>(boundary.size());
  if (static_cast<long long>(verts.size()) - edges + static_cast<long long>(faces.size()) != 1) return false;
  std::vector<int> degree(verts.size(), 0), root(verts.size());
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  for (const auto& e : boundary) {
    if (++degree[e[0]] > 2 || ++degree[e[1]] > 2) return false;
    root[find(e[0])] = find(e[1]);
  }
  int loops = 0;
  for (std::size_t i = 0; i < verts.size(); ++i) loops += degree[i] > 0 && find(int(i)) == int(i);
  return loops == 1;
}

double linf_stretch(const MeshArrays& m, const FlatChart& c) {
  double s = 0;
  for (std::size_t i = 0; i < c.faces.size(); ++i) {
    const auto& t = m.faces[c.faces[i]];
    s = std::max(s, face_stretch(m.points[t[0]], m.points[t[1]], m.points[t[2]], c.uv[i][0], c.uv[i][1],
                                 c.uv[i][2]).linf);
  }
  return s;
}

std::vector<int> merged(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out(a.size() + b.size());
  std::merge(a.begin(), a.end(), b.begin(), b.end(), out.begin());
  return out;
}

// Normal spread 1 - min n.h of a face set over its height direction.
double spread(const MeshArrays& m, const std::vector<int>& faces) {
  const Vec3 h = chart_height_direction(m, faces);
  double lo = 1;
  for (int f : faces) lo = std::min(lo, OpenMesh::dot(m.normals[f], h));
  return 1 - lo;
}

struct Candidate {
  double cost;
  int a, b;          // a < b
  int version_a, version_b;
  bool operator>(const Candidate& o) const { return std::tie(cost, a, b) > std::tie(o.cost, o.a, o.b); }
};

enum class Verdict { Merge, Topology, HeightField, Stretch };

struct Judged {
  Verdict verdict = Verdict::Topology;
  std::vector<int> faces;  // the union, kept when it merges
};

Judged judge(const MeshArrays& m, std::vector<int> u, const ChartFlattenParams& fp, double max_stretch) {
  Judged j;
  if (!is_disk(m, u)) return j;
  FlatChart chart;
  j.verdict = Verdict::HeightField;
  if (!flatten_whole_chart(m, u, fp, chart)) return j;
  j.verdict = Verdict::Stretch;
  if (!(linf_stretch(m, chart) <= max_stretch)) return j;
  j.verdict = Verdict::Merge;
  j.faces = std::move(u);
  return j;
}

void check_inputs(const std::string& where, const TriMesh& mesh, const Partition& partition) {
  const int nf = int(mesh.num_faces());
  if (nf == 0) throw InvalidInput(where + ": the mesh has no faces");
  if (int(partition.labels.size()) != nf)
    throw InvalidInput(where + ": the partition has " + std::to_string(partition.labels.size()) +
                       " labels for " + std::to_string(nf) + " faces; wire the partition computed on this mesh");
  for (int f = 0; f < nf; ++f) {
    const int l = partition.labels[f];
    if (l < 0 || l >= partition.num_regions)
      throw InvalidInput(where + ": face " + std::to_string(f) + " has region " + std::to_string(l) + ", outside [0, " +
                         std::to_string(partition.num_regions) + "); every face needs a region of the partition");
  }
}

// Start from the charts the atlas would make of the partition: regions it would split are
// split as it splits them, and charts over the stretch bound are bisected, again until each
// region flattens to one chart within the bound (each round that splits adds regions, so this
// ends; a single face flattens with stretch 1). Relabels `labels`; returns the region count.
int starting_charts(const MeshArrays& m, const ChartFlattenParams& fp, const MergeChartsParams& p,
                    const std::string& where, std::vector<int>& labels, MergeChartsStats& st) {
  int nr = compact_labels(labels);  // drops empty regions
  // the faces of flatten_charts' charts do not depend on the relaxation (it only changes
  // layouts), so the splitting rounds project only, and one relaxed round measures stretch
  ChartFlattenParams split_only = fp;
  split_only.relax = ChartRelax::None;
  for (;;) {
    for (;;) {
      const std::vector<FlatChart> pieces = flatten_charts(m, labels, split_only);
      if (int(pieces.size()) == nr) break;
      nr = 0;
      for (const auto& c : pieces) {
        for (int f : c.faces) labels[f] = nr;
        ++nr;
      }
    }
    const std::vector<FlatChart> start = flatten_charts(m, labels, fp);
    if (int(start.size()) != nr)
      throw Error(where + ": the relaxed flattening split a region the projection kept whole");
    bool changed = false;
    std::vector<double> stretch(start.size());
    tbb::task_arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic).execute([&] {
      tbb::parallel_for(std::size_t(0), start.size(), [&](std::size_t c) { stretch[c] = linf_stretch(m, start[c]); });
    });
    for (std::size_t c = 0; c < start.size(); ++c) {
      if (start[c].faces.size() < 2 || !(stretch[c] > p.max_stretch)) continue;
      const auto halves = bisect_faces(m, start[c].faces);
      if (halves[0].empty() || halves[1].empty()) continue;
      for (int f : halves[1]) labels[f] = nr;
      ++nr;
      ++st.split_for_stretch;
      changed = true;
    }
    if (!changed) break;
  }
  return nr;
}

// The regions' faces and their neighbours across edges, split into those a merge may join
// and those a constraint edge separates.
struct RegionGraph {
  std::vector<std::vector<int>> faces;
  std::vector<std::set<int>> nbrs, forbidden;
};

RegionGraph region_graph(const FaceAdjacency& adj, const std::vector<int>& labels, int nr) {
  const int nf = int(labels.size());
  RegionGraph rg;
  auto& faces = rg.faces;
  auto& nbrs = rg.nbrs;
  auto& forbidden = rg.forbidden;
  faces.resize(nr);
  for (int f = 0; f < nf; ++f) faces[labels[f]].push_back(f);
  nbrs.resize(nr);
  forbidden.resize(nr);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = adj.nbr[3 * f + k];
      if (g < 0) continue;
      const int a = labels[f], b = labels[g];
      if (a == b) continue;
      (adj.cut[3 * f + k] ? forbidden : nbrs)[a].insert(b);
    }
  for (int r = 0; r < nr; ++r)
    for (int q : forbidden[r]) nbrs[r].erase(q);

  return rg;
}

// The greedy merging: cheapest candidate first, each judged on the merged faces (disk, height
// field, stretch); merges the regions of `rg` in place.
void merge_greedily(const MeshArrays& m, const ChartFlattenParams& fp, const MergeChartsParams& p, int nr,
                    RegionGraph& rg, MergeChartsStats& st) {
  auto& faces = rg.faces;
  auto& nbrs = rg.nbrs;
  auto& forbidden = rg.forbidden;
  std::vector<int> version(nr, 0);
  std::vector<char> alive(nr, 1);
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> queue;
  auto consider = [&](int a, int b, std::vector<Candidate>& out) {
    if (a > b) std::swap(a, b);
    const double c = spread(m, merged(faces[a], faces[b]));
    if (c <= 1 - p.min_cos) out.push_back({c, a, b, version[a], version[b]});  // else (b) fails for good
  };
  tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    {
      std::vector<std::array<int, 2>> pairs;
      for (int a = 0; a < nr; ++a)
        for (int b : nbrs[a])
          if (a < b) pairs.push_back({a, b});
      std::vector<std::vector<Candidate>> found(pairs.size());
      tbb::parallel_for(std::size_t(0), pairs.size(), [&](std::size_t i) { consider(pairs[i][0], pairs[i][1], found[i]); });
      for (auto& v : found)
        for (auto& c : v) queue.push(c);
    }
    // Verdicts depend only on the two regions' faces, i.e. on (a, b, version_a, version_b):
    // the next few live candidates are judged in parallel ahead of time and cached, and the
    // queue is still consumed one candidate at a time, so the merges are those of the serial
    // greedy whatever the thread count.
    std::map<std::array<int, 4>, Judged> judged;
    const std::size_t ahead = std::size_t(std::max(2, 2 * tbb::this_task_arena::max_concurrency()));
    auto live = [&](const Candidate& c) {
      return alive[c.a] && alive[c.b] && version[c.a] == c.version_a && version[c.b] == c.version_b;
    };
    auto key = [](const Candidate& c) { return std::array<int, 4>{c.a, c.b, c.version_a, c.version_b}; };
    while (!queue.empty()) {
      const Candidate c = queue.top();
      queue.pop();
      if (!live(c)) continue;
      if (!judged.count(key(c))) {
        std::vector<Candidate> batch = {c};
        std::vector<Candidate> held;
        while (batch.size() < ahead && !queue.empty()) {
          const Candidate d = queue.top();
          queue.pop();
          if (!live(d)) continue;
          held.push_back(d);
          if (!judged.count(key(d))) batch.push_back(d);
        }
        for (const auto& d : held) queue.push(d);
        std::vector<Judged> out(batch.size());
        tbb::parallel_for(std::size_t(0), batch.size(), [&](std::size_t i) {
          out[i] = judge(m, merged(faces[batch[i].a], faces[batch[i].b]), fp, p.max_stretch);
        });
        for (std::size_t i = 0; i < batch.size(); ++i) judged[key(batch[i])] = std::move(out[i]);
      }
      auto it = judged.find(key(c));
      Judged j = std::move(it->second);
      judged.erase(it);
      if (j.verdict == Verdict::Topology) ++st.rejected_topology;
      if (j.verdict == Verdict::HeightField) ++st.rejected_height_field;
      if (j.verdict == Verdict::Stretch) ++st.rejected_stretch;
      if (j.verdict != Verdict::Merge) continue;
      std::vector<int> u = std::move(j.faces);
      for (auto e = judged.begin(); e != judged.end();)  // cached verdicts on c.a or c.b go stale
        e = (e->first[0] == c.a || e->first[1] == c.a || e->first[0] == c.b || e->first[1] == c.b) ? judged.erase(e)
                                                                                                   : std::next(e);
      ++st.merges;
      const int s = c.a, o = c.b;  // the smaller id survives
      faces[s] = std::move(u);
      faces[o].clear();
      alive[o] = 0;
      ++version[s];
      for (int q : nbrs[o]) {
        nbrs[q].erase(o);
        if (q != s) nbrs[q].insert(s), nbrs[s].insert(q);
      }
      for (int q : forbidden[o]) {
        forbidden[q].erase(o);
        forbidden[q].insert(s);
        forbidden[s].insert(q);
      }
      nbrs[s].erase(o);
      nbrs[s].erase(s);
      for (int q : forbidden[s]) nbrs[s].erase(q), nbrs[q].erase(s);
      nbrs[o].clear();
      forbidden[o].clear();
      const std::vector<int> around(nbrs[s].begin(), nbrs[s].end());
      std::vector<std::vector<Candidate>> found(around.size());
      tbb::parallel_for(std::size_t(0), around.size(), [&](std::size_t i) { consider(s, around[i], found[i]); });
      for (auto& v : found)
        for (auto& cand : v) queue.push(cand);
    }
  });

}

}  // namespace

Partition merge_charts(const TriMesh& mesh, const Partition& partition, const Constraints* constraints,
                       const MergeChartsParams& p, MergeChartsStats* stats) {
  const std::string where = "merge-charts" + (mesh.source_name.empty() ? "" : " (" + mesh.source_name + ")");
  check_inputs(where, mesh, partition);
  const int nf = int(mesh.num_faces());
  merge_charts_params().check(p);
  const MeshArrays m = MeshArrays::from(mesh);
  const FaceAdjacency adj = face_adjacency(mesh.mesh, constraints);  // checks the constraint edges
  ChartFlattenParams fp;
  fp.min_cos = p.min_cos;
  fp.relax = p.relax;
  fp.threads = p.threads;
  MergeChartsStats st;
  std::vector<int> labels = partition.labels;
  const int nr = starting_charts(m, fp, p, where, labels, st);
  RegionGraph rg = region_graph(adj, labels, nr);
  st.regions_in = partition.num_regions;
  st.charts_in = nr;
  merge_greedily(m, fp, p, nr, rg, st);

  Partition out;
  out.labels.assign(nf, -1);
  for (int r = 0; r < nr; ++r)
    for (int f : rg.faces[r]) out.labels[f] = r;
  out.num_regions = compact_labels(out.labels);
  out.regions = region_table(face_geometry(mesh.mesh), out.labels, out.num_regions);
  st.regions_out = out.num_regions;
  if (stats) *stats = st;
  return out;
}

const ParamBinding<MergeChartsParams>& merge_charts_params() {
  using P = MergeChartsParams;
  static const auto b = ParamBinding<P>("merge-charts")
      .real("min_cos", &P::min_cos, 0.01, 0.99,
            "height-field bound: every face normal n of a merged chart has n.h >= min_cos (keep >= the atlas' min_cos)")
      .real("max_stretch", &P::max_stretch, 1, std::nullopt,
            "largest Sander L-infinity stretch of a merged chart's flattening")
      .choice("relax", &P::relax, {{ChartRelax::None, "none"}, {ChartRelax::Lscm, "lscm"}},
              "the flattening whose stretch is bounded; match the atlas' relax")
      .integer("threads", &P::threads, 0, 1024, "0 = all cores").no_effect();
  return b;
}

NodeSpec make_merge_charts_spec() {
  NodeSpec s;
  s.type = "merge-charts";
  s.version = 1;
  s.doc = "fewer, larger atlas charts: greedy merge of neighbouring regions that stay height-field disks "
          "within a stretch bound, never across a constraint";
  s.inputs = {{"mesh", "TriMesh", "the surface"},
              {"partition", "Partition", "the regions to merge (normally P_N)"},
              {"constraints", "Constraints", "edges no chart may cross (the ones P_N was clipped at)", true}};
  s.outputs = {{"partition", "Partition", "the merged charts, for the atlas"}};
  s.params = merge_charts_params().specs();
  s.bound_params = merge_charts_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) {
    const auto p = merge_charts_params().read(ps);
    MergeChartsStats st;
    auto part = share_value(merge_charts(in.get<TriMesh>("mesh"), in.get<Partition>("partition"),
                                         in.get_opt<Constraints>("constraints"), p, &st));
    ctx.log(std::to_string(st.regions_in) + " regions, " + std::to_string(st.charts_in) + " charts as flattened (" +
            std::to_string(st.split_for_stretch) + " bisections for stretch) -> " +
            std::to_string(st.regions_out) + " charts (" +
            std::to_string(st.merges) + " merges; refused: " + std::to_string(st.rejected_topology) + " not a disk, " +
            std::to_string(st.rejected_height_field) + " not a height field, " +
            std::to_string(st.rejected_stretch) + " over the stretch bound)");
    return NodeOutputs{{"partition", part}};
  };
  return s;
}

}  // namespace patina
