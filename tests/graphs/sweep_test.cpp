// A real sweep through the `patina` binary: 3 cleanup tolerances x 2 meshes = 6 rows, with
// the nodes upstream of cleanup computed once per mesh and reused by the other variants.
#include <fstream>
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

TEST(Sweep, ThreeTolerancesTimesTwoMeshesOnTheShapePath) {
  const fs::path tmp = temp_dir("sweep_real");
  const fs::path graph = tmp / "sweep.yaml";
  std::ofstream(graph) << "inputs:\n  mesh: " << (source_dir() / "data/bunny_small.obj").string() << R"(
nodes:
  load:     {type: load-mesh, in: {path: inputs.mesh}}
  normals:  {type: smooth-normals, in: {mesh: load.mesh}}
  features: {type: detect-features, in: {mesh: load.mesh}}
  pn:       {type: normal-cvt, in: {mesh: load.mesh, normals: normals.normals, constraints: features.constraints}}
  samples:  {type: sample-regions, in: {mesh: load.mesh, partition: pn.partition, constraints: features.constraints}}
  ps:       {type: spatial-cvt, in: {mesh: load.mesh, generators: samples.generators, partition: pn.partition, constraints: features.constraints}}
  clean:    {type: cleanup, in: {mesh: load.mesh, partition: ps.partition, constraints: features.constraints}}
  coarse:   {type: extract, in: {mesh: load.mesh, partition: clean.partition, constraints: features.constraints}}
  quads:    {type: quadrangulate, in: {coarse: coarse.coarse}}
  metrics:  {type: metrics, in: {mesh: load.mesh, quads: quads.quads, coarse: coarse.coarse}}
sweep:
  inputs:
    mesh: [)" << (source_dir() / "data/bunny_small.obj").string()
                       << ", " << (source_dir() / "data/fandisk.obj").string() << R"(]
  params:
    clean.plane_tol_rel: [0.05, 0.08, 0.12]
  table:
    - [model, inputs.mesh]
    - [tol, clean.plane_tol_rel]
    - ["#F", metrics.metrics.input_faces]
    - ["#CF", metrics.metrics.coarse_faces]
)";
  auto r = run_patina("run '" + graph.string() + "' --cache-dir '" + (tmp / "cache").string() + "' --out '" +
                      (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // one row per variant, the varied values as columns, the metrics beside them
  const auto j = read_json(tmp / "out/sweep.json");
  ASSERT_EQ(j["rows"].size(), 6u);
  std::map<std::string, int> per_mesh;
  std::map<std::string, std::set<long long>> faces;
  for (const auto& row : j["rows"]) {
    EXPECT_TRUE(row["ok"].get<bool>()) << row.dump();
    per_mesh[row["inputs.mesh"].get<std::string>()]++;
    faces[row["inputs.mesh"].get<std::string>()].insert(row["metrics.metrics.input_faces"].get<long long>());
    EXPECT_TRUE(row["metrics.metrics.coarse_faces"].is_number()) << row.dump();
  }
  EXPECT_EQ(per_mesh, (std::map<std::string, int>{{"bunny_small.obj", 3}, {"fandisk.obj", 3}}));
  EXPECT_EQ(faces["bunny_small.obj"], (std::set<long long>{3674}));
  EXPECT_EQ(faces["fandisk.obj"].size(), 1u);
  for (int v = 1; v <= 6; ++v) {
    char name[8];
    std::snprintf(name, sizeof name, "v%02d", v);
    EXPECT_TRUE(fs::exists(tmp / "out" / name / "report.json")) << name;
  }

  // the run summary (stderr): node, computed, reused
  std::map<std::string, std::pair<int, int>> counts;
  std::istringstream lines(r.err);
  std::string line;
  bool in_table = false;
  while (std::getline(lines, line)) {
    if (line.find("computed") != std::string::npos && line.find("reused") != std::string::npos) {
      in_table = true;
      continue;
    }
    if (!in_table) continue;
    std::istringstream ls(line);
    std::string id;
    int miss = -1, hit = -1;
    if (ls >> id >> miss >> hit) counts[id] = {miss, hit};
  }
  for (const char* up : {"load", "normals", "features", "pn", "samples", "ps"})
    EXPECT_EQ(counts[up], std::make_pair(2, 4)) << up << " should be computed once per mesh\n" << r.err;
  for (const char* down : {"clean", "coarse", "quads", "metrics"})
    EXPECT_EQ(counts[down], std::make_pair(6, 0)) << down << "\n" << r.err;

  // the summary table: a header, a rule and six rows; printed and written
  const std::string table = read_text(tmp / "out/table.md");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 8) << table;
  EXPECT_NE(table.find("| model | tol | #F | #CF |"), std::string::npos) << table;
  EXPECT_NE(r.out.find("| fandisk.obj | 0.12 |"), std::string::npos) << r.out;

  // a second run reuses everything
  r = run_patina("run '" + graph.string() + "' --cache-dir '" + (tmp / "cache").string() + "' --out '" +
                 (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("clean                     0        6"), std::string::npos) << r.err;
  // and gives the same table from hits (Metrics decoded alone keep their NODE.PORT names)
  EXPECT_EQ(read_text(tmp / "out/table.md"), table);
}

}  // namespace
