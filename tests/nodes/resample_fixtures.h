#pragma once
// Test-only inputs for parameterize / resample / edit: a bumpy sphere built as a subdivided
// cube (6 regions, one per cube face: the clean partition a segmentation would give), its
// coarse mesh M_B (the cube: 8 corners, 12 chains) and M_H0 (one Catmull-Clark step of it),
// and a single-region open mesh with 4 corners on its boundary.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/geometry/domain.h"
#include "nodes/domain/extract.h"
#include "nodes/metrics/hausdorff.h"
#include "nodes/multires/analysis.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/multires/resample.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "nodes/geometry/types.h"
#include "tests/fixtures/meshes.h"

namespace patina::fixtures {

struct Domain {
  TriMesh mesh;
  Partition partition;
  PolyMesh coarse;
  QuadMesh quads;
};

inline ResampleResult resample_domain(const Domain& d, const ResampleParams& p = {}) {
  return resample(d.mesh, d.partition, d.coarse, d.quads, p);
}

// The shape path of graphs/shape.yaml up to M_H0 (smooth normals, normal-CVT, sample regions,
// spatial-CVT, cleanup, extract, quadrangulate, node defaults) on data/NAME, with feature
// constraints at `feature_deg` (< 0: none) in `features`; computed once per process and name.
struct ShapeDomain : Domain {
  Constraints features;
  bool has_features = false;
};
inline const ShapeDomain& shape_domain(const std::string& name, double feature_deg = -1) {
  static std::map<std::pair<std::string, double>, ShapeDomain> cache;
  auto [it, fresh] = cache.try_emplace({name, feature_deg});
  ShapeDomain& d = it->second;
  if (!fresh) return d;
  d.mesh = read_mesh(std::string(PATINA_SOURCE_DIR) + "/data/" + name);
  d.has_features = feature_deg >= 0;
  if (d.has_features) {
    DetectFeaturesParams fp;
    fp.angle_deg = feature_deg;
    d.features = detect_features(d.mesh, nullptr, fp);
  }
  const Constraints* c = d.has_features ? &d.features : nullptr;
  const FaceField n = smooth_normals(d.mesh);
  const Partition pn = normal_cvt(d.mesh, n, c);
  const Generators g = sample_regions(d.mesh, pn, c);
  const Partition ps = spatial_cvt(d.mesh, g, pn, c);
  d.partition = cleanup(d.mesh, ps, c).partition;
  d.coarse = extract_coarse_mesh(d.mesh, d.partition, c);
  d.quads = quadrangulate(d.coarse);
  return d;
}

// M_H0 = one Catmull-Clark step of M_B (what the domain helper's quadrangulate does for an
// all-quad M_B)
inline QuadMesh quads_from_coarse(const PolyMesh& c, const std::vector<std::array<int, 2>>& creases = {}) {
  CatmarkHierarchy h(int(c.points.size()), c.faces, creases, 2);
  QuadMesh q;
  q.points = h.subdivide(0, c.points);
  q.faces = h.quads(1);
  q.face_coarse = h.face_ancestors(1);
  q.creases = h.creases(1);
  return q;
}

// radius(dir) of the bumpy sphere
inline double bumpy_radius(const Vec3& d, double bump) {
  return 1.0 + bump * std::sin(3 * d[0]) * std::sin(3 * d[1] + 0.5) * std::sin(3 * d[2] + 1.0);
}

inline Domain cube_sphere(int n, double bump, bool colors = false) {
  Domain d;
  std::map<std::array<int, 3>, int> id;
  std::vector<Vec3> pts;
  std::vector<std::array<int, 3>> tris;
  auto vid = [&](std::array<int, 3> l) {
    auto [it, fresh] = id.emplace(l, int(pts.size()));
    if (fresh) {
      Vec3 p(l[0] - n / 2.0, l[1] - n / 2.0, l[2] - n / 2.0);
      p.normalize();
      pts.push_back(p * bumpy_radius(p, bump));
    }
    return it->second;
  };
  const std::array<std::array<std::array<int, 3>, 3>, 6> faces{{
      {{{n, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
      {{{0, 0, 0}, {0, 0, 1}, {0, 1, 0}}},
      {{{0, n, 0}, {0, 0, 1}, {1, 0, 0}}},
      {{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}},
      {{{0, 0, n}, {1, 0, 0}, {0, 1, 0}}},
      {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}},
  }};
  auto lat = [&](int f, int i, int j) {
    const auto& [o, du, dv] = faces[f];
    return std::array<int, 3>{o[0] + i * du[0] + j * dv[0], o[1] + i * du[1] + j * dv[1], o[2] + i * du[2] + j * dv[2]};
  };
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = vid(lat(f, i, j)), b = vid(lat(f, i + 1, j)), c = vid(lat(f, i + 1, j + 1)), e = vid(lat(f, i, j + 1));
        // alternate the diagonal so that the triangulation is not aligned with the charts
        if ((i + j) % 2 == 0) tris.push_back({a, b, c}), tris.push_back({a, c, e});
        else tris.push_back({a, b, e}), tris.push_back({b, c, e});
        d.partition.labels.push_back(f);
        d.partition.labels.push_back(f);
      }
  d.mesh = from_arrays(pts, tris);
  d.mesh.source_name = "cube_sphere";
  if (colors)
    for (const auto& p : pts) d.mesh.vertex_colors.push_back(Vec3(0.5 + 0.4 * p[0], 0.5 + 0.4 * p[1], 0.5 + 0.4 * p[2]));
  d.partition.num_regions = 6;
  d.partition.regions.resize(6);
  // M_B: the cube
  std::map<int, int> corner;  // input vertex -> coarse vertex
  auto cv = [&](std::array<int, 3> l) {
    const int v = vid(l);
    auto [it, fresh] = corner.emplace(v, int(d.coarse.points.size()));
    if (fresh) d.coarse.points.push_back(pts[v]), d.coarse.point_input_vertex.push_back(v);
    return it->second;
  };
  std::map<std::pair<int, int>, int> edge_id;
  for (int f = 0; f < 6; ++f) {
    const std::array<std::array<int, 2>, 4> ij{{{0, 0}, {n, 0}, {n, n}, {0, n}}};
    std::vector<int> loop, fe;
    for (int s = 0; s < 4; ++s) loop.push_back(cv(lat(f, ij[s][0], ij[s][1])));
    for (int s = 0; s < 4; ++s) {
      const int a = loop[s], b = loop[(s + 1) % 4];
      auto [it, fresh] = edge_id.emplace(std::make_pair(std::min(a, b), std::max(a, b)), int(d.coarse.edges.size()));
      if (fresh) {
        PolyMesh::Edge e;
        e.v0 = a, e.v1 = b;
        const auto& p0 = ij[s];
        const auto& p1 = ij[(s + 1) % 4];
        for (int t = 0; t <= n; ++t)
          e.chain.push_back(vid(lat(f, p0[0] + (p1[0] - p0[0]) / n * t, p0[1] + (p1[1] - p0[1]) / n * t)));
        d.coarse.edges.push_back(e);
      }
      fe.push_back(it->second);
    }
    d.coarse.faces.push_back(loop);
    d.coarse.face_region.push_back(f);
    d.coarse.face_edges.push_back(fe);
  }
  d.quads = quads_from_coarse(d.coarse);
  return d;
}

// an open disk-like mesh as one region with 4 corners at equal arc length on its boundary
// `fractions`: where the coarse corners sit along the boundary loop (fractions of its length,
// increasing in [0, 1)); the default is 4 evenly spaced corners
inline Domain single_region(TriMesh mesh, const std::vector<double>& fractions = {0.0, 0.25, 0.5, 0.75}) {
  Domain d;
  d.mesh = std::move(mesh);
  OMesh& m = d.mesh.mesh;
  d.partition.labels.assign(m.n_faces(), 0);
  d.partition.num_regions = 1;
  d.partition.regions.resize(1);
  // boundary loop, oriented so that the mesh is on its left
  OMesh::HalfedgeHandle start;
  for (auto h : m.halfedges())
    if (m.is_boundary(m.opposite_halfedge_handle(h)) && !m.is_boundary(h)) {
      start = h;
      break;
    }
  std::vector<int> loop;
  // walk the inner halfedges of the boundary: the next boundary halfedge's opposite
  auto bh = m.opposite_halfedge_handle(start);  // boundary halfedge (face-less)
  // boundary halfedges run clockwise seen from the mesh side; their opposites run with the mesh on the left
  std::vector<int> cw;
  auto h = bh;
  do {
    cw.push_back(m.from_vertex_handle(h).idx());
    h = m.next_halfedge_handle(h);
  } while (h != bh);
  loop.assign(cw.rbegin(), cw.rend());
  std::vector<double> s(loop.size() + 1, 0);
  for (std::size_t i = 0; i < loop.size(); ++i)
    s[i + 1] = s[i] + (d.mesh.point(loop[(i + 1) % loop.size()]) - d.mesh.point(loop[i])).norm();
  const int nc = int(fractions.size());
  std::vector<std::size_t> ci(nc);
  for (int k = 0; k < nc; ++k)
    ci[k] = std::lower_bound(s.begin(), s.end(), s.back() * fractions[k]) - s.begin();
  std::vector<int> face, face_edges;
  for (int k = 0; k < nc; ++k) {
    d.coarse.points.push_back(d.mesh.point(loop[ci[k]]));
    d.coarse.point_input_vertex.push_back(loop[ci[k]]);
    PolyMesh::Edge e;
    e.v0 = k, e.v1 = (k + 1) % nc, e.boundary = true;
    for (std::size_t i = ci[k];; ++i) {
      e.chain.push_back(loop[i % loop.size()]);
      if (i % loop.size() == ci[(k + 1) % nc] && i != ci[k]) break;
    }
    for (int v : e.chain) e.chain_points.push_back(d.mesh.point(v));
    d.coarse.edges.push_back(e);
    face.push_back(k);
    face_edges.push_back(k);
  }
  d.coarse.faces = {face};
  d.coarse.face_region = {0};
  d.coarse.face_edges = {face_edges};
  d.quads = quads_from_coarse(d.coarse);
  return d;
}

// max over the sample points (vertices, and face centroids when `centroids`, of `from`) of the
// distance to the surface of `to` (nodes/metrics/hausdorff.h's exact closest points)
inline double one_sided_distance(const TriMesh& from, const TriMesh& to, bool centroids = true) {
  std::vector<Vec3> samples;
  for (auto v : from.mesh.vertices()) samples.push_back(from.mesh.point(v));
  if (centroids)
    for (auto f : from.mesh.faces()) samples.push_back(from.mesh.calc_face_centroid(f));
  const TriangleSoup soup = soup_from_mesh(to.mesh);  // the index keeps a view of it
  const ClosestPointIndex index(soup);
  const std::vector<double> d = index.distances(samples);
  return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
}

inline double volume(const TriMesh& t) {
  double v = 0;
  for (auto f : t.mesh.faces()) {
    std::array<Vec3, 3> p;
    int j = 0;
    for (auto h : t.mesh.fv_range(f)) p[j++] = t.mesh.point(h);
    v += OpenMesh::dot(p[0], OpenMesh::cross(p[1], p[2])) / 6.0;
  }
  return v;
}

}  // namespace patina::fixtures
