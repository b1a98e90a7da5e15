// Validation and repair of the triangle soup a mesh file is read into, and the TriMesh built
// from it (build_trimesh, RepairLog: nodes/io/mesh_io.h).
// OpenMesh's IO headers must come before any mesh header (OpenMesh documentation).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "nodes/io/mesh_io_internal.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "framework/errors.h"

namespace patina {

using namespace mesh_io_detail;

namespace {

struct Soup {
  std::vector<Vec3> points;
  std::vector<Vec3> colors;                 // empty or #V
  std::vector<Vec2> vertex_uvs;             // empty or #V
  std::vector<std::array<int, 3>> tris;
  std::vector<int> source;                  // polygon of the file each triangle came from
  std::vector<std::array<Vec2, 3>> uvs;     // empty or #tris
};

std::string face_name(const Soup& s, std::size_t t, bool all_triangles) {
  std::string n = "face " + std::to_string(all_triangles ? t : std::size_t(s.source[t]));
  if (!all_triangles) n += " (triangle " + std::to_string(t) + " of its fan)";
  return n;
}


//! 0 = fine, 1 = repeats a vertex, 2 = zero area
int degenerate_kind(const Soup& s, const std::array<int, 3>& v) {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return 1;
  const Vec3 &a = s.points[v[0]], &b = s.points[v[1]], &c = s.points[v[2]];
  double l2 = std::max({(b - a).sqrnorm(), (c - b).sqrnorm(), (a - c).sqrnorm()});
  // twice the area over the squared longest edge = height / longest edge; below float
  // resolution of the input coordinates this is a collinear triple
  double cr = OpenMesh::cross(b - a, c - a).norm();
  return (l2 == 0 || cr <= 1e-12 * l2) ? 2 : 0;
}

struct EdgeUse {
  std::uint64_t key;  // (min << 32) | max
  int face;
  int k;              // local edge k runs from corner k to corner k+1
  bool forward() const { return false; }
};

std::uint64_t edge_key(int a, int b) {
  auto lo = std::uint64_t(std::uint32_t(std::min(a, b))), hi = std::uint64_t(std::uint32_t(std::max(a, b)));
  return (lo << 32) | hi;
}

std::vector<EdgeUse> edge_uses(const Soup& s) {
  std::vector<EdgeUse> e;
  e.reserve(s.tris.size() * 3);
  for (std::size_t f = 0; f < s.tris.size(); ++f)
    for (int k = 0; k < 3; ++k) e.push_back({edge_key(s.tris[f][k], s.tris[f][(k + 1) % 3]), int(f), k});
  std::sort(e.begin(), e.end(), [](const EdgeUse& a, const EdgeUse& b) {
    return a.key != b.key ? a.key < b.key : (a.face != b.face ? a.face < b.face : a.k < b.k);
  });
  return e;
}

//! group boundaries [starts[i], starts[i+1]) of equal keys
std::vector<std::size_t> edge_groups(const std::vector<EdgeUse>& e) {
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (i == 0 || e[i].key != e[i - 1].key) starts.push_back(i);
  starts.push_back(e.size());
  return starts;
}

struct UnionFind {
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

int corner_of(const std::array<int, 3>& t, int v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); }

//! A link: faces f and g are glued along their shared edge (a, b).
struct Link {
  int f, g, a, b;
};

//! number of fans per vertex given the links (corners of one vertex glued across links)
std::vector<int> corner_roots(const Soup& s, const std::vector<Link>& links, UnionFind& uf) {
  for (auto& l : links)
    for (int v : {l.a, l.b})
      uf.unite(3 * l.f + corner_of(s.tris[l.f], v), 3 * l.g + corner_of(s.tris[l.g], v));
  std::vector<int> roots(s.tris.size() * 3);
  for (std::size_t c = 0; c < roots.size(); ++c) roots[c] = uf.find(int(c));
  return roots;
}

const char* kRepairHint = "pass `repair: true` to load-mesh to ";

void validate(const Soup& s, const std::string& name, bool all_triangles) {
  // degenerate faces
  {
    std::size_t count = 0, first = 0;
    int kind = 0;
    for (std::size_t f = 0; f < s.tris.size(); ++f)
      if (int k = degenerate_kind(s, s.tris[f])) {
        if (!count++) first = f, kind = k;
      }
    if (count) {
      auto& v = s.tris[first];
      std::string why = kind == 1 ? "repeats a vertex" : "has zero area (its corners are collinear or coincide)";
      throw InvalidInput(name + ": " + plural(count, "degenerate face", "degenerate faces") + " (first: " +
                         face_name(s, first, all_triangles) + " with vertices " + tri_vertices(v) + " " + why +
                         "); " + kRepairHint + "drop degenerate faces");
    }
  }
  auto e = edge_uses(s);
  auto g = edge_groups(e);
  // non-manifold edges
  {
    std::size_t count = 0, first = 0;
    for (std::size_t i = 0; i + 1 < g.size(); ++i)
      if (g[i + 1] - g[i] > 2 && !count++) first = i;
    if (count) {
      auto& u = e[g[first]];
      int a = int(u.key >> 32), b = int(u.key & 0xffffffffu);
      std::string faces;
      for (std::size_t j = g[first]; j < g[first + 1]; ++j)
        faces += (faces.empty() ? "" : ", ") + std::to_string(all_triangles ? e[j].face : s.source[e[j].face]);
      throw InvalidInput(name + ": " + plural(count, "non-manifold edge", "non-manifold edges") +
                         " used by more than two faces (first: edge " + std::to_string(a) + "-" +
                         std::to_string(b) + ", used by faces " + faces + "); " + kRepairHint +
                         "cut them apart");
    }
  }
  // non-manifold vertices: corners glued across 2-face edges must form one fan per vertex
  std::vector<Link> links;
  for (std::size_t i = 0; i + 1 < g.size(); ++i)
    if (g[i + 1] - g[i] == 2) {
      auto &u = e[g[i]], &w = e[g[i] + 1];
      links.push_back({u.face, w.face, int(u.key >> 32), int(u.key & 0xffffffffu)});
    }
  {
    UnionFind uf(s.tris.size() * 3);
    auto roots = corner_roots(s, links, uf);
    std::vector<std::vector<int>> vroots(s.points.size());
    for (std::size_t c = 0; c < roots.size(); ++c) vroots[s.tris[c / 3][c % 3]].push_back(roots[c]);
    std::size_t count = 0;
    int first = -1;
    std::size_t fans = 0;
    for (std::size_t v = 0; v < vroots.size(); ++v) {
      auto& r = vroots[v];
      std::sort(r.begin(), r.end());
      std::size_t n = std::unique(r.begin(), r.end()) - r.begin();
      if (n > 1 && !count++) first = int(v), fans = n;
    }
    if (count)
      throw InvalidInput(name + ": " + plural(count, "non-manifold vertex", "non-manifold vertices") +
                         " whose faces form more than one fan (first: vertex " + std::to_string(first) + " at " +
                         fmt_vec(s.points[first]) + ", " + std::to_string(fans) + " fans); " + kRepairHint +
                         "split such vertices");
  }
  // orientation: the two faces of an edge must traverse it in opposite directions
  {
    std::size_t count = 0;
    std::string first;
    for (auto& l : links) {
      auto& tf = s.tris[l.f];
      auto& tg = s.tris[l.g];
      int fa = corner_of(tf, l.a), ga = corner_of(tg, l.a);
      bool f_ab = tf[(fa + 1) % 3] == l.b, g_ab = tg[(ga + 1) % 3] == l.b;
      if (f_ab == g_ab && !count++) {
        int from = f_ab ? l.a : l.b, to = f_ab ? l.b : l.a;
        first = "edge " + std::to_string(from) + "->" + std::to_string(to) + " in faces " +
                std::to_string(all_triangles ? l.f : s.source[l.f]) + " and " +
                std::to_string(all_triangles ? l.g : s.source[l.g]);
      }
    }
    if (count)
      throw InvalidInput(name + ": inconsistent orientation: " +
                         plural(count, "edge is", "edges are") +
                         " traversed in the same direction by both of its faces (first: " + first + "); " +
                         kRepairHint + "orient each connected component consistently");
  }
}

void flip(Soup& s, std::size_t f) {
  std::swap(s.tris[f][1], s.tris[f][2]);
  if (!s.uvs.empty()) std::swap(s.uvs[f][1], s.uvs[f][2]);
}

int add_vertex_copy(Soup& s, int v) {
  s.points.push_back(s.points[v]);
  if (!s.colors.empty()) s.colors.push_back(s.colors[v]);
  if (!s.vertex_uvs.empty()) s.vertex_uvs.push_back(s.vertex_uvs[v]);
  return int(s.points.size()) - 1;
}

//! Faces referring to a vertex whose position is bitwise equal to that of a lower-id vertex
//! used by some face are pointed at that lower id: duplicated, unwelded vertices (a crack
//! along which the surface falls apart) are joined. The copies stay, unreferenced, so vertex
//! ids of the file stay valid.
void weld_duplicates(Soup& s, RepairLog& log) {
  std::vector<char> used(s.points.size(), 0);
  for (auto& t : s.tris)
    for (int v : t) used[v] = 1;
  std::vector<int> order;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) order.push_back(int(v));
  auto less = [&](int a, int b) {
    const Vec3 &p = s.points[a], &q = s.points[b];
    for (int k = 0; k < 3; ++k)
      if (p[k] != q[k]) return p[k] < q[k];
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> to(s.points.size());
  std::iota(to.begin(), to.end(), 0);
  for (std::size_t i = 1; i < order.size(); ++i)
    if (s.points[order[i]] == s.points[order[i - 1]]) {
      to[order[i]] = to[order[i - 1]];  // the group's lowest id (sorted by id within a position)
      ++log.vertices_welded;
    }
  if (!log.vertices_welded) return;
  for (auto& t : s.tris)
    for (int& v : t) v = to[v];
}

// drop degenerate faces (with their source polygon and UVs)
void drop_degenerate_faces(Soup& s, RepairLog& log) {
  std::size_t out = 0;
  for (std::size_t f = 0; f < s.tris.size(); ++f) {
    if (degenerate_kind(s, s.tris[f])) {
      ++log.degenerate_faces_dropped;
      continue;
    }
    s.tris[out] = s.tris[f];
    s.source[out] = s.source[f];
    if (!s.uvs.empty()) s.uvs[out] = s.uvs[f];
    ++out;
  }
  s.tris.resize(out);
  s.source.resize(out);
  if (!s.uvs.empty()) s.uvs.resize(out);
}

// glue faces pairwise along edges; on a non-manifold edge keep the first face and the
// first later one traversing it the other way (else the second face), cut the rest
std::vector<Link> glue_faces(const Soup& s, RepairLog& log) {
  auto e = edge_uses(s);
  auto g = edge_groups(e);
  std::vector<Link> links;
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    std::size_t n = g[i + 1] - g[i];
    if (n < 2) continue;
    auto& u = e[g[i]];
    int a = int(u.key >> 32), b = int(u.key & 0xffffffffu);
    std::size_t partner = g[i] + 1;
    if (n > 2) {
      ++log.non_manifold_edges_cut;
      auto dir = [&](const EdgeUse& x) { return s.tris[x.face][x.k] == a; };
      for (std::size_t j = g[i] + 1; j < g[i + 1]; ++j)
        if (dir(e[j]) != dir(u)) {
          partner = j;
          break;
        }
    }
    links.push_back({u.face, e[partner].face, a, b});
  }
  return links;
}

// the BFS fixed each component's orientation up to a global flip; choose it: a closed
// component (every edge glued), or an open one enclosing a clear volume, faces outward
// (positive signed volume), a sheet keeps the winding of the majority of its faces (ties:
// its lowest face's)
// (state: per face 0 keep, 1 flip, as the BFS left it; cut: the links it cut)
void choose_windings(const Soup& s, const std::vector<Link>& links, const std::vector<std::vector<int>>& adj,
                     const std::vector<char>& cut, std::vector<int>& state, RepairLog& log) {
  std::vector<int> comp(s.tris.size(), -1), degree(s.tris.size(), 0);
  for (std::size_t i = 0; i < links.size(); ++i)
    if (!cut[i]) ++degree[links[i].f], ++degree[links[i].g];
  std::vector<std::vector<int>> members;
  for (std::size_t seed = 0; seed < s.tris.size(); ++seed) {
    if (comp[seed] >= 0) continue;
    int c = int(members.size());
    members.emplace_back(1, int(seed));
    comp[seed] = c;
    for (std::size_t q = 0; q < members[c].size(); ++q)
      for (int li : adj[members[c][q]]) {
        if (cut[li]) continue;
        int other = links[li].f == members[c][q] ? links[li].g : links[li].f;
        if (comp[other] < 0) comp[other] = c, members[c].push_back(other);
      }
  }
  for (auto& faces : members) {
    bool closed = true;
    std::size_t flipped = 0;
    for (int f : faces) {
      closed = closed && degree[f] == 3;
      flipped += state[f] == 1;
    }
    // signed volume of the cone from the vertices' mean over the oriented faces, and area
    Vec3 o(0, 0, 0);
    for (int f : faces)
      for (int v : s.tris[f]) o += s.points[v];
    o /= 3.0 * double(faces.size());
    double vol = 0, area = 0;
    for (int f : faces) {
      auto t = s.tris[f];
      if (state[f] == 1) std::swap(t[1], t[2]);
      const Vec3 n = OpenMesh::cross(s.points[t[1]] - o, s.points[t[2]] - o);
      vol += OpenMesh::dot(s.points[t[0]] - o, n) / 6.0;
      area += OpenMesh::cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]).norm() / 2.0;
    }
    // an open surface that still encloses a clear volume (a scan with holes) is turned
    // outward like a closed one; a sheet (|V| small against A^1.5: a sphere has 0.094)
    // keeps its majority winding
    const bool encloses = closed || std::abs(vol) > 0.01 * area * std::sqrt(area);
    const bool reverse = encloses ? vol < 0 : 2 * flipped > faces.size();
    if (reverse)
      for (int f : faces) state[f] ^= 1;
    std::size_t flips = 0;
    for (int f : faces) flips += state[f] == 1;
    if (2 * flips > faces.size()) ++log.components_reversed;  // most of it was stored inside out
  }
}

// orient each component by BFS from its lowest face; a link that cannot be made consistent
// (Moebius-like) is cut
void orient_components(Soup& s, std::vector<Link>& links, RepairLog& log) {
  std::vector<std::vector<int>> adj(s.tris.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    adj[links[i].f].push_back(int(i));
    adj[links[i].g].push_back(int(i));
  }
  std::vector<int> state(s.tris.size(), -1);  // -1 unvisited, 0 keep, 1 flip
  std::vector<char> cut(links.size(), 0);
  auto same_dir = [&](const Link& l) {
    auto &tf = s.tris[l.f], &tg = s.tris[l.g];
    return (tf[(corner_of(tf, l.a) + 1) % 3] == l.b) == (tg[(corner_of(tg, l.a) + 1) % 3] == l.b);
  };
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < s.tris.size(); ++seed) {
    if (state[seed] >= 0) continue;
    state[seed] = 0;
    queue.assign(1, int(seed));
    for (std::size_t q = 0; q < queue.size(); ++q) {
      int f = queue[q];
      for (int li : adj[f]) {
        auto& l = links[li];
        int other = l.f == f ? l.g : l.f;
        int want = state[f] ^ (same_dir(l) ? 1 : 0);
        if (state[other] < 0) {
          state[other] = want;
          queue.push_back(other);
        } else if (state[other] != want) {
          cut[li] = 1;
        }
      }
    }
  }
  choose_windings(s, links, adj, cut, state, log);
  for (std::size_t f = 0; f < s.tris.size(); ++f)
    if (state[f] == 1) {
      flip(s, f);
      ++log.faces_flipped;
    }
  std::size_t out = 0;
  for (std::size_t i = 0; i < links.size(); ++i)
    if (!cut[i]) links[out++] = links[i];
    else ++log.non_manifold_edges_cut;
  links.resize(out);
}

// one vertex per fan: the first fan (by lowest corner) keeps the id, others get copies
void split_fans(Soup& s, const std::vector<Link>& links, RepairLog& log) {
  UnionFind uf(s.tris.size() * 3);
  auto roots = corner_roots(s, links, uf);
  std::vector<int> first_root(s.points.size(), -1);
  std::map<int, int> copy_of_root;
  for (std::size_t c = 0; c < roots.size(); ++c) {
    int v = s.tris[c / 3][c % 3];
    if (first_root[v] < 0) first_root[v] = roots[c];
    if (roots[c] == first_root[v]) continue;
    auto it = copy_of_root.find(roots[c]);
    if (it == copy_of_root.end()) {
      it = copy_of_root.emplace(roots[c], add_vertex_copy(s, v)).first;
      ++log.vertices_split;
    }
    s.tris[c / 3][c % 3] = it->second;
  }
}

void repair(Soup& s, RepairLog& log) {
  // 0. weld duplicated vertices (before the degenerate test: welding can collapse a face)
  weld_duplicates(s, log);
  // 1. drop degenerate faces
  drop_degenerate_faces(s, log);
  // 2. glue faces pairwise along edges, cutting non-manifold ones
  std::vector<Link> links = glue_faces(s, log);
  // 3. orient each component, cutting links that cannot be made consistent
  orient_components(s, links, log);
  // 4. one vertex per fan
  split_fans(s, links, log);
}

void remove_unreferenced(Soup& s, RepairLog& log) {
  std::vector<int> map(s.points.size(), -1);
  for (auto& t : s.tris)
    for (int v : t) map[v] = 0;
  int n = 0;
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] == 0) {
      map[v] = n;
      s.points[n] = s.points[v];
      if (!s.colors.empty()) s.colors[n] = s.colors[v];
      if (!s.vertex_uvs.empty()) s.vertex_uvs[n] = s.vertex_uvs[v];
      ++n;
    }
  log.unreferenced_removed += int(s.points.size()) - n;
  s.points.resize(n);
  if (!s.colors.empty()) s.colors.resize(n);
  if (!s.vertex_uvs.empty()) s.vertex_uvs.resize(n);
  for (auto& t : s.tris)
    for (int& v : t) v = map[v];
}
}  // namespace

bool RepairLog::empty() const {
  return !vertices_welded && !degenerate_faces_dropped && !faces_flipped && !non_manifold_edges_cut &&
         !vertices_split && !faces_isolated && !unreferenced_removed;
}

std::string RepairLog::summary() const {
  std::vector<std::string> parts;
  if (vertices_welded) parts.push_back("welded " + plural(vertices_welded, "duplicated vertex", "duplicated vertices"));
  if (degenerate_faces_dropped) parts.push_back("dropped " + plural(degenerate_faces_dropped, "degenerate face", "degenerate faces"));
  if (faces_flipped)
    parts.push_back("flipped " + plural(faces_flipped, "face", "faces") +
                    (components_reversed ? " (" + plural(components_reversed, "component", "components") +
                                               " reversed as a whole)"
                                         : std::string()));
  if (non_manifold_edges_cut) parts.push_back("cut " + plural(non_manifold_edges_cut, "edge link", "edge links"));
  if (vertices_split) parts.push_back("added " + plural(vertices_split, "vertex copy", "vertex copies") + " to split non-manifold vertices");
  if (faces_isolated) parts.push_back("isolated " + plural(faces_isolated, "face", "faces") + " OpenMesh could not attach");
  if (unreferenced_removed) parts.push_back("removed " + plural(unreferenced_removed, "unreferenced vertex", "unreferenced vertices"));
  if (parts.empty()) return "nothing to repair";
  std::string s;
  for (auto& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

nlohmann::json RepairLog::to_json() const {
  return {{"vertices_welded", vertices_welded},
          {"degenerate_faces_dropped", degenerate_faces_dropped},
          {"faces_flipped", faces_flipped},
          {"components_reversed", components_reversed},
          {"non_manifold_edges_cut", non_manifold_edges_cut},
          {"vertices_split", vertices_split},
          {"faces_isolated", faces_isolated},
          {"unreferenced_removed", unreferenced_removed},
          {"summary", summary()}};
}

TriMesh build_trimesh(const RawMesh& raw, const LoadMeshOptions& opts, RepairLog* log_out) {
  const std::string& name = raw.name;
  RepairLog log;
  log.degenerate_faces_dropped = raw.dropped_degenerate;
  if (raw.points.empty()) throw InvalidInput(name + ": no vertices; the file is empty or not a mesh");
  if (raw.polygons.empty())
    throw InvalidInput(name + ": " + plural(raw.points.size(), "vertex", "vertices") +
                       " but no faces (a point cloud?); load-mesh needs a triangle or polygon mesh");
  for (std::size_t v = 0; v < raw.points.size(); ++v) {
    auto& p = raw.points[v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InvalidInput(name + ": vertex " + std::to_string(v) + " has a non-finite coordinate " + fmt_vec(p) +
                         "; fix or remove that vertex in the source file (repair cannot invent positions)");
  }
  const long nv = long(raw.points.size());
  bool all_triangles = true;
  for (std::size_t f = 0; f < raw.polygons.size(); ++f) {
    auto& poly = raw.polygons[f];
    if (poly.size() != 3) all_triangles = false;
    for (int v : poly)
      if (v < 0 || v >= nv)
        throw InvalidInput(name + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           ", but the file has " + plural(std::size_t(nv), "vertex", "vertices") +
                           " (valid ids 0.." + std::to_string(nv - 1) +
                           "); the file is truncated or its indices are corrupt (repair cannot fix this)");
  }

  // UVs per corner: OBJ vt per face corner, else PLY per-vertex u,v
  bool poly_uvs = !raw.polygon_uvs.empty();
  for (std::size_t f = 0; poly_uvs && f < raw.polygons.size(); ++f)
    if (raw.polygon_uvs[f].size() != raw.polygons[f].size()) poly_uvs = false;

  Soup s;
  s.points = raw.points;
  s.colors = raw.vertex_colors;
  s.vertex_uvs = raw.vertex_uvs;
  const bool uvs = poly_uvs || !raw.vertex_uvs.empty();
  std::size_t short_polys = 0, first_short = 0;
  for (std::size_t f = 0; f < raw.polygons.size(); ++f) {
    auto& poly = raw.polygons[f];
    if (poly.size() < 3) {
      if (!short_polys++) first_short = f;
      continue;
    }
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
      s.tris.push_back({poly[0], poly[i], poly[i + 1]});
      s.source.push_back(int(f));
      if (uvs) {
        auto uv = [&](std::size_t k) { return poly_uvs ? raw.polygon_uvs[f][k] : raw.vertex_uvs[poly[k]]; };
        s.uvs.push_back({uv(0), uv(i), uv(i + 1)});
      }
    }
  }
  if (short_polys) {
    if (!opts.repair)
      throw InvalidInput(name + ": " + plural(short_polys, "degenerate face", "degenerate faces") + " (first: face " +
                         std::to_string(first_short) + " has " +
                         plural(raw.polygons[first_short].size(), "vertex", "vertices") + "); " + kRepairHint +
                         "drop degenerate faces");
    log.degenerate_faces_dropped += int(short_polys);
  }

  if (opts.repair)
    repair(s, log);
  else
    validate(s, name, all_triangles && !short_polys);
  if (s.tris.empty()) throw InvalidInput(name + ": no faces left after dropping degenerate ones");
  if (opts.remove_unreferenced) remove_unreferenced(s, log);

  TriMesh out;
  out.source_name = name;
  auto& m = out.mesh;
  m.reserve(s.points.size(), s.tris.size() * 3 / 2, s.tris.size());
  for (auto& p : s.points) m.add_vertex(p);
  std::vector<std::array<Vec2, 3>> uv_out;
  // add_face prints to omerr for faces repair isolates; without repair none can fail
  std::optional<QuietOpenMesh> quiet;
  if (opts.repair) quiet.emplace();
  for (std::size_t f = 0; f < s.tris.size(); ++f) {
    auto& t = s.tris[f];
    OMesh::FaceHandle fh = m.add_face(OMesh::VertexHandle(t[0]), OMesh::VertexHandle(t[1]), OMesh::VertexHandle(t[2]));
    if (!fh.is_valid()) {
      if (!opts.repair)
        throw InvalidInput(name + ": face " + std::to_string(s.source[f]) + " (vertices " + tri_vertices(t) +
                           ") cannot be attached to the surface (complex edge or vertex); " + kRepairHint +
                           "isolate such faces");
      // last resort: give the face its own vertices
      std::array<OMesh::VertexHandle, 3> vh;
      for (int k = 0; k < 3; ++k) {
        int c = add_vertex_copy(s, t[k]);
        vh[k] = m.add_vertex(s.points[c]);
      }
      fh = m.add_face(vh[0], vh[1], vh[2]);
      ++log.faces_isolated;
    }
    if (!s.uvs.empty()) uv_out.push_back(s.uvs[f]);
  }
  if (!s.colors.empty()) out.vertex_colors = s.colors;
  for (auto& t : uv_out)
    for (auto& u : t) out.corner_uvs.push_back(u);
  update_face_normals(out);
  if (log_out) *log_out = log;
  return out;
}

}  // namespace patina
