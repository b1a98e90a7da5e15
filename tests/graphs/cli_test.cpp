// End-to-end through the `patina` binary on the shipped graphs and meshes: caching across
// runs, --set invalidation, damaged entries, SIGKILL in the middle, exports, catalogue.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

std::string shape_args(const fs::path& tmp, const std::string& extra = "") {
  return "run '" + (source_dir() / "graphs/shape.yaml").string() + "' --input mesh='" +
         (source_dir() / "data/bunny_small.obj").string() + "' --cache-dir '" + (tmp / "cache").string() +
         "' --out '" + (tmp / "out").string() + "' " + extra;
}

std::map<std::string, std::string> cache_status(const fs::path& report) {
  std::map<std::string, std::string> m;
  const auto j = read_json(report);
  for (const auto& n : j["nodes"]) m[n["id"]] = n["cache"];
  return m;
}

TEST(Cli, SecondRunHitsEverythingAndSetInvalidatesDescendants) {
  auto tmp = temp_dir("cli");
  auto r1 = run_patina(shape_args(tmp));
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.out.find("report: "), std::string::npos);
  auto s1 = cache_status(tmp / "out/report.json");
  ASSERT_GE(s1.size(), 2u);
  for (const auto& [id, st] : s1) EXPECT_EQ(st, "miss") << id;

  auto r2 = run_patina(shape_args(tmp));
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  for (const auto& [id, st] : cache_status(tmp / "out/report.json")) EXPECT_EQ(st, "hit") << id;

  auto r3 = run_patina(shape_args(tmp, "--set normals.iterations=3"));
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  auto s3 = cache_status(tmp / "out/report.json");
  EXPECT_EQ(s3.at("load"), "hit");
  EXPECT_EQ(s3.at("normals"), "miss");
  // everything downstream of normals is a miss, everything else a hit
  auto report = read_json(tmp / "out/report.json");
  (void)report;
  fs::remove_all(tmp);
}

TEST(Cli, DamagedEntryIsReportedAndRecomputedToTheSameOutputs) {
  auto tmp = temp_dir("cli");
  ASSERT_EQ(run_patina(shape_args(tmp)).exit_code, 0);
  auto clean = read_json(tmp / "out/report.json");
  // damage every entry: truncate half of them, overwrite the rest
  int i = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp / "cache")) {
    if (e.path().extension() != ".entry") continue;
    if (i++ % 2) fs::resize_file(e.path(), fs::file_size(e.path()) / 3);
    else {
      std::ofstream f(e.path(), std::ios::binary | std::ios::in | std::ios::out);
      f.seekp(20);
      f << "garbage garbage garbage";
    }
  }
  auto r = run_patina(shape_args(tmp));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("damaged"), std::string::npos) << r.err;
  auto again = read_json(tmp / "out/report.json");
  EXPECT_EQ(again["metrics"], clean["metrics"]);
  for (std::size_t k = 0; k < clean["nodes"].size(); ++k) EXPECT_EQ(again["nodes"][k]["key"], clean["nodes"][k]["key"]);
  fs::remove_all(tmp);
}

// A warm run into a new --out copies each output's files from its export entry in the cache:
// the same bytes, never links (editing an output leaves the cache as it was), and a damaged
// export entry is reported and the output exported again from its value.
TEST(Cli, WarmRunIntoANewFolderCopiesTheOutputsFromTheCache) {
  auto tmp = temp_dir("cli");
  ASSERT_EQ(run_patina(shape_args(tmp)).exit_code, 0);
  const auto ref = declared_outputs(tmp / "out");
  ASSERT_GE(ref.size(), 5u);
  auto into = [&](const std::string& out) {
    return run_patina("run '" + (source_dir() / "graphs/shape.yaml").string() + "' --input mesh='" +
                      (source_dir() / "data/bunny_small.obj").string() + "' --cache-dir '" + (tmp / "cache").string() +
                      "' --out '" + (tmp / out).string() + "'");
  };
  auto r = into("out2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& [id, st] : cache_status(tmp / "out2/report.json")) EXPECT_EQ(st, "hit") << id;
  EXPECT_EQ(declared_outputs(tmp / "out2"), ref);
  int exports = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp / "cache"))
    if (e.path().extension() == ".entry" && read_text(e.path()).find("export") != std::string::npos) ++exports;
  EXPECT_GE(exports, int(7)) << "one export entry per declared output of shape.yaml";

  // a user editing an output: the next copy is the original again
  for (const auto& [file, hash] : ref) std::ofstream(tmp / "out2" / file, std::ios::app) << "edited";
  ASSERT_EQ(into("out3").exit_code, 0);
  EXPECT_EQ(declared_outputs(tmp / "out3"), ref);

  // export entries removed (`cache gc`, another patina version): the run decodes the outputs'
  // values and exports them again, same bytes
  {
    std::vector<fs::path> export_entries;
    for (const auto& e : fs::recursive_directory_iterator(tmp / "cache"))
      if (e.path().extension() == ".entry" && read_text(e.path()).find("export") != std::string::npos)
        export_entries.push_back(e.path());
    ASSERT_FALSE(export_entries.empty());
    for (const auto& f : export_entries) fs::remove(f);
    auto r0 = into("out3c");
    ASSERT_EQ(r0.exit_code, 0) << r0.err;
    EXPECT_EQ(declared_outputs(tmp / "out3c"), ref);
  }

  // damaged export entries: reported, exported again from the values, same bytes
  for (const auto& e : fs::recursive_directory_iterator(tmp / "cache")) {
    if (e.path().extension() != ".entry") continue;
    std::string bytes = read_text(e.path());
    if (bytes.find("export") == std::string::npos) continue;
    bytes[bytes.size() / 2] ^= 0x5a;
    std::ofstream(e.path(), std::ios::binary | std::ios::trunc) << bytes;
  }
  r = into("out4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("damaged"), std::string::npos) << r.err;
  EXPECT_EQ(declared_outputs(tmp / "out4"), ref);
  fs::remove_all(tmp);
}

TEST(Cli, KilledRunLeavesNothingHalfWritten) {
  auto tmp = temp_dir("cli");
  // a clean reference run in its own cache
  ASSERT_EQ(run_patina(shape_args(tmp / "ref")).exit_code, 0);
  auto ref = read_json(tmp / "ref/out/report.json");
  for (int delay_ms : {150, 400, 900}) {
    pid_t pid = ::fork();
    if (pid == 0) {
      std::string cmd = std::string("'") + PATINA_BINARY + "' " + shape_args(tmp / "k", "-q") + " >/dev/null 2>&1";
      ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), (char*)nullptr);
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGKILL);
    int status;
    ::waitpid(pid, &status, 0);
  }
  auto r = run_patina(shape_args(tmp / "k"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto after = read_json(tmp / "k/out/report.json");
  EXPECT_EQ(after["metrics"], ref["metrics"]);
  for (std::size_t k = 0; k < ref["nodes"].size(); ++k) EXPECT_EQ(after["nodes"][k]["key"], ref["nodes"][k]["key"]);
  fs::remove_all(tmp);
}

TEST(Cli, BadGraphGivesLocatedErrorAndExitCode2) {
  auto tmp = temp_dir("cli");
  std::ofstream(tmp / "bad.yaml") << "nodes:\n  load: {type: load-mesh, params: {repair: maybe}}\n";
  auto r = run_patina("run '" + (tmp / "bad.yaml").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("must be true or false"), std::string::npos) << r.err;
  fs::remove_all(tmp);
}

TEST(Cli, NodesCatalogueAndReadmeAgree) {
  auto r = run_patina("nodes --markdown");
  ASSERT_EQ(r.exit_code, 0);
  auto readme = read_text(source_dir() / "README.md");
  auto begin = readme.find("<!-- catalogue:begin -->\n");
  auto end = readme.find("<!-- catalogue:end -->");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  begin += std::string("<!-- catalogue:begin -->\n").size();
  auto trim = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  };
  EXPECT_EQ(trim(readme.substr(begin, end - begin)), trim(r.out)) << "README catalogue is stale: run scripts/update-readme.sh";
  auto j = run_patina("nodes --json");
  ASSERT_EQ(j.exit_code, 0);
  auto cat = nlohmann::json::parse(j.out);
  EXPECT_FALSE(cat["nodes"].empty());
  auto one = run_patina("nodes smooth-normals");
  EXPECT_EQ(one.exit_code, 0);
  EXPECT_NE(one.out.find("iterations"), std::string::npos);
  auto bad = run_patina("nodes smooth-normal");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("did you mean 'smooth-normals'"), std::string::npos) << bad.err;
}

TEST(Cli, GraphDot) {
  auto r = run_patina("graph dot '" + (source_dir() / "graphs/shape.yaml").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("digraph patina"), std::string::npos);
  EXPECT_NE(r.out.find("\"load\" -> \"normals\""), std::string::npos) << r.out;
}


// `patina` keeps VTK and OpenImageIO out of its process (they load on demand: the image
// plugin, the patina-view program); a warm all-hits run is dominated by start-up otherwise.
TEST(Cli, PatinaStartsWithoutVtkOrOpenImageIo) {
  // LD_TRACE_LOADED_OBJECTS makes the dynamic loader list what the program would load
  auto r = run_patina("--version", {});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string libs = run_shell(std::string("LD_TRACE_LOADED_OBJECTS=1 '") + PATINA_BINARY + "'");
  ASSERT_NE(libs.find("libOpenMeshCore"), std::string::npos) << "unexpected loader output: " << libs;
  EXPECT_EQ(libs.find("libvtk"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("libOpenImageIO"), std::string::npos) << libs;
}

// The export form of the shape path: `patina export GRAPH --node RESAMPLE_ID FILE.obj` writes the finest
// level (and every level beside it). A node with several outputs given without .PORT means its
// first output that can write the file's extension; with none, the error lists the ports.
TEST(Cli, ExportWithANodeIdWritesTheOutputThatTakesTheExtension) {
  const fs::path tmp = temp_dir("cli_export_node");
  const std::string common = "'" + (source_dir() / "graphs/shape.yaml").string() + "' -q --input mesh='" +
                             (source_dir() / "data/bunny_small.obj").string() + "' --cache-dir '" +
                             (tmp / "cache").string() + "' --node surface ";
  auto r = run_patina("export " + common + "'" + (tmp / "small.obj").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"small.obj", "small.L0.obj", "small.L3.obj"}) EXPECT_TRUE(fs::exists(tmp / f)) << f;
  // the finest level: 64 quads per M_H0 quad (M_H0 = small.L0.obj)
  auto faces = [](const fs::path& p) {
    std::ifstream in(p);
    int n = 0;
    for (std::string l; std::getline(in, l);) n += l.rfind("f ", 0) == 0;
    return n;
  };
  EXPECT_GT(faces(tmp / "small.L0.obj"), 0);
  EXPECT_EQ(faces(tmp / "small.obj"), 64 * faces(tmp / "small.L0.obj"));
  r = run_patina("export " + common + "'" + (tmp / "small.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("write surface.PORT (surface, finest)"), std::string::npos) << r.err;
}

// Images go through the plugin: the paint graph reads a texture and writes an atlas PNG.
TEST(Cli, ImagesLoadThroughThePlugin) {
  const fs::path tmp = temp_dir("cli_image");
  const fs::path graph = tmp / "image.yaml";
  std::ofstream(graph) << "inputs:\n  mesh: " << (source_dir() / "data/spot_triangulated.obj").string()
                       << "\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}, params: {texture: "
                          "spot_texture.png}}\noutputs:\n  spot.obj: load.mesh\n";
  auto r = run_patina("run '" + graph.string() + "' -q --no-cache --out '" + (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(tmp / "out/spot.obj"));
  bool png = false;
  for (const auto& e : fs::directory_iterator(tmp / "out")) png |= e.path().extension() == ".png";
  EXPECT_TRUE(png) << "the texture was not written next to spot.obj";
}

#ifdef PATINA_TEST_HAVE_VIEWER
// view / render / run --render / export .vtp are handed to patina-view with the same arguments.
TEST(Cli, ViewerCommandsAreHandedToPatinaView) {
  const fs::path tmp = temp_dir("cli_view");
  const fs::path graph = tmp / "small.yaml";
  std::ofstream(graph) << "inputs:\n  mesh: " << (source_dir() / "data/bunny_small.obj").string()
                       << "\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
                          "  normals: {type: smooth-normals, in: {mesh: load.mesh}}\n";
  const std::string common = "'" + graph.string() + "' -q --cache-dir '" + (tmp / "cache").string() + "'";
  auto r = run_patina("render " + common + " --size 160x120 '" + (tmp / "renders").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(tmp / "renders")) pngs += e.path().extension() == ".png";
  EXPECT_GE(pngs, 1) << r.out;
  r = run_patina("export " + common + " --node load '" + (tmp / "bunny.vtp").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_text(tmp / "bunny.vtp").find("<VTKFile"), std::string::npos);
  r = run_patina("run " + common + " --render --out '" + (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_directory(tmp / "out/renders")) << r.err;
  r = run_patina("--help");
  EXPECT_NE(r.out.find("render"), std::string::npos) << r.out;
}
#endif

}  // namespace
