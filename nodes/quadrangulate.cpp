#include "nodes/quadrangulate.h"

#include <algorithm>
#include <cmath>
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
                                            const std::function<bool(int, int)>& allowed) {
  const int n = int(corners.size());
  if (n < 3) throw InvalidInput("quadrangulate: a polygon with " + std::to_string(n) + " corners cannot be split");
  std::vector<int> rest(n);
  for (int i = 0; i < n; ++i) rest[i] = i;
  std::vector<std::vector<int>> out;
  while (rest.size() > 4) {
    const int m = int(rest.size());
    int best = -1;
    double best_s = std::numeric_limits<double>::infinity();
    for (int s = 0; s < m; ++s) {
      const int a = rest[s], b = rest[(s + 1) % m], c = rest[(s + 2) % m], d = rest[(s + 3) % m];
      if (allowed && !allowed(a, d)) continue;
      const double q = quad_shape_number(corners[a], corners[b], corners[c], corners[d]);
      if (best < 0 || q < best_s) {
        best = s;
        best_s = q;
      }
    }
    if (best < 0)
      throw InvalidInput("quadrangulate: every quad cut of a " + std::to_string(m) +
                         "-sided polygon would repeat an existing edge");
    std::vector<int> quad(4);
    for (int k = 0; k < 4; ++k) quad[k] = rest[(best + k) % m];
    out.push_back(quad);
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
  for (int f = 0; f < int(coarse.faces.size()); ++f) {
    const auto& F = coarse.faces[f];
    std::vector<Vec3> pts;
    for (int v : F) pts.push_back(coarse.points[v]);
    std::vector<std::vector<int>> parts;
    try {
      parts = split_polygon(pts, [&](int i, int j) {
        const auto k = key(F[i], F[j]);
        return !coarse_edge.count(k) && !diagonals.count(k);
      });
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string(e.what()) + " (coarse face " + std::to_string(f) + ", region " +
                         std::to_string(f < int(coarse.face_region.size()) ? coarse.face_region[f] : -1) +
                         "); refine the partition there");
    }
    for (const auto& part : parts) {
      const int np = int(part.size());
      std::vector<int> verts;
      for (int i : part) verts.push_back(F[i]);
      for (int k = 0; k < np; ++k) {
        const int i = part[k], j = part[(k + 1) % np];
        const int n = int(F.size());
        if ((i + 1) % n != j) diagonals[key(F[i], F[j])] = {f, i, j};
      }
      out.split_faces.push_back(verts);
      out.split_face_coarse.push_back(f);
      out.split_face_corners.push_back(part);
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
  desc.numVertices = ncv;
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

  std::vector<OsdPoint> src(ncv), dst(l1.GetNumVertices());
  for (int v = 0; v < ncv; ++v) src[v] = {coarse.points[v][0], coarse.points[v][1], coarse.points[v][2]};
  Far::PrimvarRefinerReal<double>(*refiner).Interpolate(1, src, dst);
  out.points.resize(dst.size());
  for (std::size_t v = 0; v < dst.size(); ++v) out.points[v] = Vec3(dst[v].x, dst[v].y, dst[v].z);

  // Where each new vertex sits on M_B.
  out.vertex_location.resize(dst.size());
  for (int v = 0; v < l0.GetNumVertices(); ++v) {
    auto& L = out.vertex_location[l0.GetVertexChildVertex(v)];
    L.kind = QuadVertexLocation::Kind::Corner;
    L.id = v;
    L.weight[0] = 1;
  }
  for (int e = 0; e < l0.GetNumEdges(); ++e) {
    const auto ev = l0.GetEdgeVertices(e);
    auto& L = out.vertex_location[l0.GetEdgeChildVertex(e)];
    const auto k = key(ev[0], ev[1]);
    if (auto it = coarse_edge.find(k); it != coarse_edge.end()) {
      L.kind = QuadVertexLocation::Kind::Edge;
      L.id = it->second;
      L.weight[0] = 0.5;
    } else {
      const Diagonal& d = diagonals.at(k);
      L.kind = QuadVertexLocation::Kind::Face;
      L.id = d.face;
      L.corner = {d.i, d.j, -1, -1};
      L.weight = {0.5, 0.5, 0, 0};
    }
  }
  for (int q = 0; q < l0.GetNumFaces(); ++q) {
    auto& L = out.vertex_location[l0.GetFaceChildVertex(q)];
    const auto& c = out.split_face_corners[q];
    L.kind = QuadVertexLocation::Kind::Face;
    L.id = out.split_face_coarse[q];
    for (std::size_t k = 0; k < c.size(); ++k) {
      L.corner[k] = c[k];
      L.weight[k] = 1.0 / double(c.size());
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
  s.version = 1;
  s.doc = "greedy quad split of M_B by lowest shape number (no Steiner points), then one Catmull-Clark step -> all-quad M_H0";
  s.inputs = {{"coarse", "PolyMesh", "M_B from extract"}};
  s.outputs = {{"quads", "QuadMesh", "M_H0 with shape numbers, valences, coarse face per quad, vertex locations on M_B"}};
  s.params = {ParamSpec::boolean("creases", d.creases,
                                 "sharp (constraint) coarse edges become infinitely sharp Catmull-Clark creases")};
  s.run = [](const NodeInputs& in, const ParamSet& ps, Context& ctx) -> NodeOutputs {
    QuadrangulateParams p;
    p.creases = ps.get_bool("creases");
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
