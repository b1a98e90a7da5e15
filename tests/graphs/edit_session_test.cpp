// `patina edit --script`: a scripted variational editing session (pick, ROI, three drags, undo,
// one more drag, save) and the graph it saves: `patina run` of that graph, with 1 and with 2
// threads, writes the session's surface bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/fixtures/cli.h"
#include "tests/nodes/resample_fixtures.h"

namespace patina {
namespace {

namespace fs = std::filesystem;

TEST(EditSessionCli, ScriptedSessionAndItsSavedGraphAgreeBitForBit) {
  const fs::path dir = fixtures::temp_dir("edit_session");
  {
    auto d = fixtures::cube_sphere(12, 0.08);
    ResampleParams p;
    p.levels = 3;
    write_pmr(resample(d.mesh, d.partition, d.coarse, d.quads, p).surface, (dir / "s.pmr").string());
  }
  std::ofstream(dir / "graph.yaml") << "inputs:\n  s: s.pmr\nnodes:\n  load: {type: load-multires, in: {path: inputs.s}}\n";
  std::ofstream(dir / "script.yaml") << "steps:\n"
                                        "  - pick: {level: 0, handles: [3, 4]}\n"
                                        "  - roi: {rings: 2}\n"
                                        "  - drag: {translate: [0.05, 0, 0.02], updates: 3}\n"
                                        "  - drag: {normal_offset: 0.04}\n"
                                        "  - drag: {rotate_axis: [0, 1, 0], rotate_deg: 12, scale: 1.1, updates: 4}\n"
                                        "  - undo\n"
                                        "  - drag: {translate: [0, -0.03, 0], normal_offset: 0.01, updates: 2}\n"
                                        "  - save: edited.yaml\n";
  auto r = fixtures::run_patina("edit graph.yaml --node load --script script.yaml --out session.pmr -q --cache-dir cache", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const std::string saved = fixtures::read_text(dir / "edited.yaml");
  for (const char* id : {"vedit1:", "vedit2:", "vedit3:"}) EXPECT_NE(saved.find(id), std::string::npos) << saved;
  EXPECT_EQ(saved.find("vedit4:"), std::string::npos) << "the undone drag is not saved\n" << saved;
  const std::string session = fixtures::read_text(dir / "session.pmr");
  const std::string base = fixtures::read_text(dir / "s.pmr");
  ASSERT_FALSE(session.empty());
  EXPECT_NE(session, base);
  for (const char* threads : {"1", "2"}) {
    const std::string out = std::string("out") + threads;
    auto run = fixtures::run_patina(std::string("run edited.yaml -q --no-cache --threads ") + threads + " --out " + out, dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_TRUE(fixtures::read_text(dir / out / "vedit3.pmr") == session) << "threads " << threads;
  }
}

TEST(EditSessionCli, ScriptErrorsNameTheFileAndLine) {
  const fs::path dir = fixtures::temp_dir("edit_session_bad");
  {
    auto d = fixtures::cube_sphere(8, 0.05);
    ResampleParams p;
    p.levels = 2;
    write_pmr(resample(d.mesh, d.partition, d.coarse, d.quads, p).surface, (dir / "s.pmr").string());
  }
  std::ofstream(dir / "graph.yaml") << "inputs:\n  s: s.pmr\nnodes:\n  load: {type: load-multires, in: {path: inputs.s}}\n";
  std::ofstream(dir / "early.yaml") << "steps:\n  - roi: {rings: 2}\n  - drag: {translate: [0, 0, 1]}\n";
  auto r = fixtures::run_patina("edit graph.yaml --node load --script early.yaml -q --no-cache", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("early.yaml:3:5: 'drag' before any 'pick'"), std::string::npos) << r.err;
  std::ofstream(dir / "handle.yaml") << "steps:\n  - roi: {rings: 2, fixed: [3]}\n  - pick: {handles: [3]}\n";
  r = fixtures::run_patina("edit graph.yaml --node load --script handle.yaml -q --no-cache", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("handle.yaml:3:5: edit: handle 3 of level 0 is a fixed point"), std::string::npos) << r.err;
  std::ofstream(dir / "typo.yaml") << "steps:\n  - pick: {handles: [3]}\n  - drag: {translate: [0, 0, 1], rotate: 4}\n";
  r = fixtures::run_patina("edit graph.yaml --node load --script typo.yaml -q --no-cache", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("typo.yaml:3:34: 'drag' has no key 'rotate'"), std::string::npos) << r.err;
  r = fixtures::run_patina("edit graph.yaml --node load --script typo.yaml --save x.yaml --set load.x=1 -q --no-cache", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--save with --set"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.yaml"));
}

}  // namespace
}  // namespace patina
