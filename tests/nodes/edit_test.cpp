#include "tests/nodes/resample_fixtures.h"

#include <gtest/gtest.h>

#include <set>

#include <filesystem>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/errors.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/register.h"
#include "nodes/multires/edit.h"
#include "nodes/multires/resample.h"

namespace patina {
namespace {

MultiresSurface sphere_surface(int levels) {
  auto d = fixtures::cube_sphere(12, 0.08);
  ResampleParams p;
  p.levels = levels;
  return resample(d.mesh, d.partition, d.coarse, d.quads, p).surface;
}

TEST(Edit, OneCoarseVertexChangesOnlyItsSupport) {
  const MultiresSurface s = sphere_surface(4);
  const int moved = 5;
  EditParams p;
  p.vertices = {moved};
  p.displacement = Vec3(0.05, -0.02, 0.1);
  auto r = edit_surface(s, p);
  // the Catmull-Clark support of a level-0 vertex: its 2-ring of faces
  const auto& q0 = s.levels[0].faces;
  std::set<int> ring1, ring2;
  for (int f = 0; f < int(q0.size()); ++f)
    for (int v : q0[f])
      if (v == moved) ring1.insert(int(f));
  std::set<int> ring1_verts;
  for (int f : ring1)
    for (int v : q0[f]) ring1_verts.insert(v);
  for (int f = 0; f < int(q0.size()); ++f)
    for (int v : q0[f])
      if (ring1_verts.count(v)) ring2.insert(f);
  auto h = hierarchy_of(s);
  const int last = h.num_levels() - 1;
  const auto anc = h.face_ancestors(last);
  const auto fine = h.quads(last);
  std::vector<char> inside(s.levels[last].points.size(), 0);
  for (std::size_t f = 0; f < fine.size(); ++f)
    if (ring2.count(anc[f]))
      for (int v : fine[f]) inside[v] = 1;
  int changed = 0, changed_outside = 0;
  for (std::size_t v = 0; v < inside.size(); ++v) {
    const bool c = r.surface.levels[last].points[v] != s.levels[last].points[v];
    changed += c;
    changed_outside += c && !inside[v];
  }
  EXPECT_GT(changed, 0);
  EXPECT_EQ(changed_outside, 0);
  // the detail vectors are unchanged everywhere (the edit is at level 0)
  EXPECT_EQ(r.surface.details, s.details);
  // levels above: none; level 0 changed at exactly one point
  int c0 = 0;
  for (std::size_t v = 0; v < s.levels[0].points.size(); ++v) c0 += r.surface.levels[0].points[v] != s.levels[0].points[v];
  EXPECT_EQ(c0, 1);
  // before / after meshes
  EXPECT_EQ(r.before.num_vertices(), r.after.num_vertices());
  EXPECT_EQ(r.before.num_vertices(), s.levels[last].points.size());
}

TEST(Edit, SphereFalloffIsSmoothAndZeroOutside) {
  EXPECT_DOUBLE_EQ(edit_falloff(0, 2), 1.0);
  EXPECT_DOUBLE_EQ(edit_falloff(2, 2), 0.0);
  EXPECT_DOUBLE_EQ(edit_falloff(3, 2), 0.0);
  EXPECT_NEAR(edit_falloff(1, 2), 0.421875, 1e-15);
  const MultiresSurface s = sphere_surface(3);
  EditParams p;
  p.level = 1;
  p.use_sphere = true;
  p.center = s.levels[1].points[0];
  p.radius = 0.6;
  p.normal_offset = 0.1;
  auto r = edit_surface(s, p);
  // level-1 points outside the sphere are untouched; the centre point moves by 0.1
  for (std::size_t v = 0; v < s.levels[1].points.size(); ++v) {
    const double dist = (s.levels[1].points[v] - p.center).norm();
    const double m = (r.surface.levels[1].points[v] - s.levels[1].points[v]).norm();
    if (dist >= p.radius) EXPECT_EQ(m, 0.0);
    else EXPECT_NEAR(m, 0.1 * edit_falloff(dist, p.radius), 1e-12);
  }
  // the hierarchy stays consistent: synthesis of the edited surface from level 0 reproduces it
  MultiresSurface t = r.surface;
  synthesize(hierarchy_of(t), t, 0);
  double err = 0;
  for (std::size_t v = 0; v < t.levels.back().points.size(); ++v)
    err = std::max(err, (t.levels.back().points[v] - r.surface.levels.back().points[v]).norm());
  EXPECT_LT(err, 1e-12);
  // an outward lift increases the volume
  EXPECT_GT(fixtures::volume(r.after), fixtures::volume(r.before));
}

TEST(Edit, NoEditIsIdentity) {
  const MultiresSurface s = sphere_surface(3);
  auto r = edit_surface(s, {});
  EXPECT_EQ(r.surface.levels.back().points, s.levels.back().points);
}

TEST(Edit, RejectsBadInput) {
  const MultiresSurface s = sphere_surface(2);
  EditParams p;
  p.vertices = {100000};
  try {
    edit_surface(s, p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertex id 100000"), std::string::npos) << e.what();
  }
  p = {};
  p.level = 2;
  EXPECT_THROW(edit_surface(s, p), InvalidInput);
  p = {};
  p.use_sphere = true;
  p.radius = 0;
  EXPECT_THROW(edit_surface(s, p), InvalidInput);
}

TEST(Edit, NodeCacheKey) {
  const auto dir = std::filesystem::temp_directory_path() / ("patina_edit_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_pmr(sphere_surface(2), (dir / "s.pmr").string());
  Registry reg;
  register_all(reg);
  auto graph = [&](const std::string& params) {
    return load_graph_text("inputs:\n  s: s.pmr\nnodes:\n  load: {type: load-multires, in: {path: inputs.s}}\n"
                           "  lift: {type: edit, in: {surface: load.surface}" + params + "}\n",
                           "t.yaml", dir, reg);
  };
  Cache cache("");
  Executor ex(reg, cache);
  const auto k0 = ex.keys(graph(""))["lift"];
  EXPECT_EQ(ex.keys(graph(""))["lift"], k0);
  EXPECT_NE(ex.keys(graph(", params: {normal_offset: 0.1}"))["lift"], k0);
  EXPECT_NE(ex.keys(graph(", params: {vertices: [3]}"))["lift"], k0);
  EXPECT_EQ(ex.keys(graph(", params: {threads: 1}"))["lift"], k0);
  // and it runs: the lifted surface comes out
  ExecOptions o;
  o.progress = o.summary = false;
  auto rep = ex.run(graph(", params: {vertices: [3], normal_offset: 0.1}"), o);
  ASSERT_TRUE(rep.ok());
  const auto& after = value_as<TriMesh>(*rep.values.at("lift").at("after"));
  const auto& before = value_as<TriMesh>(*rep.values.at("lift").at("before"));
  EXPECT_EQ(after.num_vertices(), before.num_vertices());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace patina
