#include "nodes/domain/quadrangulate.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <memory>
#include <string>

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include "framework/errors.h"
#include "nodes/domain/extract.h"
#include "nodes/metrics/shape_number.h"

namespace patina {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

struct OsdPoint {
  double x = 0, y = 0, z = 0;
  void Clear(void* = nullptr) { x = y = z = 0; }
  void AddWithWeight(const OsdPoint& p, double w) {
    x += w * p.x;
    y += w * p.y;
    z += w * p.z;
  }
};

std::pair<int, int> key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

// Steiner vertices (fan centres, ring vertices): M_Q vertex ncv + s, at sum_k w_k * corner_k
// of its face (local corners), which is also where its M_H0 vertex is located on M_B
using Weights = std::vector<std::pair<int, double>>;

struct Diagonal {
  int face, i, j;
};

// sum over the parts of area x the square of the part's longest edge or diagonal: how long
// the edges of a split are over the face (a ladder of thin quads across a round face has long
// edges everywhere, a fan only towards far corners)
double cost(const std::vector<Vec3>& p) {
  Vec3 nrm(0, 0, 0);
  double l = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    nrm += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
    for (std::size_t j = i + 1; j < p.size(); ++j) l = std::max(l, (p[i] - p[j]).norm());
  }
  return 0.5 * nrm.norm() * l * l;
}

// The split of coarse face f into the parts of M_Q (greedy, fan, ring), adding to the state
// every face's split shares: M_Q's diagonals, valences, Steiner vertices and split faces.
struct FaceSplit {
  const PolyMesh& coarse;
  const QuadrangulateParams& params;
  const int ncv;
  QuadMesh& out;
  const std::map<std::pair<int, int>, int>& coarse_edge;  // vertex pair -> coarse edge
  std::map<std::pair<int, int>, Diagonal>& diagonals;
  std::vector<int>& valence;  // of M_Q, which M_H0's corner vertices inherit
  std::vector<Vec3>& steiner;
  std::vector<Weights>& steiner_loc;
  std::vector<int>& steiner_face;               // the coarse face of each Steiner vertex
  std::set<std::pair<int, int>>& steiner_edges;  // M_Q edges with a Steiner end (vertex ids)
  const int f;
  const std::vector<int>& F;
  const int n;

  // a vertex of a split of F: ref >= 0 is local corner ref of F, ref < 0 Steiner vertex -1 - ref
  int vid(int r) const { return r >= 0 ? F[r] : ncv + (-1 - r); }
  Vec3 pos(int r) const { return r >= 0 ? coarse.points[F[r]] : steiner[-1 - r]; }
  int new_steiner(const Vec3& p, Weights w, int sides) {
    steiner.push_back(p);
    steiner_loc.push_back(std::move(w));
    steiner_face.push_back(f);
    valence.push_back(sides);
    return -int(steiner.size());
  }
  bool forbidden(int a, int b) const {  // refs a, b
    const auto k = key(vid(a), vid(b));
    if (a < 0 || b < 0) return steiner_edges.count(k) > 0;
    return coarse_edge.count(k) > 0 || diagonals.count(k) > 0;
  }
  void add_part(const std::vector<int>& part) {
    const int np = int(part.size());
    std::vector<int> verts, corners;
    for (int r : part) verts.push_back(vid(r)), corners.push_back(r < 0 ? -1 : r);
    for (int k = 0; k < np; ++k) {
      const int i = part[k], j = part[(k + 1) % np];
      if (i < 0 || j < 0) steiner_edges.insert(key(vid(i), vid(j)));
      else if ((i + 1) % n != j && (j + 1) % n != i) diagonals[key(F[i], F[j])] = {f, i, j};
    }
    out.split_faces.push_back(verts);
    out.split_face_coarse.push_back(f);
    out.split_face_corners.push_back(corners);
  }
  // the greedy split of a polygon given by refs
  std::vector<std::vector<int>> greedy(const std::vector<int>& poly, bool commit) {
    std::vector<Vec3> pts;
    for (int r : poly) pts.push_back(pos(r));
    auto parts = split_polygon(
        pts,
        [&](int i, int j) {
          if (forbidden(poly[i], poly[j])) return -1;
          if (!commit) return 0;
          return std::max(valence[vid(poly[i])], valence[vid(poly[j])]) + 1 > params.max_valence ? 1 : 0;
        },
        [&](int i, int j) {
          if (!commit) return;
          valence[vid(poly[i])]++;
          valence[vid(poly[j])]++;
        });
    for (auto& part : parts)
      for (int& i : part) i = poly[i];
    return parts;
  }
  double greedy_cost(const std::vector<int>& poly) {
    double c = 0;
    for (const auto& part : greedy(poly, false)) {
      std::vector<Vec3> q;
      for (int r : part) q.push_back(pos(r));
      c += cost(q);
    }
    return c;
  }
  // the fan of polygon `poly` around `centre` (a Steiner ref): quads (centre, 2i, 2i+1, 2i+2),
  // a triangle closing an odd count
  double fan_cost(const std::vector<int>& poly, const Vec3& cen) const {
    const int m = int(poly.size());
    double c = 0;
    for (int i = 0; i + 1 < m; i += 2) c += cost({cen, pos(poly[i]), pos(poly[i + 1]), pos(poly[(i + 2) % m])});
    if (m % 2 == 1) c += cost({cen, pos(poly[m - 1]), pos(poly[0])});
    return c;
  }
  void make_fan(const std::vector<int>& poly, int centre) {
    const int m = int(poly.size());
    for (int i = 0; i < m; i += 2) valence[vid(poly[i])]++, valence[vid(centre)]++;  // the spokes (to corner m - 1 too when m is odd)
    for (int i = 0; i + 1 < m; i += 2) add_part({centre, poly[i], poly[i + 1], poly[(i + 2) % m]});
    if (m % 2 == 1) add_part({centre, poly[m - 1], poly[0]});
  }
  // the centre of polygon `poly` (local corners): the mean of four corners spread by arc length
  std::pair<Vec3, Weights> spread_centre(const std::vector<int>& poly) const {
    const int m = int(poly.size());
    auto P = [&](int i) { return coarse.points[F[poly[((i % m) + m) % m]]]; };
    std::vector<double> at(m + 1, 0.0);
    for (int i = 0; i < m; ++i) at[i + 1] = at[i] + (P(i + 1) - P(i)).norm();
    Weights w;
    Vec3 cen(0, 0, 0);
    for (int q = 0, prev = -1; q < 4; ++q) {  // the corner nearest to each quarter, increasing
      int best = prev + 1;
      for (int i = prev + 1; i <= m - 4 + q; ++i)
        if (std::fabs(at[i] - at[m] * q / 4.0) < std::fabs(at[best] - at[m] * q / 4.0)) best = i;
      w.emplace_back(poly[best], 0.25);
      cen += P(best) * 0.25;
      prev = best;
    }
    return std::pair(cen, w);
  }
  // a ring of quads along the border of a deep polygon (local corners), around an inner polygon
  // of about 12 vertices that is split as a fan or greedily; false when it does not apply
  bool ring(const std::vector<int>& poly) {
    const int m = int(poly.size());
    if (params.ring_depth <= 0 || m < 10) return false;
    auto P = [&](int i) { return coarse.points[F[poly[((i % m) + m) % m]]]; };
    std::vector<double> at(m + 1, 0.0);
    Vec3 area(0, 0, 0);
    for (int i = 0; i < m; ++i) at[i + 1] = at[i] + (P(i + 1) - P(i)).norm(), area += OpenMesh::cross(P(i), P(i + 1));
    const double perimeter = at[m], spacing = perimeter / m;
    if (!(perimeter > 0) || area.norm() / perimeter < params.ring_depth * spacing) return false;  // 2A / L
    // about 12 inner vertices (a fan of about 12 spokes has wedges about as wide as long),
    // as many fewer than the corners as is even
    const int r = std::min(m - 2, m % 2 == 0 ? 12 : (m >= 15 ? 13 : 11));
    // spokes s_0 < s_1 < ... < s_{r-1} (< s_0 + m) with odd gaps, their arc lengths as even as
    // possible: dynamic programme over (spoke j, corner), for every start corner
    const double gap = perimeter / r;
    auto arc = [&](int a, int b) {  // arc length from corner a to corner b >= a (indices may exceed m)
      auto A = [&](int i) { return at[i % m] + (i / m) * perimeter; };
      return A(b) - A(a);
    };
    double best_cost = std::numeric_limits<double>::infinity();
    std::vector<int> spokes;
    for (int start = 0; start < m; ++start) {
      // c[j][i]: the best cost with spoke j at corner start + i
      std::vector<std::vector<double>> c(r + 1, std::vector<double>(m + 1, std::numeric_limits<double>::infinity()));
      std::vector<std::vector<int>> from(r + 1, std::vector<int>(m + 1, -1));
      c[0][0] = 0;
      for (int j = 0; j < r; ++j)
        for (int i = 0; i <= m; ++i) {
          if (!std::isfinite(c[j][i])) continue;
          for (int d = 1; i + d <= m; d += 2) {
            const double g = arc(start + i, start + i + d) - gap;
            const double v = c[j][i] + g * g;
            if (v < c[j + 1][i + d]) c[j + 1][i + d] = v, from[j + 1][i + d] = i;
          }
        }
      if (c[r][m] < best_cost) {
        best_cost = c[r][m];
        spokes.assign(r, 0);
        for (int j = r, i = m; j > 0; --j) {
          i = from[j][i];
          spokes[j - 1] = (start + i) % m;
        }
      }
    }
    if (spokes.empty()) return false;
    // the sectors between consecutive spokes, with their ring vertices I_j on the way from
    // corner s_j towards the centre, one spacing in
    const auto [cen, cen_w] = spread_centre(poly);
    std::vector<int> inner(r);
    std::vector<Vec3> ipos(r);
    std::vector<Weights> iw(r);
    for (int j = 0; j < r; ++j) {
      const Vec3 p = P(spokes[j]);
      const double len = (cen - p).norm();
      const double a = std::clamp(len > 0 ? spacing / len : 0.5, 0.1, 0.5);
      ipos[j] = p + (cen - p) * a;
      iw[j] = {{poly[spokes[j]], 1 - a}};
      for (const auto& [k, w] : cen_w) iw[j].emplace_back(k, a * w);
    }
    // plan every sector's split before committing anything: a sector whose split would repeat
    // an edge leaves the polygon to the fan or the greedy split
    std::vector<std::vector<std::vector<int>>> sector_parts(r);
    std::vector<std::vector<int>> sectors(r);
    const int first = -int(steiner.size()) - 1;  // the ref ring vertex 0 will get
    auto iref = [&](int j) { return first - (j % r); };
    steiner.insert(steiner.end(), ipos.begin(), ipos.end());  // provisional, for pos()
    bool ok = true;
    for (int j = 0; j < r && ok; ++j) {
      auto& sec = sectors[j];
      sec = {iref(j)};
      const int a = spokes[j], b = spokes[(j + 1) % r] + (spokes[(j + 1) % r] <= a ? m : 0);
      for (int i = a; i <= b; ++i) sec.push_back(poly[i % m]);
      sec.push_back(iref(j + 1));
      try {
        sector_parts[j] = greedy(sec, false);  // a sector of one side is already a quad
      } catch (const InvalidInput&) {
        ok = false;
      }
    }
    steiner.resize(steiner.size() - r);
    if (!ok) return false;
    for (int j = 0; j < r; ++j) inner[j] = new_steiner(ipos[j], iw[j], 2);
    for (int j = 0; j < r; ++j) {
      valence[vid(poly[spokes[j]])]++, valence[vid(inner[j])]++;
      std::set<std::pair<int, int>> sides;
      for (std::size_t k = 0; k < sectors[j].size(); ++k)
        sides.insert(key(sectors[j][k], sectors[j][(k + 1) % sectors[j].size()]));
      for (const auto& part : sector_parts[j]) {
        for (std::size_t k = 0; k < part.size(); ++k)  // the sector's diagonals
          if (!sides.count(key(part[k], part[(k + 1) % part.size()])))
            valence[vid(part[k])]++, valence[vid(part[(k + 1) % part.size()])]++;
        add_part(part);
      }
    }
    // the inner polygon: a fan around the centre when allowed and cheaper, else greedy
    if (params.fan_sides > 0 && r >= params.fan_sides && (r + 1) / 2 <= params.max_valence &&
        fan_cost(inner, cen) < greedy_cost(inner)) {
      make_fan(inner, new_steiner(cen, cen_w, 0));
    } else {
      for (const auto& part : greedy(inner, true)) add_part(part);
    }
    return true;
  }
  // splits polygon `poly` (local corners of F, in order): a ring around an inner polygon when
  // it is deep, else a fan around a new centre when that is cheaper than the greedy split; a
  // polygon whose centre would exceed max_valence is first cut in two at its shortest diagonal
  // between opposite corners
  void split(const std::vector<int>& poly) {
    const int m = int(poly.size());
    if (ring(poly)) return;
    if (params.fan_sides > 0 && m >= params.fan_sides) {
      auto P = [&](int i) { return coarse.points[F[poly[((i % m) + m) % m]]]; };
      if ((m + 1) / 2 > params.max_valence) {
        int best = -1;
        double best_len = 0;
        for (int i = 0; i < m; ++i) {
          const int j = (i + m / 2) % m;
          if (i > j || forbidden(poly[i], poly[j])) continue;
          const double len = (P(i) - P(j)).norm();
          if (best < 0 || len < best_len) best = i, best_len = len;
        }
        if (best >= 0) {
          const int j = best + m / 2;
          valence[F[poly[best]]]++;
          valence[F[poly[j]]]++;
          diagonals[key(F[poly[best]], F[poly[j]])] = {f, poly[best], poly[j]};
          std::vector<int> a(poly.begin() + best, poly.begin() + j + 1), b(poly.begin() + j, poly.end());
          b.insert(b.end(), poly.begin(), poly.begin() + best + 1);
          split(a);
          split(b);
          return;
        }
      } else {
        const auto [cen, cen_w] = spread_centre(poly);
        if (fan_cost(poly, cen) < greedy_cost(poly)) {
          make_fan(poly, new_steiner(cen, cen_w, 0));
          return;
        }
      }
    }
    for (const auto& part : greedy(poly, true)) add_part(part);
  }
};


// One Catmull-Clark step of M_Q (its split faces; the coarse mesh's sharp edges as infinitely
// sharp creases when params.creases): level 0 of the refiner is M_Q, level 1 M_H0.
std::unique_ptr<Far::TopologyRefiner> refine_once(const PolyMesh& coarse, const QuadrangulateParams& params,
                                                  const QuadMesh& out, int num_vertices) {
  std::vector<int> nverts, indices;
  for (const auto& q : out.split_faces) {
    nverts.push_back(int(q.size()));
    indices.insert(indices.end(), q.begin(), q.end());
  }
  std::vector<int> crease_pairs;
  std::vector<float> crease_weights;
  if (params.creases)
    for (const auto& e : coarse.edges)
      if (e.sharp) {
        crease_pairs.push_back(e.v0);
        crease_pairs.push_back(e.v1);
        crease_weights.push_back(Sdc::Crease::SHARPNESS_INFINITE);
      }
  Far::TopologyDescriptor desc;
  desc.numVertices = num_vertices;
  desc.numFaces = int(nverts.size());
  desc.numVertsPerFace = nverts.data();
  desc.vertIndicesPerFace = indices.data();
  desc.numCreases = int(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
  if (!refiner) throw InvalidInput("quadrangulate: OpenSubdiv rejected the quadrangulated coarse mesh topology");
  const Far::TopologyLevel& l0 = refiner->GetLevel(0);
  for (int e = 0; e < l0.GetNumEdges(); ++e)
    if (l0.IsEdgeNonManifold(e) || l0.GetEdgeFaces(e).size() > 2)
      throw InvalidInput("quadrangulate: the split coarse mesh has a non-manifold edge between coarse vertices " +
                         std::to_string(l0.GetEdgeVertices(e)[0]) + " and " + std::to_string(l0.GetEdgeVertices(e)[1]));
  Far::TopologyRefiner::UniformOptions uo(1);
  uo.fullTopologyInLastLevel = true;
  refiner->RefineUniform(uo);
  return refiner;
}

// Where each M_H0 vertex sits on M_B: out.vertex_location from M_Q's corners, Steiner vertices,
// coarse edges and diagonals (l0: M_Q as the refiner's level 0).
void locate_vertices(const PolyMesh& coarse, int ncv, const Far::TopologyLevel& l0, const std::vector<Weights>& steiner_loc,
                     const std::vector<int>& steiner_face, const std::map<std::pair<int, int>, int>& coarse_edge,
                     const std::map<std::pair<int, int>, Diagonal>& diagonals, QuadMesh& out) {
  out.vertex_location.resize(out.points.size());
  // adds M_Q vertex v (a corner or a Steiner vertex of coarse face cf) with weight w
  auto add_vertex = [&](QuadVertexLocation& L, int cf, int v, double w) {
    if (v >= ncv) {
      for (const auto& [c, cw] : steiner_loc[v - ncv]) L.add(c, cw * w);
      return;
    }
    const auto& F = coarse.faces[cf];
    L.add(int(std::find(F.begin(), F.end(), v) - F.begin()), w);
  };
  for (int v = 0; v < l0.GetNumVertices(); ++v) {
    auto& L = out.vertex_location[l0.GetVertexChildVertex(v)];
    if (v >= ncv) {
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = steiner_face[v - ncv];
      add_vertex(L, L.id, v, 1.0);
      continue;
    }
    L.kind = QuadVertexLocation::Kind::Corner;
    L.id = v;
    L.weight[0] = 1;
  }
  for (int e = 0; e < l0.GetNumEdges(); ++e) {
    const auto ev = l0.GetEdgeVertices(e);
    auto& L = out.vertex_location[l0.GetEdgeChildVertex(e)];
    const auto k = key(ev[0], ev[1]);
    if (ev[0] >= ncv || ev[1] >= ncv) {  // an edge from a Steiner vertex: halfway along it
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = steiner_face[std::max(ev[0], ev[1]) - ncv];
      add_vertex(L, L.id, ev[0], 0.5);
      add_vertex(L, L.id, ev[1], 0.5);
    } else if (auto it = coarse_edge.find(k); it != coarse_edge.end()) {
      L.kind = QuadVertexLocation::Kind::Edge;
      L.id = it->second;
      L.weight[0] = 0.5;
    } else {
      const Diagonal& d = diagonals.at(k);
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = d.face;
      L.add(d.i, 0.5);
      L.add(d.j, 0.5);
    }
  }
  for (int q = 0; q < l0.GetNumFaces(); ++q) {
    auto& L = out.vertex_location[l0.GetFaceChildVertex(q)];
    L.kind = QuadVertexLocation::Kind::Face;
    L.id = out.split_face_coarse[q];
    for (int v : out.split_faces[q]) add_vertex(L, L.id, v, 1.0 / double(out.split_faces[q].size()));
  }
}

// M_H0's quads in parent order with their coarse face and shape number, its valences, boundary
// vertices and creases (l0, l1: the refiner's levels 0 and 1).
void fill_quads(const Far::TopologyLevel& l0, const Far::TopologyLevel& l1, QuadMesh& out) {
  out.faces.resize(l1.GetNumFaces());
  out.face_coarse.resize(l1.GetNumFaces());
  out.shape_numbers.resize(l1.GetNumFaces());
  for (int q = 0; q < l0.GetNumFaces(); ++q)
    for (int child : l0.GetFaceChildFaces(q)) out.face_coarse[child] = out.split_face_coarse[q];
  for (int f = 0; f < l1.GetNumFaces(); ++f) {
    const auto fv = l1.GetFaceVertices(f);
    if (fv.size() != 4) throw InvalidInput("quadrangulate: OpenSubdiv produced a non-quad face");
    out.faces[f] = {fv[0], fv[1], fv[2], fv[3]};
    out.shape_numbers[f] = quad_shape_number(out.points[fv[0]], out.points[fv[1]], out.points[fv[2]], out.points[fv[3]]);
  }
  out.valences.resize(l1.GetNumVertices());
  out.on_boundary.assign(l1.GetNumVertices(), 0);
  for (int v = 0; v < l1.GetNumVertices(); ++v) out.valences[v] = l1.GetVertexEdges(v).size();
  for (int e = 0; e < l1.GetNumEdges(); ++e)
    if (l1.GetEdgeFaces(e).size() == 1)
      for (int v : l1.GetEdgeVertices(e)) out.on_boundary[v] = 1;
  for (int e = 0; e < l1.GetNumEdges(); ++e)
    if (l1.GetEdgeSharpness(e) >= Sdc::Crease::SHARPNESS_INFINITE) {
      const auto ev = l1.GetEdgeVertices(e);
      out.creases.push_back({std::min(ev[0], ev[1]), std::max(ev[0], ev[1])});
    }
  std::sort(out.creases.begin(), out.creases.end());
}

}  // namespace

std::vector<std::vector<int>> split_polygon(const std::vector<Vec3>& corners,
                                            const std::function<int(int, int)>& diagonal_class,
                                            const std::function<void(int, int)>& on_cut) {
  const int n = int(corners.size());
  if (n < 3) throw InvalidInput("quadrangulate: a polygon with " + std::to_string(n) + " corners cannot be split");
  std::vector<int> rest(n);
  for (int i = 0; i < n; ++i) rest[i] = i;
  std::vector<std::vector<int>> out;
  while (rest.size() > 4) {
    const int m = int(rest.size());
    int best = -1, best_class = 2;
    double best_s = std::numeric_limits<double>::infinity();
    for (int s = 0; s < m; ++s) {
      const int a = rest[s], b = rest[(s + 1) % m], c = rest[(s + 2) % m], d = rest[(s + 3) % m];
      const int cls = diagonal_class ? diagonal_class(a, d) : 0;
      if (cls < 0) continue;
      const double q = quad_shape_number(corners[a], corners[b], corners[c], corners[d]);
      if (best < 0 || cls < best_class || (cls == best_class && q < best_s)) {
        best = s;
        best_s = q;
        best_class = cls;
      }
    }
    if (best < 0)
      throw InvalidInput("quadrangulate: every quad cut of a " + std::to_string(m) +
                         "-sided polygon would repeat an existing edge");
    std::vector<int> quad(4);
    for (int k = 0; k < 4; ++k) quad[k] = rest[(best + k) % m];
    out.push_back(quad);
    if (on_cut) on_cut(quad[0], quad[3]);
    // drop the two corners strictly inside the cut
    std::vector<int> next;
    for (int k = 0; k < m; ++k)
      if (k != (best + 1) % m && k != (best + 2) % m) next.push_back(rest[k]);
    rest.swap(next);
  }
  out.push_back(rest);
  return out;
}

QuadMesh quadrangulate(const PolyMesh& coarse, const QuadrangulateParams& params) {
  if (coarse.faces.empty()) throw InvalidInput("quadrangulate: the coarse mesh has no faces");
  if (std::string msg = check_polymesh(coarse); !msg.empty())
    throw InvalidInput("quadrangulate: the coarse mesh is invalid: " + msg + "; it must come from extract");
  const int ncv = int(coarse.points.size());
  QuadMesh out;

  // M_Q: greedy split of every coarse face; diagonals may not repeat an edge.
  std::map<std::pair<int, int>, int> coarse_edge;  // vertex pair -> coarse edge
  for (int e = 0; e < int(coarse.edges.size()); ++e) coarse_edge[key(coarse.edges[e].v0, coarse.edges[e].v1)] = e;
  std::map<std::pair<int, int>, Diagonal> diagonals;
  quadrangulate_params().check(params);
  std::vector<int> valence(ncv, 0);  // of M_Q, which M_H0's corner vertices inherit
  for (const auto& e : coarse.edges) {
    valence[e.v0]++;
    valence[e.v1]++;
  }
  std::vector<Vec3> steiner;
  std::vector<Weights> steiner_loc;
  std::vector<int> steiner_face;                 // the coarse face of each Steiner vertex
  std::set<std::pair<int, int>> steiner_edges;    // M_Q edges with a Steiner end (vertex ids)
  for (int f = 0; f < int(coarse.faces.size()); ++f) {
    const auto& F = coarse.faces[f];
    const int n = int(F.size());
    FaceSplit face_split{coarse, params, ncv, out, coarse_edge, diagonals, valence, steiner, steiner_loc, steiner_face,
                         steiner_edges, f, F, n};
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    try {
      face_split.split(all);
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string(e.what()) + " (coarse face " + std::to_string(f) + ", region " +
                         std::to_string(f < int(coarse.face_region.size()) ? coarse.face_region[f] : -1) +
                         "); refine the partition there");
    }
  }

  // One Catmull-Clark step.
  const std::unique_ptr<Far::TopologyRefiner> refiner = refine_once(coarse, params, out, ncv + int(steiner.size()));
  const Far::TopologyLevel& l0 = refiner->GetLevel(0);
  const Far::TopologyLevel& l1 = refiner->GetLevel(1);

  std::vector<OsdPoint> src(ncv + steiner.size()), dst(l1.GetNumVertices());
  for (int v = 0; v < ncv; ++v) src[v] = {coarse.points[v][0], coarse.points[v][1], coarse.points[v][2]};
  for (std::size_t i = 0; i < steiner.size(); ++i) src[ncv + i] = {steiner[i][0], steiner[i][1], steiner[i][2]};
  Far::PrimvarRefinerReal<double>(*refiner).Interpolate(1, src, dst);
  out.points.resize(dst.size());
  for (std::size_t v = 0; v < dst.size(); ++v) out.points[v] = Vec3(dst[v].x, dst[v].y, dst[v].z);

  // Where each new vertex sits on M_B.
  locate_vertices(coarse, ncv, l0, steiner_loc, steiner_face, coarse_edge, diagonals, out);

  // Quads in parent order, their coarse face and shape number.
  fill_quads(l0, l1, out);
  return out;
}

const ParamBinding<QuadrangulateParams>& quadrangulate_params() {
  using P = QuadrangulateParams;
  static const auto b = ParamBinding<P>("quadrangulate")
      .boolean("creases", &P::creases, "sharp (constraint) coarse edges become infinitely sharp Catmull-Clark creases")
      .integer("max_valence", &P::max_valence, 3, 1000,
               "a cut that would raise an M_H0 corner above this valence is taken only when no other cut is left")
      .integer("fan_sides", &P::fan_sides, 0, 1000,
               "coarse faces with at least this many corners become a fan of quads around a centre vertex when "
               "that gives shorter edges than the greedy split (0 = never)")
      .real("ring_depth", &P::ring_depth, 0, 100,
            "coarse faces of 10 or more corners at least this deep (2 x area / perimeter, in mean side lengths) "
            "get a ring of quads along their border around an inner polygon of about 12 vertices (0 = never)");
  return b;
}

NodeSpec make_quadrangulate_spec() {
  NodeSpec s;
  s.type = "quadrangulate";
  s.version = 3;  // CHANGELOG.md
  s.doc = "split of M_B into quads (greedy by lowest shape number, or a fan around a centre vertex for many-sided faces "
          "where that makes shorter edges), then one Catmull-Clark step -> all-quad M_H0";
  s.inputs = {{"coarse", "PolyMesh", "M_B from extract"}};
  s.outputs = {{"quads", "QuadMesh", "M_H0 with shape numbers, valences, coarse face per quad, vertex locations on M_B"}};
  s.params = quadrangulate_params().specs();
  s.bound_params = quadrangulate_params().echo();
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    const auto p = quadrangulate_params().read(ps);
    auto out = std::make_shared<QuadMesh>(quadrangulate(in.get<PolyMesh>("coarse"), p));
    int regular = 0;
    for (int v : out->valences) regular += v == 4;
    ctx.log(std::to_string(out->faces.size()) + " quads, " + std::to_string(out->points.size()) + " vertices (" +
            std::to_string(out->points.empty() ? 0 : 100 * regular / int(out->points.size())) + "% valence 4)");
    return {{"quads", out}};
  };
  return s;
}

}  // namespace patina
