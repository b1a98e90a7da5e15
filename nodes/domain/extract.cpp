#include "nodes/domain/extract.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "framework/errors.h"
#include "nodes/geometry/partition_util.h"

namespace patina {
namespace {

using HH = OMesh::HalfedgeHandle;
using VH = OMesh::VertexHandle;
using FH = OMesh::FaceHandle;

std::string where(const TriMesh& m) {
  return m.source_name.empty() ? std::string("extract") : "extract (" + m.source_name + ")";
}

// Input-mesh Euler characteristic over referenced vertices, and its open boundary loops.
void input_topology(const OMesh& M, int& euler, int& loops) {
  int v = 0, e = 0;
  for (auto vh : M.vertices())
    if (!M.is_isolated(vh)) ++v;
  for (auto eh : M.edges())
    if (!M.is_boundary(M.halfedge_handle(eh, 0)) || !M.is_boundary(M.halfedge_handle(eh, 1))) ++e;
  euler = v - e + int(M.n_faces());
  std::vector<char> seen(M.n_halfedges(), 0);
  loops = 0;
  for (auto hh : M.halfedges()) {
    if (!M.is_boundary(hh) || seen[hh.idx()] || M.is_boundary(M.opposite_halfedge_handle(hh))) continue;
    ++loops;
    HH h = hh;
    do {
      seen[h.idx()] = 1;
      h = M.next_halfedge_handle(h);
    } while (h != hh && !seen[h.idx()]);
  }
}

struct Chain {
  int a = -1, b = -1;         // input vertices at its ends (corners)
  std::vector<int> hes;       // halfedges as traversed by region_fwd
  int region_fwd = -1, region_bwd = -1;
  double length = 0;
};

struct Side {
  int chain;
  bool forward;
};

// The state extract_coarse_mesh builds step by step: per halfedge its region label, per edge
// whether it is cut (between regions) and sharp (a constraint), the regions' boundary loops, the
// corners, and the chains between corners with the sides of each loop.
struct Extraction {
  const OMesh& M;
  const Partition& partition;
  const std::string& at;
  const int nF, nE, nV, nH, nR;
  ExtractStats& stats;
  std::vector<int> lab;
  std::vector<char> cut, sharp;
  std::vector<std::vector<int>> loops;
  std::vector<std::vector<int>> region_loops;
  std::vector<int> region_faces;
  std::vector<char> is_corner;
  std::vector<Chain> chains;
  std::vector<std::vector<Side>> loop_sides;
  std::vector<int> chain_of_edge;

  Vec3 pt(int v) const { return M.point(VH(v)); }
  int from_v(int h) const { return M.from_vertex_handle(HH(h)).idx(); }
  int to_v(int h) const { return M.to_vertex_handle(HH(h)).idx(); }
  // interior vertex of a chain farthest from its ends (farthest_from_ends, shared with cleanup)
  int split_vertex(const Chain& c) const {
    std::vector<Vec3> pts{pt(from_v(c.hes[0]))};
    for (int h : c.hes) pts.push_back(pt(to_v(h)));
    const int i = farthest_from_ends(pts);
    return i < 0 ? -1 : from_v(c.hes[i]);
  }

  void label_halfedges(const Constraints* constraints, const ExtractParams& params);
  void check_connected() const;
  void check_disks();
  void find_corners(const ExtractParams& params);
  void build_chains(const ExtractParams& params);
  PolyMesh assemble() const;
  void check_coarse(PolyMesh& out) const;
};


// the label of the face of each halfedge (-1 = mesh boundary); cut edges separate two labels
void Extraction::label_halfedges(const Constraints* constraints, const ExtractParams& params) {
  lab.resize(nH);
  for (int h = 0; h < nH; ++h) {
    const FH fh = M.face_handle(HH(h));
    lab[h] = fh.is_valid() ? partition.labels[fh.idx()] : -1;
  }
  cut.resize(nE);
  sharp.assign(nE, 0);
  for (int e = 0; e < nE; ++e) cut[e] = lab[2 * e] != lab[2 * e + 1];
  if (constraints) {
    for (const auto& ce : constraints->edges) {
      HH h;
      if (ce.v0 >= 0 && ce.v0 < nV && ce.v1 >= 0 && ce.v1 < nV) h = M.find_halfedge(VH(ce.v0), VH(ce.v1));
      if (!h.is_valid())
        throw InvalidInput(at + ": constraint edge " + std::to_string(ce.v0) + "-" +
                           std::to_string(ce.v1) + " is not an edge of the mesh; the constraints "
                           "must come from this mesh");
      const int e = h.idx() >> 1;
      if (cut[e]) {
        sharp[e] = 1;
      } else if (params.strict_constraints) {
        throw InvalidInput(at + ": constraint edge " + std::to_string(ce.v0) + "-" +
                           std::to_string(ce.v1) + " lies inside region " + std::to_string(lab[2 * e]) +
                           " (same region on both sides); pass the constraints to cleanup / the "
                           "CVT nodes, or set strict_constraints: false to skip such edges");
      } else {
        ++stats.skipped_constraint_edges;
      }
    }
  }
}

// regions must be connected: flood faces across uncut edges
void Extraction::check_connected() const {
  std::vector<int> comp(nF, -1), region_comp(nR, -1), region_face(nR, -1);
  std::vector<int> stack;
  int ncomp = 0;
  for (int f0 = 0; f0 < nF; ++f0) {
    if (comp[f0] >= 0) continue;
    const int r = partition.labels[f0];
    if (region_comp[r] >= 0)
      throw InvalidInput(at + ": region " + std::to_string(r) + " is not connected (faces " +
                         std::to_string(region_face[r]) + " and " + std::to_string(f0) +
                         " lie in separate pieces); run cleanup, which makes regions connected");
    region_comp[r] = ncomp;
    region_face[r] = f0;
    comp[f0] = ncomp;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (auto hh : M.fh_range(FH(f))) {
        if (cut[hh.idx() >> 1]) continue;
        const int g = M.face_handle(M.opposite_halfedge_handle(hh)).idx();
        if (comp[g] < 0) {
          comp[g] = ncomp;
          stack.push_back(g);
        }
      }
    }
    ++ncomp;
  }
}

// every region a disk: one boundary loop (followed along its faces' orientation) and Euler
// characteristic 1
void Extraction::check_disks() {
  // Euler characteristic of each region (a disk has 1).
  std::vector<int> reuler(nR, 0);
  for (int f = 0; f < nF; ++f) reuler[partition.labels[f]] += 1;
  for (int e = 0; e < nE; ++e) {
    if (lab[2 * e] >= 0) reuler[lab[2 * e]] -= 1;
    if (lab[2 * e + 1] >= 0 && lab[2 * e + 1] != lab[2 * e]) reuler[lab[2 * e + 1]] -= 1;
  }
  {
    std::vector<int> seen;
    for (auto vh : M.vertices()) {
      seen.clear();
      for (auto fh : M.vf_range(vh)) {
        const int l = partition.labels[fh.idx()];
        if (std::find(seen.begin(), seen.end(), l) == seen.end()) {
          seen.push_back(l);
          reuler[l] += 1;
        }
      }
    }
  }

  // Boundary loops of each region, following its faces' orientation.
  auto is_rb = [&](int h) { return lab[h] >= 0 && cut[h >> 1]; };
  auto next_rb = [&](int h) {
    HH h1 = M.next_halfedge_handle(HH(h));
    while (!cut[h1.idx() >> 1]) h1 = M.next_halfedge_handle(M.opposite_halfedge_handle(h1));
    return h1.idx();
  };
  region_loops.resize(nR);
  {
    std::vector<char> visited(nH, 0);
    std::vector<int> stamp(nV, -1);
    for (int h0 = 0; h0 < nH; ++h0) {
      if (!is_rb(h0) || visited[h0]) continue;
      const int r = lab[h0];
      std::vector<int> loop;
      int h = h0;
      const int id = int(loops.size());
      do {
        visited[h] = 1;
        loop.push_back(h);
        const int v = M.from_vertex_handle(HH(h)).idx();
        if (stamp[v] == id)
          throw InvalidInput(at + ": region " + std::to_string(r) + " touches itself at vertex " +
                             std::to_string(v) + " (its boundary passes twice through it), so it "
                             "is not a disk; run cleanup (R2 disk topology)");
        stamp[v] = id;
        h = next_rb(h);
      } while (h != h0);
      region_loops[r].push_back(id);
      loops.push_back(std::move(loop));
    }
  }
  region_faces.assign(nR, 0);
  for (int f = 0; f < nF; ++f) region_faces[partition.labels[f]]++;
  for (int r = 0; r < nR; ++r) {
    if (region_faces[r] == 0) continue;
    const std::string rn = "region " + std::to_string(r) + " (" + std::to_string(region_faces[r]) + " faces)";
    if (region_loops[r].empty())
      throw InvalidInput(at + ": " + rn + " covers a whole closed component and has no boundary; "
                         "it must be split into disks (more regions / run cleanup)");
    if (region_loops[r].size() > 1) {
      const int v = M.from_vertex_handle(HH(loops[region_loops[r][1]][0])).idx();
      throw InvalidInput(at + ": " + rn + " is not a disk: its boundary has " +
                         std::to_string(region_loops[r].size()) + " loops (a hole or island "
                         "inside it, e.g. at vertex " + std::to_string(v) +
                         "); run cleanup (R2 disk topology)");
    }
    if (reuler[r] != 1)
      throw InvalidInput(at + ": " + rn + " is not a disk (Euler characteristic " +
                         std::to_string(reuler[r]) + ", a handle inside it); run cleanup (R2 disk topology)");
  }
}

// corners: vertices on three or more cut edges, where a constraint chain begins or ends, or
// where a constraint chain turns by more than constraint_corner_deg
void Extraction::find_corners(const ExtractParams& params) {
  is_corner.assign(nV, 0);
  const double cos_max = std::cos(params.constraint_corner_deg * M_PI / 180.0);
  for (auto vh : M.vertices()) {
    int deg = 0, e0 = -1, e1 = -1;
    for (auto hh : M.voh_range(vh)) {
      const int e = hh.idx() >> 1;
      if (!cut[e]) continue;
      (deg == 0 ? e0 : e1) = e;
      ++deg;
    }
    if (deg >= 3) {
      is_corner[vh.idx()] = 1;
    } else if (deg == 2) {
      if (sharp[e0] != sharp[e1]) {
        is_corner[vh.idx()] = 1;
      } else if (sharp[e0] && params.constraint_corner_deg < 180) {
        const Vec3 p = M.point(vh);
        auto other = [&](int e) {
          const HH h = M.halfedge_handle(OMesh::EdgeHandle(e), 0);
          const VH a = M.from_vertex_handle(h), b = M.to_vertex_handle(h);
          return M.point(a == vh ? b : a);
        };
        Vec3 d0 = p - other(e0), d1 = other(e1) - p;  // turning angle between d0 and d1
        const double n0 = d0.norm(), n1 = d1.norm();
        if (n0 > 0 && n1 > 0 && OpenMesh::dot(d0, d1) / (n0 * n1) < cos_max) is_corner[vh.idx()] = 1;
      }
    }
  }
}

  // Chains between corners; insert corners until every chain joins two distinct corners, no
  // two chains join the same pair and every region has at least three corners.
void Extraction::build_chains(const ExtractParams& params) {
  loop_sides.resize(loops.size());
  chain_of_edge.assign(nE, -1);
  double ref_length = -1;  // median chain length before the long-edge rule
  for (int iter = 0;; ++iter) {
    if (iter > 1000) throw InvalidInput(at + ": could not place coarse corners (internal limit)");
    chains.clear();
    std::fill(chain_of_edge.begin(), chain_of_edge.end(), -1);
    std::vector<int> add;
    for (std::size_t li = 0; li < loops.size(); ++li) {
      const auto& loop = loops[li];
      auto& sides = loop_sides[li];
      sides.clear();
      const int r = lab[loop[0]];
      const int m = int(loop.size());
      int start = -1;
      for (int i = 0; i < m && start < 0; ++i)
        if (is_corner[from_v(loop[i])]) start = i;
      if (start < 0) {
        Vec3 c(0, 0, 0);
        for (int h : loop) c += pt(from_v(h));
        c /= double(m);
        int best = from_v(loop[0]);
        double bd = -1;
        for (int h : loop) {
          const double d = (pt(from_v(h)) - c).sqrnorm();
          if (d > bd) {
            bd = d;
            best = from_v(h);
          }
        }
        add.push_back(best);
        continue;
      }
      for (int k = 0; k < m;) {
        const int h0 = loop[(start + k) % m];
        const int e0 = h0 >> 1;
        int len = 1;
        while (k + len < m && !is_corner[from_v(loop[(start + k + len) % m])]) ++len;
        if (chain_of_edge[e0] >= 0) {
          chains[chain_of_edge[e0]].region_bwd = r;
          sides.push_back({chain_of_edge[e0], false});
        } else {
          Chain c;
          c.region_fwd = r;
          for (int j = 0; j < len; ++j) {
            const int h = loop[(start + k + j) % m];
            c.hes.push_back(h);
            chain_of_edge[h >> 1] = int(chains.size());
            c.length += (pt(to_v(h)) - pt(from_v(h))).norm();
          }
          c.a = from_v(c.hes.front());
          c.b = to_v(c.hes.back());
          sides.push_back({int(chains.size()), true});
          chains.push_back(std::move(c));
        }
        k += len;
      }
    }
    if (add.empty()) {
      std::map<std::pair<int, int>, std::vector<int>> by_pair;
      for (int c = 0; c < int(chains.size()); ++c) {
        if (chains[c].a == chains[c].b) {
          add.push_back(split_vertex(chains[c]));
        } else {
          by_pair[{std::min(chains[c].a, chains[c].b), std::max(chains[c].a, chains[c].b)}].push_back(c);
        }
      }
      for (auto& [key, ids] : by_pair) {
        if (ids.size() < 2) continue;
        // keep the shortest, split the others
        std::sort(ids.begin(), ids.end(), [&](int x, int y) {
          return chains[x].hes.size() != chains[y].hes.size() ? chains[x].hes.size() < chains[y].hes.size() : x < y;
        });
        for (std::size_t i = 1; i < ids.size(); ++i) add.push_back(split_vertex(chains[ids[i]]));
      }
      for (std::size_t li = 0; li < loops.size() && add.empty(); ++li) {
        if (loop_sides[li].size() >= 3) continue;
        int longest = loop_sides[li][0].chain;
        for (const auto& s : loop_sides[li])
          if (chains[s.chain].length > chains[longest].length) longest = s.chain;
        add.push_back(split_vertex(chains[longest]));
      }
    }
    bool split_long = false;
    if (add.empty() && params.max_edge_ratio > 0) {
      // Long coarse edges: split at the chain's arc-length midpoint until no chain is longer
      // than max_edge_ratio x the median chain length of the unsplit mesh.
      if (ref_length < 0) {
        std::vector<double> len;
        for (const auto& c : chains) len.push_back(c.length);
        std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
        ref_length = len[len.size() / 2];
      }
      for (const auto& c : chains) {
        if (c.length <= params.max_edge_ratio * ref_length || c.hes.size() < 2) continue;
        double s = 0, best_d = 1e300;
        int best = -1;
        for (std::size_t i = 0; i + 1 < c.hes.size(); ++i) {
          s += (pt(to_v(c.hes[i])) - pt(from_v(c.hes[i]))).norm();
          if (std::abs(s - 0.5 * c.length) < best_d) {
            best_d = std::abs(s - 0.5 * c.length);
            best = to_v(c.hes[i]);
          }
        }
        if (best >= 0 && !is_corner[best]) {
          is_corner[best] = 1;
          ++stats.long_edge_splits;
          split_long = true;
        }
      }
    }
    if (add.empty() && !split_long) break;
    for (int v : add) {
      if (v < 0)
        throw InvalidInput(at + ": could not insert a coarse corner on a boundary chain of a region "
                           "(chain without interior vertices); run cleanup");
      if (!is_corner[v]) {
        is_corner[v] = 1;
        ++stats.inserted_corners;
      }
    }
  }
}

// M_B: a coarse vertex per corner that ends a chain, a face per region, an edge per chain
PolyMesh Extraction::assemble() const {
  PolyMesh out;
  out.input_vertices = nV;
  std::vector<int> cv(nV, -1);
  for (const auto& c : chains)
    for (int v : {c.a, c.b}) cv[v] = 0;
  for (int v = 0; v < nV; ++v)
    if (cv[v] == 0) {
      cv[v] = int(out.points.size());
      out.points.push_back(pt(v));
      out.point_input_vertex.push_back(v);
    }
  std::vector<int> face_of_region(nR, -1);
  for (int r = 0; r < nR; ++r)
    if (region_faces[r] > 0) {
      face_of_region[r] = int(out.faces.size());
      out.faces.emplace_back();
      out.face_region.push_back(r);
    }
  out.face_edges.resize(out.faces.size());
  out.face_edge_forward.resize(out.faces.size());
  for (std::size_t li = 0; li < loops.size(); ++li) {
    const int f = face_of_region[lab[loops[li][0]]];
    for (const auto& s : loop_sides[li]) {
      const Chain& c = chains[s.chain];
      out.faces[f].push_back(cv[s.forward ? c.a : c.b]);
      out.face_edges[f].push_back(s.chain);
      out.face_edge_forward[f].push_back(s.forward ? 1 : 0);
    }
  }
  out.edges.resize(chains.size());
  for (std::size_t i = 0; i < chains.size(); ++i) {
    const Chain& c = chains[i];
    PolyMesh::Edge& e = out.edges[i];
    e.v0 = cv[c.a];
    e.v1 = cv[c.b];
    e.chain.push_back(c.a);
    for (int h : c.hes) e.chain.push_back(to_v(h));
    for (int v : e.chain) e.chain_points.push_back(pt(v));
    e.sharp = sharp[c.hes[0] >> 1] != 0;
    e.boundary = lab[c.hes[0] ^ 1] < 0;
    e.faces = {face_of_region[c.region_fwd], c.region_bwd >= 0 ? face_of_region[c.region_bwd] : -1};
  }
  return out;
}

// M_B is a manifold polygon mesh with the input's Euler characteristic and boundary loops
void Extraction::check_coarse(PolyMesh& out) const {
  if (std::string msg = check_polymesh(out); !msg.empty())
    throw InvalidInput(at + ": the coarse mesh is not a manifold polygon mesh: " + msg +
                       "; run cleanup on the partition");
  out.euler_characteristic = int(out.points.size()) - int(out.edges.size()) + int(out.faces.size());
  {
    std::vector<int> parent(out.points.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<char> on(out.points.size(), 0);
    for (const auto& e : out.edges)
      if (e.faces[1] < 0) {
        parent[find(e.v0)] = find(e.v1);
        on[e.v0] = on[e.v1] = 1;
      }
    int nl = 0;
    for (int v = 0; v < int(out.points.size()); ++v)
      if (on[v] && find(v) == v) ++nl;
    out.boundary_loops = nl;
  }
  if (out.euler_characteristic != stats.input_euler || out.boundary_loops != stats.input_boundary_loops)
    throw InvalidInput(at + ": the coarse mesh has Euler characteristic " +
                       std::to_string(out.euler_characteristic) + " and " +
                       std::to_string(out.boundary_loops) + " boundary loops, the input " +
                       std::to_string(stats.input_euler) + " and " +
                       std::to_string(stats.input_boundary_loops) +
                       "; a region is not a disk or touches a boundary loop more than once; run cleanup");
}

}  // namespace

PolyMesh extract_coarse_mesh(const TriMesh& mesh, const Partition& partition,
                             const Constraints* constraints, const ExtractParams& params,
                             ExtractStats* stats_out) {
  const OMesh& M = mesh.mesh;
  const std::string at = where(mesh);
  const int nF = int(M.n_faces()), nE = int(M.n_edges()), nV = int(M.n_vertices()),
            nH = int(M.n_halfedges());
  ExtractStats stats;
  if (nF == 0) throw InvalidInput(at + ": the mesh has no faces; load a non-empty mesh");
  if (int(partition.labels.size()) != nF)
    throw InvalidInput(at + ": partition has " + std::to_string(partition.labels.size()) +
                       " labels but the mesh has " + std::to_string(nF) +
                       " faces; the partition must come from this mesh");
  const int nR = partition.num_regions;
  for (int f = 0; f < nF; ++f) {
    const int l = partition.labels[f];
    if (l < 0 || l >= nR)
      throw InvalidInput(at + ": face " + std::to_string(f) + " has region label " +
                         std::to_string(l) + ", outside [0, " + std::to_string(nR) +
                         "); every face must be labelled");
  }
  extract_params().check(params);
  for (auto fh : M.faces())
    if (M.valence(fh) != 3)
      throw InvalidInput(at + ": face " + std::to_string(fh.idx()) + " has " +
                         std::to_string(M.valence(fh)) + " vertices; extract needs triangles");

  input_topology(M, stats.input_euler, stats.input_boundary_loops);

  Extraction x{M, partition, at, nF, nE, nV, nH, nR, stats, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  x.label_halfedges(constraints, params);
  x.check_connected();
  x.check_disks();
  x.find_corners(params);
  // chains between corners; corners are inserted until every chain joins two distinct corners,
  // no two chains join the same pair and every region has at least three corners
  x.build_chains(params);
  PolyMesh out = x.assemble();
  x.check_coarse(out);
  if (stats_out) *stats_out = stats;
  return out;
}

std::string check_polymesh(const PolyMesh& m) {
  const int nv = int(m.points.size()), ne = int(m.edges.size()), nf = int(m.faces.size());
  auto fname = [&](int f) {
    std::string s = "coarse face " + std::to_string(f);
    if (f < int(m.face_region.size())) s += " (region " + std::to_string(m.face_region[f]) + ")";
    return s;
  };
  if (int(m.face_edges.size()) != nf) return "face_edges has " + std::to_string(m.face_edges.size()) + " entries for " + std::to_string(nf) + " faces";
  std::vector<int> fwd(ne, 0), bwd(ne, 0);
  std::map<std::pair<int, int>, int> pairs;
  for (int e = 0; e < ne; ++e) {
    const auto& E = m.edges[e];
    if (E.v0 < 0 || E.v0 >= nv || E.v1 < 0 || E.v1 >= nv) return "coarse edge " + std::to_string(e) + " has a bad vertex id";
    if (E.v0 == E.v1) return "coarse edge " + std::to_string(e) + " joins coarse vertex " + std::to_string(E.v0) + " to itself";
    auto [it, fresh] = pairs.emplace(std::pair(std::min(E.v0, E.v1), std::max(E.v0, E.v1)), e);
    if (!fresh) return "coarse edges " + std::to_string(it->second) + " and " + std::to_string(e) + " join the same two coarse vertices";
  }
  // corners at each vertex: (e_in, e_out)
  struct Corner {
    int e_in, e_out;
  };
  std::vector<std::vector<Corner>> corners(nv);
  for (int f = 0; f < nf; ++f) {
    const auto& F = m.faces[f];
    const int n = int(F.size());
    if (n < 3) return fname(f) + " has " + std::to_string(n) + " sides (needs >= 3)";
    if (int(m.face_edges[f].size()) != n) return fname(f) + ": face_edges size differs from its vertex count";
    for (int i = 0; i < n; ++i) {
      if (F[i] < 0 || F[i] >= nv) return fname(f) + " has a bad vertex id";
      for (int j = 0; j < i; ++j)
        if (F[i] == F[j]) return fname(f) + " passes twice through coarse vertex " + std::to_string(F[i]);
      const int e = m.face_edges[f][i];
      if (e < 0 || e >= ne) return fname(f) + " has a bad edge id";
      const int a = F[i], b = F[(i + 1) % n];
      if (m.edges[e].v0 == a && m.edges[e].v1 == b) {
        if (++fwd[e] > 1) return "coarse edge " + std::to_string(e) + " is traversed twice in the same direction (last by " + fname(f) + ")";
      } else if (m.edges[e].v0 == b && m.edges[e].v1 == a) {
        if (++bwd[e] > 1) return "coarse edge " + std::to_string(e) + " is traversed twice in the same direction (last by " + fname(f) + ")";
      } else {
        return fname(f) + ": side " + std::to_string(i) + " does not match the end points of coarse edge " + std::to_string(e);
      }
      corners[a].push_back({m.face_edges[f][(i + n - 1) % n], e});
    }
  }
  for (int e = 0; e < ne; ++e)
    if (fwd[e] + bwd[e] == 0) return "coarse edge " + std::to_string(e) + " belongs to no face";
  for (int v = 0; v < nv; ++v) {
    const auto& C = corners[v];
    if (C.empty()) return "coarse vertex " + std::to_string(v) + " belongs to no face";
    const int n = int(C.size());
    // successor of corner c: the corner whose e_in is c's e_out
    std::vector<int> succ(n, -1), npred(n, 0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (j != i && C[j].e_in == C[i].e_out) {
          succ[i] = j;
          npred[j]++;
        }
    int starts = 0, s = 0;
    for (int i = 0; i < n; ++i)
      if (npred[i] == 0) {
        ++starts;
        s = i;
      }
    if (starts > 1) return "coarse vertex " + std::to_string(v) + " is non-manifold (its faces form " + std::to_string(starts) + " fans)";
    int count = 0;
    for (int c = s; c >= 0 && count <= n; c = succ[c]) {
      ++count;
      if (succ[c] == s) break;
    }
    if (count != n) return "coarse vertex " + std::to_string(v) + " is non-manifold (its faces form more than one fan)";
  }
  return "";
}

const ParamBinding<ExtractParams>& extract_params() {
  using P = ExtractParams;
  static const auto b = ParamBinding<P>("extract")
      .real("constraint_corner_deg", &P::constraint_corner_deg, 0, 180,
            "turning angle (deg) along a constraint curve that makes a coarse corner; 180 = never")
      .real("max_edge_ratio", &P::max_edge_ratio, 0, 1e6,
            "split coarse edges longer than this x the median coarse edge length at their midpoint; 0 = never")
      .boolean("strict_constraints", &P::strict_constraints,
               "true: a constraint edge with one region on both sides is an error; false: skipped");
  return b;
}

NodeSpec make_extract_spec() {
  NodeSpec s;
  s.type = "extract";
  s.version = 2;  // CHANGELOG.md
  s.doc = "coarse polygon mesh M_B of a partition: corners where >= 3 regions meet, chains, one face per region";
  s.inputs = {{"mesh", "TriMesh", "the input surface"},
              {"partition", "Partition", "P_S: connected disk regions (cleanup's output)"},
              {"constraints", "Constraints", "feature / user curves: their edges become sharp coarse edges", true}};
  s.outputs = {{"coarse", "PolyMesh", "M_B with each coarse edge's input vertex chain"}};
  s.params = extract_params().specs();
  s.bound_params = extract_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = extract_params().read(ps);
    ExtractStats st;
    auto out = std::make_shared<PolyMesh>(extract_coarse_mesh(
        in.get<TriMesh>("mesh"), in.get<Partition>("partition"), in.get_opt<Constraints>("constraints"), p, &st));
    ctx.log(std::to_string(out->points.size()) + " coarse vertices, " + std::to_string(out->edges.size()) +
            " edges, " + std::to_string(out->faces.size()) + " faces (Euler " +
            std::to_string(out->euler_characteristic) + ", " + std::to_string(out->boundary_loops) +
            " boundary loops); " + std::to_string(st.inserted_corners) + " corners inserted, " +
            std::to_string(st.long_edge_splits) + " long edges split" +
            (st.skipped_constraint_edges ? ", " + std::to_string(st.skipped_constraint_edges) +
                                               " constraint edges inside regions skipped"
                                         : std::string()));
    return {{"coarse", out}};
  };
  return s;
}

}  // namespace patina
