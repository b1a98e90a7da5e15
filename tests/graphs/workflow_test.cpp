// Collections through workflow/Snakefile under the real `snakemake` (Debian's, listed in
// scripts/packages.txt): three meshes × two graphs × a two-point sweep into one table; a second
// invocation schedules nothing; one changed `set:` reruns exactly its jobs with every upstream
// node served by Patina's cache; eight concurrent jobs with `cache gc` looping match a
// sequential run. Without snakemake these tests fail (they do not skip).
#include <sys/stat.h>

#include <atomic>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "framework/cache.h"
#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

//! The manifest: small meshes, cheap settings (2 000 Metro samples, no certified bound, small
//! atlases), so that the 12 runs take seconds.
std::string manifest_text(int metrics_samples) {
  const fs::path d = source_dir() / "data";
  return "description: three small meshes, two graphs, two sweep points each\n"
         "scans:\n"
         "  - " + (d / "bunny_small.obj").string() + "\n"
         "  - " + (d / "fandisk.obj").string() + "\n"
         "  - {path: " + (d / "spot_triangulated.obj").string() + ", name: spot}\n"
         "graphs:\n"
         "  shape:\n"
         "    graph: " + (source_dir() / "graphs/shape.yaml").string() + "\n"
         "    set: {metrics.samples: " + std::to_string(metrics_samples) + ", metrics.certified: false}\n"
         "    sweep: {surface.levels: [2, 3]}\n"
         "  paint:\n"
         "    graph: " + (source_dir() / "graphs/paint.yaml").string() + "\n"
         "    set: {atlas.width: 128, atlas.height: 128}\n"
         "    sweep: {atlas.padding: [2, 4]}\n"
         "cache: cache\n"
         "out: out\n";
}

void write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
}

//! `snakemake` on the shipped Snakefile in `work` (its .snakemake folder lives there).
CliResult snakemake(const fs::path& work, const fs::path& manifest, const std::string& extra,
                    const std::string& config = "") {
  fs::create_directories(work);
  CliResult r;
  const std::string cmd = "cd " + q(work) + " && snakemake -s " + q(source_dir() / "workflow/Snakefile") +
                          " --config manifest=" + q(manifest) + " patina=" + q(PATINA_BINARY) + " " + config + " " + extra + " 2>&1";
  r.out = run_shell(cmd, &r.exit_code);
  return r;
}

//! Jobs of the rule `patina` a dry run schedules (Snakemake's "Job stats" table), 0 when it
//! says nothing is to be done.
int scheduled_runs(const std::string& dry_run_output) {
  if (dry_run_output.find("Nothing to be done") != std::string::npos) return 0;
  std::smatch m;
  if (std::regex_search(dry_run_output, m, std::regex(R"((^|\n)patina\s+(\d+))"))) return std::stoi(m[2]);
  return -1;
}

std::map<std::string, std::int64_t> job_mtimes(const fs::path& runs) {
  std::map<std::string, std::int64_t> t;
  for (const auto& e : fs::recursive_directory_iterator(runs))
    if (e.path().filename() == "job.json") {
      struct stat st {};
      ::stat(e.path().c_str(), &st);
      t[fs::relative(e.path().parent_path(), runs).generic_string()] =
          std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    }
  return t;
}

std::size_t obj_faces(const fs::path& obj) {
  std::ifstream in(obj);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += line.rfind("f ", 0) == 0;
  return n;
}

//! The table without its timing columns (and the link, which names the folder).
json results_of(const json& table) {
  json rows = json::array();
  for (auto row : table["rows"]) {
    for (const auto& c : table["timing_columns"]) row.erase(c.get<std::string>());
    row.erase("report");
    rows.push_back(row);
  }
  return rows;
}

TEST(Workflow, SnakemakeIsInstalled) {
  int code = -1;
  const std::string v = run_shell("snakemake --version 2>&1", &code);
  ASSERT_EQ(code, 0) << "snakemake is missing (Debian package `snakemake`, scripts/packages.txt): " << v;
}

TEST(Workflow, ThreeScansTwoGraphsTwoPointsRunIntoOneTableAndRerunOnlyWhatChanged) {
  const fs::path tmp = temp_dir("workflow");
  const fs::path manifest = tmp / "collection.yaml";
  write(manifest, manifest_text(2000));
  auto r = snakemake(tmp / "work", manifest, "--cores 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;

  const json table = read_json(tmp / "out/collection.json");
  ASSERT_EQ(table["rows"].size(), 12u) << table.dump(1);
  EXPECT_TRUE(fs::is_regular_file(tmp / "out/collection.csv"));
  EXPECT_TRUE(fs::is_regular_file(tmp / "out/collection.html"));
  std::set<std::string> ids;
  for (const auto& row : table["rows"]) {
    const std::string id = row["run"];
    ids.insert(id);
    EXPECT_EQ(row["status"], "ok") << id << ": " << row.value("error", "");
    EXPECT_TRUE(fs::is_regular_file(tmp / "out" / row["report"].get<std::string>())) << id;
    if (row["graph"] == "shape.yaml") {
      // Table-1 columns from the metrics node: #F is the scan's face count
      const std::string scan = id.substr(0, id.find('/'));
      const fs::path obj = source_dir() / "data" / (scan == "spot" ? "spot_triangulated.obj" : scan + ".obj");
      EXPECT_EQ(row["#F"].get<std::size_t>(), obj_faces(obj)) << id;
      EXPECT_GT(row["#CF"].get<int>(), 0) << id;
      EXPECT_GT(row["HD sampled (% diag)"].get<double>(), 0) << id;
      EXPECT_TRUE(row.contains("surface.levels")) << "the swept parameter is a column: " << row.dump();
    } else {
      EXPECT_FALSE(row.contains("#F")) << "paint measures no Table-1 column: " << row.dump();
      EXPECT_TRUE(row.contains("atlas.padding")) << row.dump();
    }
  }
  EXPECT_EQ(ids.size(), 12u);
  EXPECT_TRUE(ids.count("bunny_small/shape/surface.levels=3"));
  EXPECT_TRUE(ids.count("spot/paint/atlas.padding=4"));

  // nothing changed: nothing scheduled, and a real invocation rewrites no job
  const auto before = job_mtimes(tmp / "out/runs");
  ASSERT_EQ(before.size(), 12u);
  r = snakemake(tmp / "work", manifest, "--cores 2 -n");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(scheduled_runs(r.out), 0) << r.out;
  r = snakemake(tmp / "work", manifest, "--cores 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(job_mtimes(tmp / "out/runs"), before);

  // one changed `set:` (the shape graph's metrics.samples): its six jobs, and only they
  write(manifest, manifest_text(3000));
  r = snakemake(tmp / "work", manifest, "--cores 2 -n --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(scheduled_runs(r.out), 6) << r.out;
  r = snakemake(tmp / "work", manifest, "--cores 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto after = job_mtimes(tmp / "out/runs");
  int rerun = 0;
  for (const auto& [id, t] : after) {
    const bool shape = id.find("/shape/") != std::string::npos;
    EXPECT_EQ(t != before.at(id), shape) << id;
    rerun += t != before.at(id);
    if (!shape) continue;
    // Patina's cache serves every node upstream of the changed one
    const json rep = read_json(tmp / "out/runs" / id / "report.json");
    for (const auto& n : rep["nodes"]) {
      const std::string node = n["id"];
      EXPECT_EQ(n["cache"], node == "metrics" ? "miss" : "hit") << id << " node " << node;
      if (node == "metrics") {
        EXPECT_EQ(n["params"]["samples"], 3000) << id;
      }
    }
  }
  EXPECT_EQ(rerun, 6);
  const json table2 = read_json(tmp / "out/collection.json");
  EXPECT_EQ(table2["rows"].size(), 12u);
  r = snakemake(tmp / "work", manifest, "--cores 2 -n");
  EXPECT_EQ(scheduled_runs(r.out), 0) << r.out;
}

TEST(Workflow, AFailedScanIsARedRowAndRunsAgainNextTime) {
  const fs::path tmp = temp_dir("workflow");
  write(tmp / "broken.obj", "v 0 0 0\nf 1 2 3\n");
  const fs::path manifest = tmp / "collection.yaml";
  write(manifest, "scans: [broken.obj, " + (source_dir() / "data/bunny_small.obj").string() +
                      "]\n"
                      "graphs:\n"
                      "  shape: {graph: " + (source_dir() / "graphs/shape.yaml").string() +
                      ", set: {metrics.samples: 1000, metrics.certified: false, surface.levels: 2}}\n");
  auto r = snakemake(tmp / "work", manifest, "--cores 2");
  ASSERT_EQ(r.exit_code, 0) << "a failed scan does not stop the collection:\n" << r.out;
  const json table = read_json(tmp / "work/out/collection/collection.json");
  ASSERT_EQ(table["rows"].size(), 2u);
  EXPECT_EQ(table["rows"][0]["run"], "broken/shape");
  EXPECT_EQ(table["rows"][0]["status"], "failed");
  EXPECT_NE(table["rows"][0].value("error", "").find("refers to vertex"), std::string::npos) << table.dump(1);
  EXPECT_EQ(table["rows"][1]["status"], "ok");
  const std::string html = read_text(tmp / "work/out/collection/collection.html");
  EXPECT_NE(html.find("<tr class=\"failed\">"), std::string::npos);
  EXPECT_NE(html.find("refers to vertex"), std::string::npos);
  // the failed run (only it) is scheduled again
  r = snakemake(tmp / "work", manifest, "--cores 2 -n --quiet");
  EXPECT_EQ(scheduled_runs(r.out), 1) << r.out;
}

TEST(Workflow, EightConcurrentJobsWithGcLoopingMatchASequentialRun) {
  const fs::path tmp = temp_dir("workflow");
  write(tmp / "collection.yaml", manifest_text(2000));
  // sequential reference: one job at a time, its own cache
  auto r = snakemake(tmp / "seq", tmp / "collection.yaml", "--cores 1",
                     "out=" + q(tmp / "seq/out") + " cache=" + q(tmp / "seq/cache"));
  ASSERT_EQ(r.exit_code, 0) << r.out;

  const fs::path cache = tmp / "shared-cache";
  std::atomic<bool> done{false};
  std::atomic<int> gc_runs{0}, gc_failures{0};
  std::string gc_error;
  std::thread gc([&] {
    while (!done) {
      int code = -1;
      std::string out = run_shell(std::string("'") + PATINA_BINARY + "' cache gc --max-size 0 --grace 0 --cache-dir " +
                                      q(cache) + " 2>&1",
                                  &code);
      ++gc_runs;
      if (code != 0) ++gc_failures, gc_error = out;
    }
  });
  r = snakemake(tmp / "par", tmp / "collection.yaml", "--cores 8", "out=" + q(tmp / "par/out") + " cache=" + q(cache));
  done = true;
  gc.join();
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_GE(gc_runs.load(), 2) << "gc ran alongside the jobs";
  EXPECT_EQ(gc_failures.load(), 0) << gc_error;
  EXPECT_NE(r.out.find("Provided cores: 8"), std::string::npos) << r.out;

  const json seq = read_json(tmp / "seq/out/collection.json"), par = read_json(tmp / "par/out/collection.json");
  ASSERT_EQ(par["rows"].size(), 12u);
  for (const auto& row : par["rows"]) EXPECT_EQ(row["status"], "ok") << row.dump();
  EXPECT_EQ(results_of(par), results_of(seq));
  for (const auto& row : seq["rows"]) {
    const std::string id = row["run"];
    auto a = declared_outputs(tmp / "seq/out/runs" / id), b = declared_outputs(tmp / "par/out/runs" / id);
    a.erase("patina.log"), b.erase("patina.log");  // they name the folder
    EXPECT_FALSE(a.empty()) << id;
    EXPECT_EQ(a, b) << id;
  }
  expect_cache_entries_verify(cache);
  int code = -1;
  const std::string verify = run_shell(std::string("'") + PATINA_BINARY + "' cache verify --cache-dir " + q(cache) + " 2>&1", &code);
  EXPECT_EQ(code, 0) << verify;
  EXPECT_NE(verify.find(" 0 damaged"), std::string::npos) << verify;
}

}  // namespace
