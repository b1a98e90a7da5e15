// End-to-end through the `patina` binary: broken input files and broken graphs end the run with
// exit code 2 and a message naming the file (for graphs: file:line:col); a broken graph stops
// before anything runs (no cache entry, no output folder).
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(CliBadInput, BrokenMeshFilesExitTwoNamingTheFile) {
  auto tmp = temp_dir("cli_bad_mesh");
  const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
                           "property float y\nproperty float z\nelement face 12\nproperty list uchar int vertex_indices\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"noend.ply", head},                                          // the header never ends
      {"cutheader.ply", head.substr(0, 50)},                        // cut inside the header
      {"shortbody.ply", head + "end_header\n" + std::string(40, '\0')},  // binary body shorter than declared
      {"hugecount.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"shortbody.stl", std::string(80, ' ') + std::string("\x0c\x00\x00\x00", 4) + std::string(100, '\0')},
  };
  for (const auto& [name, bytes] : files) {
    std::ofstream(tmp / name, std::ios::binary) << bytes;
    auto r = run_patina("run " + q(source_dir() / "graphs/shape.yaml") + " --input mesh=" + q(tmp / name) +
                        " --cache-dir " + q(tmp / "cache") + " --out " + q(tmp / "out") + " -q");
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("node 'load' (load-mesh) failed"), std::string::npos) << r.err;
  }
  fs::remove_all(tmp);
}

struct BadGraph {
  std::string name, text, expected;  // expected: the start of the message after the file name
  std::vector<std::string> args;     // extra command-line arguments
};

TEST(CliBadInput, BrokenGraphsExitTwoBeforeAnythingRuns) {
  auto tmp = temp_dir("cli_bad_graph");
  std::ofstream(tmp / "mesh.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string load = "inputs: {mesh: mesh.obj}\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n";
  const std::vector<BadGraph> cases = {
      {"type.yaml", load + "  n: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: ten}}\n", ":4:"},
      {"cycle.yaml", load + "  n: {type: smooth-normals, in: {mesh: n.mesh}}\n", ":4:"},
      {"self.yaml", load + "  f: {type: detect-features, in: {mesh: f.mesh}}\n", ":4:"},
      {"port.yaml", load + "  n: {type: smooth-normals, in: {surface: load.mesh}}\n", ":4:"},
      {"nodetype.yaml", load + "  n: {type: smooth-normal}\n", ":4:"},
      {"missing.yaml", "inputs: {mesh: nothere.obj}\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n",
       ":1:"},
      {"huge.yaml", load + "  n: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 1e999}}\n", ":4:"},
      {"nan.yaml", load + "  f: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: nan}}\n", ":4:"},
      {"utf16.yaml", std::string("\xFF\xFEi\0n\0", 6), ":1:1: the file is UTF-16"},
      {"latin1.yaml", load + "  n: {type: smooth-normals, in: {mesh: load.mesh}, doc: caf\xE9}\n", ":4:"},
      {"nul.yaml", load + std::string("  n: {type: smooth-normals\0}\n", 29), ":4:"},
      {"set.yaml", load, "", {"--set", "load.repair=maybe"}},
  };
  for (const auto& c : cases) {
    const fs::path g = tmp / c.name;
    std::ofstream(g, std::ios::binary) << c.text;
    std::string extra;
    for (const auto& a : c.args) extra += " " + q(a);
    auto r = run_patina("run " + q(g) + " --cache-dir " + q(tmp / "cache") + " --out " + q(tmp / "out") + extra);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    const std::string where = c.args.empty() ? g.string() + c.expected : "--set load.repair=maybe";
    EXPECT_NE(r.err.find(where), std::string::npos) << c.name << ": expected '" << where << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(tmp / "cache")) << c.name << ": a cache entry was written";
    EXPECT_FALSE(fs::exists(tmp / "out")) << c.name << ": an output folder was written";
  }
  // a 100 MB graph file is refused from its size
  const fs::path big = fs::temp_directory_path() / ("patina_big_graph_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(big, std::ios::binary);
    out << load;
    const std::string line = "# " + std::string(1021, 'x') + "\n";
    for (int i = 0; i < 100 * 1024; ++i) out << line;
  }
  auto r = run_patina("run " + q(big) + " --cache-dir " + q(tmp / "cache") + " --out " + q(tmp / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(big.string() + ":1:1: the graph file is 100 MB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
  fs::remove(big);
  fs::remove_all(tmp);
}

}  // namespace
