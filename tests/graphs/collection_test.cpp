// `patina workflow` (collection manifests: expansion and file:line:col errors), `patina collect`
// (one table from run folders) and `patina cache verify`, without a workflow engine.
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "framework/cache.h"
#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string graph(const std::string& name) { return (source_dir() / "graphs" / name).string(); }
std::string mesh(const std::string& name) { return (source_dir() / "data" / name).string(); }

//! `patina workflow FILE --json` on a manifest written into a fresh folder.
CliResult workflow(const fs::path& dir, const std::string& text) {
  write(dir / "collection.yaml", text);
  return run_patina("workflow " + q(dir / "collection.yaml") + " --json", dir);
}

TEST(CollectionManifest, ExpandsScansGraphsAndSweepPointsWithOverridesInOrder) {
  const fs::path tmp = temp_dir("collection");
  fs::create_directories(tmp / "scans");
  for (const char* f : {"a.obj", "b.obj"}) fs::copy_file(mesh("bunny_small.obj"), tmp / "scans" / f);
  auto r = workflow(tmp, "scans:\n"
                         "  - scans/*.obj\n"
                         "  - {path: " + mesh("fandisk.obj") + ", name: fan, set: {metrics.samples: 7}, resources: {mem_mb: 999}}\n"
                         "graphs:\n"
                         "  shape: {graph: " + graph("shape.yaml") + ", set: {metrics.samples: 5, surface.levels: 2}}\n"
                         "  paint: {graph: " + graph("paint.yaml") + ", sweep: {atlas.width: [64, 128]}}\n"
                         "set: {load.repair: false}\n"
                         "resources: {threads: 2}\n"
                         "cache: shared\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json w = json::parse(r.out);
  EXPECT_EQ(w["cache"], (tmp / "shared").string());
  EXPECT_EQ(w["out"], (tmp / "out/collection").string()) << "default: out/<manifest name> in the current folder";
  std::vector<std::string> ids;
  for (const auto& j : w["jobs"]) ids.push_back(j["id"]);
  const std::vector<std::string> expected = {"a/shape", "a/paint/atlas.width=64", "a/paint/atlas.width=128",
                                             "b/shape", "b/paint/atlas.width=64", "b/paint/atlas.width=128",
                                             "fan/shape", "fan/paint/atlas.width=64", "fan/paint/atlas.width=128"};
  EXPECT_EQ(ids, expected);
  for (const auto& j : w["jobs"]) {
    const std::string id = j["id"];
    EXPECT_EQ(j["dir"], (tmp / "out/collection/runs" / id).string());
    EXPECT_EQ(j["threads"], 2) << id;
    const json& args = j["args"];
    EXPECT_EQ(args[0], "run");
    std::set<std::string> sets;
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--set") sets.insert(args[i + 1].get<std::string>());
    EXPECT_TRUE(sets.count("load.repair=false")) << id;
    if (id == "fan/shape") {
      EXPECT_TRUE(sets.count("metrics.samples=7")) << "the scan's set wins over the graph's";
      EXPECT_FALSE(sets.count("metrics.samples=5"));
      EXPECT_EQ(j["mem_mb"], 999);
      EXPECT_EQ(j["inputs"]["mesh"], mesh("fandisk.obj"));
    }
    if (id == "a/shape") {
      EXPECT_TRUE(sets.count("metrics.samples=5"));
      EXPECT_EQ(j["inputs"]["mesh"], (tmp / "scans/a.obj").string());
      EXPECT_EQ(j["inputs"]["graph"], graph("shape.yaml"));
      EXPECT_GE(j["mem_mb"].get<int>(), 512) << "memory from the scan's size";
    }
    if (id == "b/paint/atlas.width=128") {
      EXPECT_TRUE(sets.count("atlas.width=128"));
    }
  }
}

TEST(CollectionManifest, AGraphWhoseDefaultInputIsMissingRunsOnTheScans) {
  const fs::path tmp = temp_dir("collection");
  fs::copy_file(graph("shape.yaml"), tmp / "shape.yaml");  // its default ../data/bunny_closed.obj is not there
  auto r = workflow(tmp, "scans: [" + mesh("fandisk.obj") + "]\ngraphs: {shape: shape.yaml}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json w = json::parse(r.out);
  ASSERT_EQ(w["jobs"].size(), 1u);
  EXPECT_EQ(w["jobs"][0]["inputs"]["mesh"], mesh("fandisk.obj"));
}

struct BadManifest {
  std::string name, text, where, says;
};

TEST(CollectionManifest, BadManifestsSayWhereWhatAndTheLikelyFix) {
  const fs::path tmp = temp_dir("collection");
  const std::string shape = graph("shape.yaml"), bunny = mesh("bunny_small.obj");
  const std::vector<BadManifest> cases = {
      {"unknown key", "scan: [" + bunny + "]\ngraphs: {shape: " + shape + "}\n", ":1:1:", "unknown key 'scan'"},
      {"missing scan", "scans:\n  - nothere.obj\ngraphs: {shape: " + shape + "}\n", ":2:5:", "no such file"},
      {"glob matches nothing", "scans: ['*.nothing']\ngraphs: {shape: " + shape + "}\n", ":1:9:", "matches no file"},
      {"bad parameter value",
       "scans: [" + bunny + "]\ngraphs:\n  shape: {graph: " + shape + ", set: {surface.levels: many}}\n", ":3:",
       "surface.levels=many"},
      {"no such node", "scans: [" + bunny + "]\ngraphs: {shape: " + shape + "}\nset: {surfac.levels: 2}\n", ":3:7:",
       "has a node 'surfac'"},
      {"no such node in the graph", "scans: [" + bunny + "]\ngraphs: {shape: {graph: " + shape + ", set: {surfac.levels: 2}}}\n",
       ":2:", "no node 'surfac'"},
      {"not NODE.PARAM", "scans: [" + bunny + "]\ngraphs: {shape: " + shape + "}\nset: {levels: 2}\n", ":3:7:",
       "is not NODE.PARAM"},
      {"two scans one name", "scans: [" + bunny + ", " + bunny + "]\ngraphs: {shape: " + shape + "}\n", ":1:",
       "two scans are named 'bunny_small'"},
      {"graph with its own sweep", "scans: [" + bunny + "]\ngraphs: {t1: " + graph("table1.yaml") + "}\n", ":2:10:",
       "own `sweep:`"},
      {"no such graph input", "scans: [" + bunny + "]\ngraphs: {shape: {graph: " + shape + ", input: scan}}\n", ":2:10:",
       "no input 'scan'"},
      {"sweep value twice", "scans: [" + bunny + "]\ngraphs: {shape: " + shape + "}\nsweep: {surface.levels: [2, 2]}\n",
       ":3:29:", "listed twice"},
      {"empty sweep", "scans: [" + bunny + "]\ngraphs: {shape: " + shape + "}\nsweep: {surface.levels: []}\n", ":3:25:",
       "non-empty list"},
      {"bad threads", "scans: [" + bunny + "]\ngraphs: {shape: " + shape + "}\nresources: {threads: 0}\n", ":3:22:",
       "whole number from 1"},
      {"YAML syntax", "scans: [" + bunny + "\ngraphs: {shape: " + shape + "}\n", ":", "YAML syntax error"},
      {"not a mapping", "- a\n- b\n", ":1:1:", "`scans:` and `graphs:`"},
      {"no graphs", "scans: [" + bunny + "]\n", ":1:1:", "no `graphs:`"},
  };
  for (const auto& c : cases) {
    auto r = workflow(tmp, c.text);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err << r.out;
    EXPECT_NE(r.err.find("collection.yaml" + c.where), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.find("internal"), std::string::npos) << c.name << ": " << r.err;
  }
}

TEST(Collect, RunFoldersMakeOneTableWithVariedParametersAndFailedRowsInRed) {
  const fs::path tmp = temp_dir("collection");
  const std::string common = " --cache-dir " + q(tmp / "cache") + " -q --set metrics.samples=1000 --set metrics.certified=false";
  const std::string fandisk = " --input mesh=" + q(mesh("fandisk.obj"));
  for (int levels : {2, 3}) {
    auto r = run_patina("run " + q(graph("shape.yaml")) + common + fandisk + " --set surface.levels=" + std::to_string(levels) +
                        " --out " + q(tmp / "runs" / ("levels" + std::to_string(levels))));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  write(tmp / "broken.obj", "v 0 0 0\nf 1 2 3\n");
  auto r = run_patina("run " + q(graph("shape.yaml")) + common + " --set surface.levels=2 --input mesh=" +
                      q(tmp / "broken.obj") + " --out " + q(tmp / "runs/broken"));
  ASSERT_NE(r.exit_code, 0);
  r = run_patina("collect " + q(tmp / "runs") + " --out " + q(tmp / "table"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 runs, 1 failed"), std::string::npos) << r.out;

  const json t = read_json(tmp / "table/collection.json");
  ASSERT_EQ(t["rows"].size(), 3u);
  EXPECT_EQ(t["rows"][0]["run"], "broken");
  EXPECT_EQ(t["rows"][0]["status"], "failed");
  EXPECT_NE(t["rows"][0]["error"].get<std::string>().find("load: "), std::string::npos) << t["rows"][0].dump();
  const auto& cols = t["columns"];
  auto has_col = [&](const std::string& c) { return std::find(cols.begin(), cols.end(), c) != cols.end(); };
  EXPECT_TRUE(has_col("surface.levels")) << "the parameter that differs is a column: " << cols.dump();
  EXPECT_FALSE(has_col("metrics.samples")) << "a parameter every run shares is not";
  EXPECT_TRUE(has_col("HD sampled (% diag)"));
  for (int i : {1, 2}) {
    const auto& row = t["rows"][i];
    EXPECT_EQ(row["status"], "ok");
    EXPECT_EQ(row["surface.levels"], i + 1);
    EXPECT_EQ(row["#F"], 12946) << "fandisk's faces";
    EXPECT_EQ(row["report"], "../runs/levels" + std::to_string(i + 1) + "/report.html");
  }
  // the finer level is closer to the scan
  EXPECT_LT(t["rows"][2]["HD sampled (% diag)"].get<double>(), t["rows"][1]["HD sampled (% diag)"].get<double>());
  const std::string csv = read_text(tmp / "table/collection.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  EXPECT_EQ(csv.rfind("run,status,graph,inputs,surface.levels,#F,", 0), 0u) << csv;
  const std::string html = read_text(tmp / "table/collection.html");
  EXPECT_NE(html.find("<tr class=\"failed\">"), std::string::npos);
  EXPECT_NE(html.find("href=\"../runs/levels3/report.html\""), std::string::npos);

  r = run_patina("collect " + q(tmp / "table") + " --out " + q(tmp / "t2"));
  EXPECT_EQ(r.exit_code, 2) << "a folder without runs: " << r.err;
  EXPECT_NE(r.err.find("no run folder"), std::string::npos) << r.err;
}

TEST(CacheVerify, FindsAndRemovesADamagedEntry) {
  const fs::path tmp = temp_dir("collection");
  auto r = run_patina("run " + q(graph("paint.yaml")) + " --input mesh=" + q(mesh("bunny_small.obj")) +
                      " --set atlas.width=256 --set atlas.height=256 -q --cache-dir " + q(tmp / "cache") + " --out " +
                      q(tmp / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_patina("cache verify --cache-dir " + q(tmp / "cache"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // 6 node entries and one export entry per declared output (paint.yaml declares 3)
  EXPECT_NE(r.out.find("9 entries verified, 0 damaged"), std::string::npos) << r.out;
  const auto entries = patina::Cache(tmp / "cache").list();
  ASSERT_EQ(entries.size(), 9u);
  std::string bytes = read_text(entries[0].file);
  bytes[bytes.size() / 2] ^= 0x5a;  // one flipped byte in the middle
  std::ofstream(entries[0].file, std::ios::binary | std::ios::trunc) << bytes;
  r = run_patina("cache verify --cache-dir " + q(tmp / "cache"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("8 entries verified, 1 damaged"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find(entries[0].file.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(entries[0].file));
}

}  // namespace
