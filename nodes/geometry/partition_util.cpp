#include "nodes/geometry/partition_util.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "framework/errors.h"

namespace patina {

FaceGeometry face_geometry(const OMesh& mesh) {
  const int nf = int(mesh.n_faces());
  FaceGeometry g;
  g.area.resize(nf);
  g.centroid.resize(nf);
  g.normal.resize(nf);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      auto fh = OMesh::FaceHandle(f);
      Vec3 p[3];
      int k = 0;
      for (auto v : mesh.fv_range(fh)) {
        if (k < 3) p[k] = mesh.point(v);
        ++k;
      }
      const Vec3 c = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
      const double len = c.norm();
      g.area[f] = 0.5 * len;
      g.centroid[f] = (p[0] + p[1] + p[2]) / 3.0;
      g.normal[f] = len > 0 ? c / len : Vec3(0, 0, 0);
    }
  });
  return g;
}

FaceAdjacency face_adjacency(const OMesh& mesh, const Constraints* constraints) {
  const int nf = int(mesh.n_faces());
  std::vector<std::uint8_t> edge_cut(mesh.n_edges(), 0);
  if (constraints) {
    for (const auto& e : constraints->edges) {
      if (e.v0 < 0 || e.v1 < 0 || e.v0 >= int(mesh.n_vertices()) || e.v1 >= int(mesh.n_vertices())) {
        throw InvalidInput("constraints: edge (" + std::to_string(e.v0) + ", " + std::to_string(e.v1) +
                           ") has a vertex id outside [0, " + std::to_string(mesh.n_vertices()) +
                           "); were the constraints made for another mesh?");
      }
      auto h = mesh.find_halfedge(OMesh::VertexHandle(e.v0), OMesh::VertexHandle(e.v1));
      if (!h.is_valid()) {
        throw InvalidInput("constraints: (" + std::to_string(e.v0) + ", " + std::to_string(e.v1) +
                           ") is not an edge of the mesh; constraint curves must follow mesh "
                           "edges (load-constraints joins points by edge paths)");
      }
      edge_cut[mesh.edge_handle(h).idx()] = 1;
    }
  }
  FaceAdjacency a;
  a.num_faces = nf;
  a.nbr.resize(3 * std::size_t(nf));
  a.cut.resize(3 * std::size_t(nf));
  a.length.resize(3 * std::size_t(nf));
  a.from.resize(3 * std::size_t(nf));
  a.to.resize(3 * std::size_t(nf));
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      int k = 0;
      for (auto h : mesh.fh_range(OMesh::FaceHandle(f))) {
        if (k >= 3) break;
        const std::size_t i = 3 * std::size_t(f) + k;
        auto oh = mesh.opposite_halfedge_handle(h);
        a.nbr[i] = mesh.is_boundary(oh) ? -1 : mesh.face_handle(oh).idx();
        a.cut[i] = edge_cut[mesh.edge_handle(h).idx()];
        a.from[i] = mesh.from_vertex_handle(h).idx();
        a.to[i] = mesh.to_vertex_handle(h).idx();
        a.length[i] = (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).norm();
        ++k;
      }
    }
  });
  return a;
}

int connected_components(const FaceAdjacency& adj, const std::vector<int>& labels,
                         std::vector<int>& comp) {
  const int nf = adj.num_faces;
  comp.assign(nf, -1);
  std::vector<int> stack;
  int n = 0;
  for (int s = 0; s < nf; ++s) {
    if (comp[s] >= 0) continue;
    comp[s] = n;
    stack.push_back(s);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int g = adj.pass(f, k);
        if (g >= 0 && comp[g] < 0 && labels[g] == labels[f]) {
          comp[g] = n;
          stack.push_back(g);
        }
      }
    }
    ++n;
  }
  return n;
}

int split_constraint_crossings(const FaceAdjacency& adj, std::vector<int>& labels, int num_labels) {
  const int nf = adj.num_faces;
  std::vector<int> owner(nf, -1);
  std::vector<int> queue;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = 3 * std::size_t(f) + k;
      const int g = adj.nbr[i];
      if (!adj.cut[i] || g < 0 || g < f || labels[g] != labels[f]) continue;
      // grow f's side (keeps the label) and g's side (new label) together, hop by hop
      const int l = labels[f], nl = num_labels++;
      queue.assign({f, g});
      owner[f] = l;
      owner[g] = nl;
      std::vector<int> touched = {f, g};
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const int a = queue[q];
        for (int j = 0; j < 3; ++j) {
          const int b = adj.pass(a, j);
          if (b < 0 || labels[b] != l || owner[b] >= 0) continue;
          owner[b] = owner[a];
          queue.push_back(b);
          touched.push_back(b);
        }
      }
      for (int t : touched) {
        labels[t] = owner[t];
        owner[t] = -1;
      }
    }
  }
  return num_labels;
}

int compact_labels(std::vector<int>& labels) {
  int maxl = -1;
  for (int l : labels) maxl = std::max(maxl, l);
  std::vector<int> remap(maxl + 1, -1);
  int n = 0;
  for (int& l : labels) {
    if (remap[l] < 0) remap[l] = n++;
    l = remap[l];
  }
  return n;
}

LabelFaces label_faces(const std::vector<int>& labels, int num_labels) {
  LabelFaces lf;
  lf.offsets.assign(num_labels + 1, 0);
  for (int l : labels) ++lf.offsets[l + 1];
  for (int l = 0; l < num_labels; ++l) lf.offsets[l + 1] += lf.offsets[l];
  lf.faces.resize(labels.size());
  std::vector<int> pos(lf.offsets.begin(), lf.offsets.end() - 1);
  for (int f = 0; f < int(labels.size()); ++f) lf.faces[pos[labels[f]]++] = f;
  return lf;
}

int merge_small_components(const FaceAdjacency& adj, std::vector<int>& labels, int num_labels,
                           int min_faces, const std::vector<int>& group_of_label,
                           const std::vector<char>& mergeable) {
  if (min_faces <= 1 || num_labels <= 1) return num_labels;
  LabelFaces lf = label_faces(labels, num_labels);
  // union-find over labels; members of each root kept for the boundary scans
  std::vector<int> root(num_labels), size(num_labels);
  std::iota(root.begin(), root.end(), 0);
  for (int l = 0; l < num_labels; ++l) size[l] = lf.count(l);
  std::vector<std::vector<int>> members(num_labels);
  for (int l = 0; l < num_labels; ++l) members[l] = {l};
  auto find = [&](int x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  std::vector<int> small;
  for (int l = 0; l < num_labels; ++l)
    if (size[l] < min_faces && (mergeable.empty() || mergeable[l])) small.push_back(l);
  std::stable_sort(small.begin(), small.end(), [&](int a, int b) { return size[a] < size[b]; });
  std::vector<std::pair<int, double>> shared;  // (neighbour root, boundary length)
  std::vector<int> forbidden;
  for (int c : small) {
    const int rc = find(c);
    if (size[rc] >= min_faces) continue;
    shared.clear();
    forbidden.clear();
    for (int m : members[rc]) {
      for (const int* it = lf.begin(m); it != lf.end(m); ++it) {
        const int f = *it;
        for (int k = 0; k < 3; ++k) {
          const std::size_t i = 3 * std::size_t(f) + k;
          const int g = adj.nbr[i];
          if (g < 0) continue;
          const int rg = find(labels[g]);
          if (rg == rc) continue;
          if (adj.cut[i]) forbidden.push_back(rg);  // merging would cross this constraint
          else shared.emplace_back(rg, adj.length[i]);
        }
      }
    }
    std::sort(forbidden.begin(), forbidden.end());
    std::erase_if(shared, [&](const auto& e) {
      return std::binary_search(forbidden.begin(), forbidden.end(), e.first);
    });
    if (shared.empty()) continue;  // enclosed by constraints / boundary: keep it
    std::sort(shared.begin(), shared.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    int best = -1;
    double best_len = -1;
    bool best_same = false;
    for (std::size_t i = 0; i < shared.size();) {
      std::size_t j = i;
      double len = 0;
      while (j < shared.size() && shared[j].first == shared[i].first) len += shared[j++].second;
      const bool same = !group_of_label.empty() && group_of_label[shared[i].first] == group_of_label[rc];
      if ((same && !best_same) || (same == best_same && len > best_len)) {
        best_len = len, best = shared[i].first, best_same = same;
      }
      i = j;
    }
    root[rc] = best;
    size[best] += size[rc];
    members[best].insert(members[best].end(), members[rc].begin(), members[rc].end());
    members[rc].clear();
  }
  for (int& l : labels) l = find(l);
  return compact_labels(labels);
}

std::vector<Partition::Region> region_table(const FaceGeometry& geo, const std::vector<int>& labels,
                                            int num_labels, const std::vector<int>& parents) {
  LabelFaces lf = label_faces(labels, num_labels);
  std::vector<Partition::Region> regions(num_labels);
  tbb::parallel_for(tbb::blocked_range<int>(0, num_labels, 1), [&](const tbb::blocked_range<int>& r) {
    for (int l = r.begin(); l < r.end(); ++l) {
      Partition::Region& reg = regions[l];
      Vec3 n(0, 0, 0), c(0, 0, 0);
      double a = 0;
      for (const int* it = lf.begin(l); it != lf.end(l); ++it) {
        const int f = *it;
        n += geo.area[f] * geo.normal[f];
        c += geo.area[f] * geo.centroid[f];
        a += geo.area[f];
      }
      const double nn = n.norm();
      reg.normal = nn > 0 ? n / nn : Vec3(0, 0, 0);
      reg.center = a > 0 ? c / a : (lf.count(l) ? geo.centroid[*lf.begin(l)] : Vec3(0, 0, 0));
      reg.area = a;
      reg.faces = lf.count(l);
      reg.parent = parents.empty() ? -1 : parents[l];
    }
  });
  return regions;
}

Partition make_partition(const FaceAdjacency& adj, const FaceGeometry& geo,
                         const std::vector<int>& raw_labels, int min_faces,
                         const std::vector<int>& parent_of_face) {
  Partition p;
  int n = connected_components(adj, raw_labels, p.labels);
  const int before = n;
  n = split_constraint_crossings(adj, p.labels, n);
  if (n != before) {  // the two grown sides may each be disconnected pieces: recount
    const std::vector<int> split = p.labels;
    n = connected_components(adj, split, p.labels);
  }
  std::vector<int> group;
  if (!parent_of_face.empty()) {
    group.assign(n, -1);
    for (int f = 0; f < int(p.labels.size()); ++f)
      if (group[p.labels[f]] < 0) group[p.labels[f]] = parent_of_face[f];
  }
  n = merge_small_components(adj, p.labels, n, min_faces, group);
  p.num_regions = n;
  std::vector<int> parents;
  if (!parent_of_face.empty()) {
    parents.assign(n, -1);
    for (int f = 0; f < int(p.labels.size()); ++f)
      if (parents[p.labels[f]] < 0) parents[p.labels[f]] = parent_of_face[f];
  }
  p.regions = region_table(geo, p.labels, n, parents);
  return p;
}

KMeansStats online_kmeans(const std::vector<Vec3>& pts, const std::vector<double>& w,
                          const std::vector<int>& group, const std::vector<int>& gen_begin_in,
                          std::vector<Vec3>& centers, std::vector<int>& labels, int max_sweeps) {
  const int nf = int(pts.size());
  const int ng = int(centers.size());
  const std::vector<int> all = {0, ng};
  const std::vector<int>& gen_begin = group.empty() ? all : gen_begin_in;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // nearest and second-nearest distance (Euclidean, not squared) among the face's generators
  auto nearest = [&](int f, double& d1, double& d2) {
    const int g = group.empty() ? 0 : group[f];
    const int b = gen_begin[g], e = gen_begin[g + 1];
    int best = -1;
    double b1 = kInf, b2 = kInf;
    const Vec3& p = pts[f];
    for (int i = b; i < e; ++i) {
      const double d = (p - centers[i]).sqrnorm();
      if (d < b1) {
        b2 = b1;
        b1 = d, best = i;
      } else if (d < b2) {
        b2 = d;
      }
    }
    d1 = std::sqrt(b1);
    d2 = std::sqrt(b2);
    return best;
  };
  labels.assign(nf, -1);
  // Exact pruning (Hamerly-style bounds adapted to online updates): ub bounds the distance
  // to the own centroid, lb the distance to any other one; `drift[i]` accumulates how far
  // centroid i has moved. A face is skipped only when its own centroid is provably strictly
  // nearest, so results equal the plain loop.
  std::vector<double> ub(nf), lb(nf), snap_own(nf);
  std::vector<int> epoch(nf, 0);  // sweep in which lb was measured
  std::vector<double> drift(ng, 0.0);
  // drift_at[e][i]: drift of centroid i when sweep e began; moved_since[e]: the largest
  // drift of any centroid since then (bounds how much closer another centroid can be)
  std::vector<std::vector<double>> drift_at;
  std::vector<double> moved_since;
  // initial assignment to the nearest initial generator: independent per face
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f < r.end(); ++f) {
      labels[f] = nearest(f, ub[f], lb[f]);
      snap_own[f] = 0;
    }
  });
  std::vector<Vec3> sum(ng, Vec3(0, 0, 0));
  std::vector<double> wsum(ng, 0.0);
  for (int f = 0; f < nf; ++f) {
    if (labels[f] < 0) continue;
    sum[labels[f]] += w[f] * pts[f];
    wsum[labels[f]] += w[f];
  }
  // centroids jump from the generators to the means: force exact checks in sweep 1
  for (int i = 0; i < ng; ++i)
    if (wsum[i] > 0) centers[i] = sum[i] / wsum[i];
  std::fill(ub.begin(), ub.end(), kInf);
  KMeansStats st;
  for (int s = 0; s < max_sweeps; ++s) {
    long long moved = 0;
    drift_at.push_back(drift);
    moved_since.push_back(0.0);
    auto note_move = [&](int i) {
      for (int e = 0; e <= s; ++e) moved_since[e] = std::max(moved_since[e], drift[i] - drift_at[e][i]);
    };
    for (int f = 0; f < nf; ++f) {
      const int old = labels[f];
      if (old < 0) continue;
      const double u = ub[f] + (drift[old] - snap_own[f]);
      const double l = lb[f] - moved_since[epoch[f]];
      if (u < l * (1 - 1e-9)) continue;
      double d1, d2;
      const int nw = nearest(f, d1, d2);
      ub[f] = d1;
      lb[f] = d2;
      epoch[f] = s;
      if (nw == old) {
        snap_own[f] = drift[old];
        continue;
      }
      const double wf = w[f];
      // incremental centroid updates (MacQueen): remove f from old, add it to new
      const double wo = wsum[old] - wf;
      const Vec3 co = centers[old], cn = centers[nw];
      if (wo > 0) centers[old] = (centers[old] * wsum[old] - wf * pts[f]) / wo;
      wsum[old] = std::max(wo, 0.0);
      const double wn = wsum[nw] + wf;
      centers[nw] = wn > 0 ? (centers[nw] * wsum[nw] + wf * pts[f]) / wn : pts[f];
      wsum[nw] = wn;
      const double mo = (centers[old] - co).norm(), mn = (centers[nw] - cn).norm();
      drift[old] += mo;
      drift[nw] += mn;
      note_move(old);
      note_move(nw);
      labels[f] = nw;
      // ub was measured before nw moved; both moves count against lb through epoch s
      ub[f] = d1 + mn;
      snap_own[f] = drift[nw];
      ++moved;
    }
    st.sweeps = s + 1;
    st.moves += moved;
    if (moved == 0) {
      st.converged = true;
      break;
    }
  }
  return st;
}

int farthest_from_ends(const std::vector<Vec3>& chain) {
  int best = -1;
  double best_d = -1;
  for (int i = 1; i + 1 < int(chain.size()); ++i) {
    const double d = std::min((chain[i] - chain.front()).norm(), (chain[i] - chain.back()).norm());
    if (d > best_d) best_d = d, best = i;
  }
  return best;
}

}  // namespace patina
