// Renders of the bunny in every view, for looking at (not a check): set PATINA_VIEWER_GALLERY=DIR.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "tests/viewer/test_meshes.h"
#include "viewer/viewer.h"

namespace patina {
namespace {

std::shared_ptr<TriMesh> bunny() {
  auto tm = std::make_shared<TriMesh>();
  std::string path = std::string(PATINA_SOURCE_DIR) + "/data/bunny_small.obj";
  if (!OpenMesh::IO::read_mesh(tm->mesh, path)) return nullptr;
  tm->mesh.update_face_normals();
  tm->source_name = "bunny_small.obj";
  return tm;
}

Vec3 centroid(const OMesh& m, OMesh::FaceHandle f) {
  Vec3 c(0, 0, 0);
  for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;
  return c;
}

// regions: Voronoi cells of k farthest-point face centroids
std::shared_ptr<Partition> voronoi(const OMesh& m, int k, std::vector<int>* seeds) {
  std::vector<Vec3> c;
  for (auto f : m.faces()) c.push_back(centroid(m, f));
  std::vector<double> d(c.size(), 1e300);
  int s = 0;
  for (int i = 0; i < k; ++i) {
    seeds->push_back(s);
    for (std::size_t f = 0; f < c.size(); ++f) d[f] = std::min(d[f], (c[f] - c[s]).sqrnorm());
    s = static_cast<int>(std::max_element(d.begin(), d.end()) - d.begin());
  }
  auto p = std::make_shared<Partition>();
  p->num_regions = k;
  p->regions.resize(k);
  for (std::size_t f = 0; f < c.size(); ++f) {
    int best = 0;
    for (int i = 1; i < k; ++i) {
      if ((c[f] - c[(*seeds)[i]]).sqrnorm() < (c[f] - c[(*seeds)[best]]).sqrnorm()) best = i;
    }
    p->labels.push_back(best);
    auto& r = p->regions[best];
    r.faces++;
    r.normal += m.normal(OMesh::FaceHandle(int(f)));
    r.center += c[f];
  }
  for (auto& r : p->regions) {
    if (r.faces) r.center /= r.faces;
    if (r.normal.norm() > 0) r.normal.normalize();
  }
  return p;
}

// a cube's faces split n x n and pushed onto a sphere: quads of varying shape, valence-3 corners
std::shared_ptr<QuadMesh> cube_sphere(int n) {
  auto q = std::make_shared<QuadMesh>();
  std::map<std::array<long, 3>, int> index;
  auto vid = [&](Vec3 p) {
    std::array<long, 3> key{std::lround(p[0] * 1000), std::lround(p[1] * 1000), std::lround(p[2] * 1000)};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    int id = static_cast<int>(q->points.size());
    index[key] = id;
    q->points.push_back(p);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Vec3 nrm(0, 0, 0), u(0, 0, 0), v(0, 0, 0);
      nrm[axis] = sign;
      u[(axis + 1) % 3] = 1;
      v[(axis + 2) % 3] = 1;
      if (sign < 0) std::swap(u, v);
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          auto at = [&](int a, int b) { return nrm + u * (2.0 * a / n - 1) + v * (2.0 * b / n - 1); };
          q->faces.push_back({vid(at(i, j)), vid(at(i + 1, j)), vid(at(i + 1, j + 1)), vid(at(i, j + 1))});
          q->face_coarse.push_back(axis * 2 + (sign > 0));
        }
      }
    }
  }
  for (auto& p : q->points) p = p.normalized() * (1.0 + 0.3 * p[1] * p[1]);
  q->valences.assign(q->points.size(), 0);
  for (const auto& f : q->faces) {
    for (int v : f) q->valences[v]++;
  }
  return q;
}

TEST(Gallery, Bunny) {
  const char* dir = std::getenv("PATINA_VIEWER_GALLERY");
  if (!dir) GTEST_SKIP() << "set PATINA_VIEWER_GALLERY=DIR to write the gallery";
  auto mesh = bunny();
  ASSERT_TRUE(mesh);
  std::vector<int> seeds;
  auto part = voronoi(mesh->mesh, 40, &seeds);
  auto gens = std::make_shared<Generators>();
  for (int s : seeds) gens->seeds.push_back({s, part->labels[s], centroid(mesh->mesh, OMesh::FaceHandle(s))});
  auto field = std::make_shared<FaceField>();
  for (auto f : mesh->mesh.faces()) field->values.push_back(mesh->mesh.normal(f));
  auto cons = std::make_shared<Constraints>();
  for (auto e : mesh->mesh.edges()) {
    if (mesh->mesh.is_boundary(e)) continue;
    auto h = mesh->mesh.halfedge_handle(e, 0);
    double cosang = OpenMesh::dot(mesh->mesh.normal(mesh->mesh.face_handle(h)),
                                  mesh->mesh.normal(mesh->mesh.opposite_face_handle(h)));
    if (cosang < std::cos(50 * M_PI / 180)) {
      int a = mesh->mesh.from_vertex_handle(h).idx(), b = mesh->mesh.to_vertex_handle(h).idx();
      cons->edges.push_back({std::min(a, b), std::max(a, b), Constraints::Tag::Feature});
    }
  }
  auto after = std::make_shared<TriMesh>(*mesh);
  Vec3 ear = mesh->mesh.point(OMesh::VertexHandle(0));
  for (auto v : after->mesh.vertices()) {
    if (after->mesh.point(v)[1] > ear[1]) ear = after->mesh.point(v);
  }
  for (auto v : after->mesh.vertices()) {
    auto p = after->mesh.point(v);
    double w = std::exp(-(p - ear).sqrnorm() / (2 * 0.02 * 0.02));
    after->mesh.set_point(v, p + Vec3(0.03, 0, 0) * w);
  }
  after->mesh.update_face_normals();
  auto grid = test::grid_mesh(24, 3.0);
  auto gpart = test::block_partition(24, 6);

  std::vector<ViewItem> items = {
      {mesh, nullptr, nullptr, nullptr, "load.mesh"},
      {field, mesh, nullptr, nullptr, "normals.normals"},
      {part, mesh, nullptr, nullptr, "ps.partition"},
      {gens, mesh, part, nullptr, "sample.generators"},
      {cons, mesh, nullptr, nullptr, "features.constraints"},
      {after, nullptr, nullptr, mesh, "edit.after"},
      {cube_sphere(6), nullptr, nullptr, nullptr, "quadrangulate.quads"},
      {test::block_polymesh(*grid, 24, 6), grid, gpart, nullptr, "extract.coarse"},
      {test::multires(4), nullptr, nullptr, nullptr, "resample.surface"},
  };
  ViewOptions o;
  o.interactive = false;
  o.view = "front";
  auto paths = render_all(items, dir, o);
  EXPECT_EQ(paths.size(), items.size());
  o.color_mode = "displacement";
  screenshot(items[5], o, std::string(dir) + "/edit.after-displacement.png");
  o.color_mode = "valence";
  screenshot(items[6], o, std::string(dir) + "/quads-valence.png");
  o.color_mode = "faces";
  screenshot(items[7], o, std::string(dir) + "/coarse-faces.png");
  o.color_mode = "normals";
  o.view = "iso";
  screenshot(items[0], o, std::string(dir) + "/mesh-normals-iso.png");
}

}  // namespace
}  // namespace patina
