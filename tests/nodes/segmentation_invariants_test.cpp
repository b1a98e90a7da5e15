// Segmentation invariants on the real meshes: the whole segmentation (smoothed normals -> [features]
// -> P_N -> samples -> P_S -> cleanup) with test-side checks at every stage.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
using namespace patina::fixtures;

namespace {

struct Case {
  const char* file;
  bool features;
};

void expect_partition(const TriMesh& m, const Partition& p, const Constraints* c, const char* what) {
  auto l = check_labels(m, p);
  EXPECT_TRUE(l.empty()) << what << ": " << l.front();
  auto k = check_connected(m, p, c);
  EXPECT_TRUE(k.empty()) << what << ": " << k.front();
  auto x = check_no_constraint_crossing(m, p, c);
  EXPECT_TRUE(x.empty()) << what << ": " << x.size() << " crossings, first " << x.front();
}

class Segmentation : public ::testing::TestWithParam<Case> {};

TEST_P(Segmentation, InvariantsHold) {
  const Case cs = GetParam();
  TriMesh m = load_with_openmesh(data_path(cs.file));
  const FaceField n = smoothed_normals_for_test(m);
  Constraints features;
  const Constraints* c = nullptr;
  if (cs.features) {
    features = detect_features(m, nullptr);
    c = &features;
  }
  const Partition pn = normal_cvt(m, n, c);
  expect_partition(m, pn, c, "P_N");
  const Generators g = sample_regions(m, pn, c);
  const Partition ps = spatial_cvt(m, g, pn, c);
  expect_partition(m, ps, c, "P_S");
  const CleanupParams cp;
  const CleanupResult r = cleanup(m, ps, c, cp);
  const Partition& q = r.partition;
  expect_partition(m, q, c, "cleaned");
  const RegionRules rr = rules_of(cp);
  const auto f1 = check_R1(m, q, rr), f2 = check_R2(m, q), f3 = check_R3(m, q, c, rr);
  std::set<int> test_side;
  for (const auto* v : {&f1, &f2, &f3})
    for (const auto& s : *v) test_side.insert(std::stoi(s.substr(7)));
  for (int i : test_side)
    EXPECT_FALSE(r.status[i].ok()) << cs.file << ": region " << i << " fails a test-side check but cleanup passed it";
  // after cleanup every region passes R1, R2 and R3, by cleanup's account and by the
  // test-side checkers
  EXPECT_EQ(r.failing, 0) << cs.file << ": " << r.report().data["failures"].dump();
  EXPECT_TRUE(f1.empty()) << cs.file << ": " << f1.size() << " R1 failures, first: " << f1.front();
  EXPECT_TRUE(f2.empty()) << cs.file << ": " << f2.size() << " R2 failures, first: " << f2.front();
  EXPECT_TRUE(f3.empty()) << cs.file << ": " << f3.size() << " R3 failures, first: " << f3.front();
  // hundreds of coarse faces, not thousands (the report's Table 1: bunny 155)
  EXPECT_LE(q.num_regions, 3 * ps.num_regions) << cs.file;
  // the splits and the merge-back give the same partition with 1 and 2 threads
  CleanupParams one = cp, two = cp;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(cleanup(m, ps, c, one).partition.labels, q.labels) << cs.file;
  EXPECT_EQ(cleanup(m, ps, c, two).partition.labels, q.labels) << cs.file;
}

INSTANTIATE_TEST_SUITE_P(RealMeshes, Segmentation,
                         // and as graphs/shape.yaml runs them: with detect-features (45 degrees,
                         // mesh boundaries as constraints)
                         ::testing::Values(Case{"bunny_closed.obj", false}, Case{"bun_zipper.ply", false},
                                           Case{"fandisk.obj", true}, Case{"demosthenes_lowres.obj", false},
                                           Case{"spot_triangulated.obj", false}, Case{"bunny_closed.obj", true},
                                           Case{"bun_zipper.ply", true}, Case{"demosthenes_lowres.obj", true},
                                           Case{"spot_triangulated.obj", true}),
                         [](const auto& info) {
                           std::string s = info.param.file;
                           s = s.substr(0, s.find('.'));
                           return info.param.features && s != "fandisk" ? s + "_features" : s;
                         });

TEST(Segmentation, BunnyCountsAndFandiskThreads) {
  TriMesh m = load_with_openmesh(data_path("bunny_closed.obj"));
  const Partition pn = normal_cvt(m, smoothed_normals_for_test(m), nullptr);
  EXPECT_GE(pn.num_regions, 10);   // "tens of regions"
  EXPECT_LT(pn.num_regions, 100);
  const Partition ps = spatial_cvt(m, sample_regions(m, pn, nullptr), pn, nullptr);
  EXPECT_GE(ps.num_regions, 60);   // report, Table 1: 155 coarse faces
  EXPECT_LE(ps.num_regions, 400);

  TriMesh f = load_with_openmesh(data_path("fandisk.obj"));
  const FaceField fn = smoothed_normals_for_test(f);
  const Constraints c = detect_features(f, nullptr);
  auto run = [&](int threads) {
    NormalCvtParams a;
    a.threads = threads;
    SampleRegionsParams b;
    b.threads = threads;
    SpatialCvtParams s;
    s.threads = threads;
    CleanupParams k;
    k.threads = threads;
    const Partition pn = normal_cvt(f, fn, &c, a);
    const Partition ps = spatial_cvt(f, sample_regions(f, pn, &c, b), pn, &c, s);
    return cleanup(f, ps, &c, k).partition.labels;
  };
  EXPECT_EQ(run(1), run(2));
}

}  // namespace

// --- through the framework: cache keys and an end-to-end run --------------------------------
#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "nodes/register.h"

namespace {

std::string seg_graph(const std::string& pn_params, const std::string& sr_params, const std::string& cl_params) {
  return "inputs:\n  mesh: " + data_path("bunny_small.obj") +
         "\nnodes:\n"
         "  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
         "  normals: {type: smooth-normals, in: {mesh: load.mesh}}\n"
         "  features: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: 80}}\n"
         "  pn: {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals, constraints: features.constraints}, params: {" +
         pn_params +
         "}}\n"
         "  seeds: {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition}, params: {" + sr_params +
         "}}\n"
         "  ps: {type: spatial-cvt, in: {mesh: load.mesh, generators: seeds.generators, partition: pn.partition}}\n"
         "  clean: {type: cleanup, in: {mesh: load.mesh, partition: ps.partition}, params: {" + cl_params +
         "}}\n";
}

}  // namespace

TEST(SegmentationGraph, CacheKeys) {
  Registry reg;
  register_all(reg);
  Cache cache(::testing::TempDir() + "/seg-cache-keys");
  auto keys = [&](const std::string& a, const std::string& b, const std::string& c) {
    return Executor(reg, cache).keys(load_graph_text(seg_graph(a, b, c), "seg.yaml", ::testing::TempDir(), reg));
  };
  const auto k0 = keys("", "", "");
  const auto k1 = keys("max_iterations: 20", "", "");
  EXPECT_NE(k0.at("pn"), k1.at("pn"));
  EXPECT_NE(k0.at("clean"), k1.at("clean"));  // downstream follows
  EXPECT_EQ(k0.at("pn"), keys("threads: 1", "", "").at("pn"));
  EXPECT_EQ(k0.at("pn"), keys("max_iterations: 50", "", "").at("pn"));  // the default spelled out
  const auto k2 = keys("", "seed: 9", "");
  EXPECT_EQ(k0.at("pn"), k2.at("pn"));
  EXPECT_NE(k0.at("seeds"), k2.at("seeds"));
  EXPECT_EQ(k0.at("seeds"), keys("", "threads: 2", "").at("seeds"));
  EXPECT_NE(k0.at("clean"), keys("", "", "plane_tol_rel: 0.1").at("clean"));
  EXPECT_EQ(k0.at("clean"), keys("", "", "threads: 1").at("clean"));
}

TEST(SegmentationGraph, RunsEndToEndWithOneAndTwoThreads) {
  Registry reg;
  register_all(reg);
  Cache cache(::testing::TempDir() + "/seg-cache-run");
  auto run = [&](int threads) {
    Graph g = load_graph_text(seg_graph("", "", ""), "seg.yaml", ::testing::TempDir(), reg);
    ExecOptions o;
    o.threads = threads;
    o.progress = o.summary = false;
    RunReport r = Executor(reg, cache).run(g, o);
    EXPECT_TRUE(r.ok());
    return r;
  };
  RunReport a = run(1);
  const auto& part = value_as<Partition>(*a.values.at("clean").at("partition"));
  const auto& report = value_as<Metrics>(*a.values.at("clean").at("report"));
  EXPECT_EQ(report.data["regions"].get<int>(), part.num_regions);
  EXPECT_EQ(report.data["table"].size(), std::size_t(part.num_regions));
  cache.clear();
  RunReport b = run(2);
  EXPECT_EQ(part.labels, value_as<Partition>(*b.values.at("clean").at("partition")).labels);
}
