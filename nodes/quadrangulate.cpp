#include "nodes/quadrangulate.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include "framework/errors.h"
#include "nodes/extract.h"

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
  struct Diagonal {
    int face, i, j;
  };
  std::map<std::pair<int, int>, Diagonal> diagonals;
  if (params.max_valence < 3)
    throw InvalidInput("quadrangulate: max_valence must be >= 3, got " + std::to_string(params.max_valence));
  std::vector<int> valence(ncv, 0);  // of M_Q, which M_H0's corner vertices inherit
  for (const auto& e : coarse.edges) {
    valence[e.v0]++;
    valence[e.v1]++;
  }
  // Fan centres: M_Q vertex ncv + i sits at the mean of four corners of its fan's polygon.
  std::vector<Vec3> steiner;
  std::vector<std::array<int, 4>> steiner_corners;  // local corners of the centre's face
  std::vector<int> steiner_face;                    // the coarse face of each centre
  std::vector<int> split_face_centre;               // per split face: its fan centre, or -1
  // sum over the parts of area x the square of the part's longest edge or diagonal: how long
  // the edges of a split are over the face (a ladder of thin quads across a round face has long
  // edges everywhere, a fan only towards far corners)
  auto cost = [](const std::vector<Vec3>& p) {
    Vec3 nrm(0, 0, 0);
    double l = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      nrm += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
      for (std::size_t j = i + 1; j < p.size(); ++j) l = std::max(l, (p[i] - p[j]).norm());
    }
    return 0.5 * nrm.norm() * l * l;
  };
  for (int f = 0; f < int(coarse.faces.size()); ++f) {
    const auto& F = coarse.faces[f];
    const int n = int(F.size());
    auto forbidden = [&](int i, int j) {  // local corners i, j of F
      const auto k = key(F[i], F[j]);
      return coarse_edge.count(k) > 0 || diagonals.count(k) > 0;
    };
    auto add_part = [&](const std::vector<int>& part, int centre) {
      const int np = int(part.size());
      std::vector<int> verts;
      for (int i : part) verts.push_back(i < 0 ? ncv + centre : F[i]);
      for (int k = 0; k < np; ++k) {
        const int i = part[k], j = part[(k + 1) % np];
        if (i >= 0 && j >= 0 && (i + 1) % n != j && (j + 1) % n != i) diagonals[key(F[i], F[j])] = {f, i, j};
      }
      out.split_faces.push_back(verts);
      out.split_face_coarse.push_back(f);
      out.split_face_corners.push_back(part);
      split_face_centre.push_back(centre);
    };
    // the greedy split of a polygon given by local corners of F
    auto greedy = [&](const std::vector<int>& poly, bool commit) {
      std::vector<Vec3> pts;
      for (int i : poly) pts.push_back(coarse.points[F[i]]);
      auto parts = split_polygon(
          pts,
          [&](int i, int j) {
            if (forbidden(poly[i], poly[j])) return -1;
            if (!commit) return 0;
            return std::max(valence[F[poly[i]]], valence[F[poly[j]]]) + 1 > params.max_valence ? 1 : 0;
          },
          [&](int i, int j) {
            if (!commit) return;
            valence[F[poly[i]]]++;
            valence[F[poly[j]]]++;
          });
      for (auto& part : parts)
        for (int& i : part) i = poly[i];
      return parts;
    };
    // splits polygon `poly` (local corners of F, in order): a fan around a new centre when that
    // is cheaper than the greedy split; a polygon whose centre would exceed max_valence is first
    // cut in two at its shortest diagonal between opposite corners
    std::function<void(const std::vector<int>&)> split = [&](const std::vector<int>& poly) {
      const int m = int(poly.size());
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
          // the centre: the mean of four corners spread by arc length along the polygon
          std::vector<double> at(m + 1, 0.0);
          for (int i = 0; i < m; ++i) at[i + 1] = at[i] + (P(i + 1) - P(i)).norm();
          std::array<int, 4> spread{};
          for (int q = 0, prev = -1; q < 4; ++q) {  // the corner nearest to each quarter, increasing
            int best = prev + 1;
            for (int i = prev + 1; i <= m - 4 + q; ++i)
              if (std::fabs(at[i] - at[m] * q / 4.0) < std::fabs(at[best] - at[m] * q / 4.0)) best = i;
            spread[q] = poly[best];
            prev = best;
          }
          Vec3 cen(0, 0, 0);
          for (int i : spread) cen += coarse.points[F[i]] * 0.25;
          double fan_cost = 0, greedy_cost = 0;
          for (int i = 0; i + 1 < m; i += 2) fan_cost += cost({cen, P(i), P(i + 1), P(i + 2)});
          if (m % 2 == 1) fan_cost += cost({cen, P(m - 1), P(0)});
          for (const auto& part : greedy(poly, false)) {
            std::vector<Vec3> q;
            for (int i : part) q.push_back(coarse.points[F[i]]);
            greedy_cost += cost(q);
          }
          if (fan_cost < greedy_cost) {
            // quads (centre, 2i, 2i+1, 2i+2), a triangle closing an odd count
            const int c = int(steiner.size());
            steiner.push_back(cen);
            steiner_corners.push_back(spread);
            steiner_face.push_back(f);
            for (int i = 0; i < m; i += 2) valence[F[poly[i]]]++;  // the spokes (to corner m - 1 too when m is odd)
            for (int i = 0; i + 1 < m; i += 2) add_part({-1, poly[i], poly[i + 1], poly[(i + 2) % m]}, c);
            if (m % 2 == 1) add_part({-1, poly[m - 1], poly[0]}, c);
            return;
          }
        }
      }
      for (const auto& part : greedy(poly, true)) add_part(part, -1);
    };
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    try {
      split(all);
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string(e.what()) + " (coarse face " + std::to_string(f) + ", region " +
                         std::to_string(f < int(coarse.face_region.size()) ? coarse.face_region[f] : -1) +
                         "); refine the partition there");
    }
  }

  // One Catmull-Clark step.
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
  desc.numVertices = ncv + int(steiner.size());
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
  const Far::TopologyLevel& l1 = refiner->GetLevel(1);

  std::vector<OsdPoint> src(ncv + steiner.size()), dst(l1.GetNumVertices());
  for (int v = 0; v < ncv; ++v) src[v] = {coarse.points[v][0], coarse.points[v][1], coarse.points[v][2]};
  for (std::size_t i = 0; i < steiner.size(); ++i) src[ncv + i] = {steiner[i][0], steiner[i][1], steiner[i][2]};
  Far::PrimvarRefinerReal<double>(*refiner).Interpolate(1, src, dst);
  out.points.resize(dst.size());
  for (std::size_t v = 0; v < dst.size(); ++v) out.points[v] = Vec3(dst[v].x, dst[v].y, dst[v].z);

  // Where each new vertex sits on M_B.
  out.vertex_location.resize(dst.size());
  // a fan centre sits at the mean of its four spread corners
  auto add_centre = [&](QuadVertexLocation& L, int c, double w) {
    for (int i : steiner_corners[c]) L.add(i, 0.25 * w);
  };
  for (int v = 0; v < l0.GetNumVertices(); ++v) {
    auto& L = out.vertex_location[l0.GetVertexChildVertex(v)];
    if (v >= ncv) {
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = steiner_face[v - ncv];
      add_centre(L, v - ncv, 1.0);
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
    if (ev[0] >= ncv || ev[1] >= ncv) {  // a fan spoke: halfway from the centre to a corner
      const int c = std::max(ev[0], ev[1]) - ncv;
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = steiner_face[c];
      const auto& F = coarse.faces[L.id];
      add_centre(L, c, 0.5);
      L.add(int(std::find(F.begin(), F.end(), std::min(ev[0], ev[1])) - F.begin()), 0.5);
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
    const auto& c = out.split_face_corners[q];
    L.kind = QuadVertexLocation::Kind::Face;
    L.id = out.split_face_coarse[q];
    for (int i : c) {
      if (i < 0) add_centre(L, split_face_centre[q], 1.0 / double(c.size()));
      else L.add(i, 1.0 / double(c.size()));
    }
  }

  // Quads in parent order, their coarse face and shape number.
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
  return out;
}

NodeSpec make_quadrangulate_spec() {
  const QuadrangulateParams d;
  NodeSpec s;
  s.type = "quadrangulate";
  s.version = 2;  // 2: fan split of many-sided faces
  s.doc = "split of M_B into quads (greedy by lowest shape number, or a fan around a centre vertex for many-sided faces "
          "where that makes shorter edges), then one Catmull-Clark step -> all-quad M_H0";
  s.inputs = {{"coarse", "PolyMesh", "M_B from extract"}};
  s.outputs = {{"quads", "QuadMesh", "M_H0 with shape numbers, valences, coarse face per quad, vertex locations on M_B"}};
  s.params = {ParamSpec::boolean("creases", d.creases,
                                 "sharp (constraint) coarse edges become infinitely sharp Catmull-Clark creases"),
              ParamSpec::integer("max_valence", d.max_valence, 3, 1000,
                                 "a cut that would raise an M_H0 corner above this valence is taken only when no other cut is left"),
              ParamSpec::integer("fan_sides", d.fan_sides, 0, 1000,
                                 "coarse faces with at least this many corners become a fan of quads around a centre vertex when "
                                 "that gives shorter edges than the greedy split (0 = never)")};
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    QuadrangulateParams p;
    p.creases = ps.get_bool("creases");
    p.max_valence = int(ps.get_int("max_valence"));
    p.fan_sides = int(ps.get_int("fan_sides"));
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
