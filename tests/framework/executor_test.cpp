// Executor and cache: hits and misses, invalidation by parameters, non-invalidating
// parameters, failures, damaged entries, concurrent runs sharing one cache, sweeps, reports.
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "framework/errors.h"
#include "framework/executor.h"
#include "framework/report.h"
#include "framework/sweep.h"
#include "tests/fixtures/toy_nodes.h"

using namespace patina;
namespace fs = std::filesystem;

namespace {

const char* kChain = R"(
nodes:
  a: {type: const, params: {value: 3}}
  b: {type: scale, in: {in: a.out}, params: {factor: 2}}
  c: {type: scale, in: {in: b.out}, params: {factor: 10}}
  side: {type: const, params: {value: 7}}
  m: {type: measure, in: {in: c.out}}
)";

class Exec : public ::testing::Test {
 protected:
  void SetUp() override {
    fixtures::register_toy(reg);
    fixtures::reset_runs();
    dir = fs::temp_directory_path() / ("patina_exec_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  Graph load(const std::string& text, GraphOverrides ov = {}) { return load_graph_text(text, "g.yaml", dir, reg, ov); }
  RunReport run(const Graph& g, const Cache& c, ExecOptions o = {}) {
    o.progress = false;
    o.summary = false;
    return Executor(reg, c).run(g, o);
  }
  double number(const RunReport& r, const std::string& id, const std::string& port = "out") {
    return value_as<fixtures::Number>(*r.values.at(id).at(port)).value;
  }
  Registry reg;
  fs::path dir;
};

TEST_F(Exec, SecondRunIsAllHits) {
  Cache cache(dir / "cache");
  Graph g = load(kChain);
  auto r1 = run(g, cache);
  for (const auto& n : r1.nodes) EXPECT_EQ(n.status, NodeStatus::Miss) << n.id;
  EXPECT_DOUBLE_EQ(number(r1, "c"), 60.0);
  auto r2 = run(g, cache);
  for (const auto& n : r2.nodes) EXPECT_EQ(n.status, NodeStatus::Hit) << n.id;
  EXPECT_EQ(fixtures::runs("scale"), 2);  // only the first run computed
  // Metrics are always loaded for the report, and equal the computed ones.
  EXPECT_EQ(value_as<Metrics>(*r2.values.at("m").at("metrics")).data["value"], 60.0);
}

TEST_F(Exec, ReportsOnlyModeDecodesJustTheMetricsOfAHit) {
  Cache cache(dir / "cache");
  Graph g = load("nodes:\n  a: {type: const}\n  m: {type: measure, in: {in: a.out}}\n  p: {type: pair, in: {in: a.out}}\n");
  run(g, cache);
  ExecOptions o;
  o.metrics_only_for_reports = true;
  auto r = run(g, cache, o);
  EXPECT_EQ(r.node("m")->status, NodeStatus::Hit);
  EXPECT_EQ(r.values.at("m").count("metrics"), 1u);
  EXPECT_EQ(r.values.count("p"), 0u);  // not needed, not decoded
  o.metrics_only_for_reports = false;
  o.targets = {"p"};
  auto t = run(g, cache, o);
  EXPECT_DOUBLE_EQ(number(t, "p", "hi"), 2.0);
}

TEST_F(Exec, SetRecomputesExactlyTheNodeAndItsDescendants) {
  Cache cache(dir / "cache");
  run(load(kChain), cache);
  auto r = run(load(kChain, {{}, {"b.factor=4"}}), cache);
  EXPECT_EQ(r.node("a")->status, NodeStatus::Hit);
  EXPECT_EQ(r.node("side")->status, NodeStatus::Hit);
  EXPECT_EQ(r.node("b")->status, NodeStatus::Miss);
  EXPECT_EQ(r.node("c")->status, NodeStatus::Miss);
  EXPECT_EQ(r.node("m")->status, NodeStatus::Miss);
  EXPECT_DOUBLE_EQ(number(r, "c"), 120.0);
}

TEST_F(Exec, NonInvalidatingParameterKeepsKeys) {
  Cache cache(dir / "cache");
  Executor ex(reg, cache);
  auto k1 = ex.keys(load(kChain));
  auto k2 = ex.keys(load(kChain, {{}, {"b.threads=3", "c.delay_ms=5"}}));
  EXPECT_EQ(k1, k2);
  auto k3 = ex.keys(load(kChain, {{}, {"b.iterations=3"}}));
  EXPECT_EQ(k1.at("a"), k3.at("a"));
  EXPECT_NE(k1.at("b"), k3.at("b"));
  EXPECT_NE(k1.at("c"), k3.at("c"));
  EXPECT_EQ(k1.at("side"), k3.at("side"));
}

TEST_F(Exec, KeysDependOnFileContentNotPath) {
  std::ofstream(dir / "x.txt") << "abc";
  fs::create_directories(dir / "moved");
  std::ofstream(dir / "moved" / "y.txt") << "abc";
  const std::string g = "inputs:\n  f: x.txt\nnodes:\n  n: {type: file-bytes, in: {file: inputs.f}}\n";
  Cache cache(dir / "cache");
  Executor ex(reg, cache);
  auto k1 = ex.keys(load(g));
  auto k2 = ex.keys(load(g, {{"f=" + (dir / "moved" / "y.txt").string()}, {}}));
  EXPECT_EQ(k1, k2);
  std::ofstream(dir / "x.txt") << "abcd";
  EXPECT_NE(ex.keys(load(g)), k1);
}

TEST_F(Exec, FailureSkipsDependentsAndNamesTheNode) {
  Cache cache(dir / "cache");
  Graph g = load("nodes:\n  a: {type: const}\n  f: {type: fail, in: {in: a.out}}\n  d: {type: scale, in: {in: f.out}}\n  ok: {type: scale, in: {in: a.out}}\n");
  ExecOptions o;
  o.throw_on_failure = false;
  auto r = run(g, cache, o);
  EXPECT_EQ(r.node("f")->status, NodeStatus::Failed);
  EXPECT_NE(r.node("f")->error.find("toy failure"), std::string::npos);
  EXPECT_EQ(r.node("d")->status, NodeStatus::Skipped);
  EXPECT_EQ(r.node("ok")->status, NodeStatus::Miss);
  EXPECT_FALSE(r.ok());
  try {
    run(g, cache);
    FAIL() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("node 'f' (fail) failed: toy failure"), std::string::npos) << e.what();
  }
  // nothing was cached for the failed node
  EXPECT_FALSE(cache.contains(Executor(reg, cache).keys(g).at("f")));
}

TEST_F(Exec, DamagedEntriesAreReportedDiscardedAndRecomputed) {
  Cache cache(dir / "cache");
  Graph g = load(kChain);
  auto clean = run(g, cache);
  auto keys = Executor(reg, cache).keys(g);
  // truncate b's entry, overwrite c's with garbage of the same size
  auto pb = cache.entry_path(keys.at("b"));
  fs::resize_file(pb, fs::file_size(pb) / 2);
  auto pc = cache.entry_path(keys.at("c"));
  auto sz = fs::file_size(pc);
  std::ofstream(pc, std::ios::binary | std::ios::trunc) << std::string(sz, 'x');
  std::string warning;
  EXPECT_FALSE(cache.load(keys.at("b"), reg, &warning));
  EXPECT_NE(warning.find("damaged"), std::string::npos) << warning;
  EXPECT_FALSE(fs::exists(pb));  // discarded
  fixtures::reset_runs();
  auto again = run(g, cache);
  EXPECT_EQ(again.node("b")->status, NodeStatus::Miss);
  EXPECT_EQ(again.node("c")->status, NodeStatus::Miss);  // garbage detected by the checksum on load
  EXPECT_DOUBLE_EQ(number(again, "c"), number(clean, "c"));
  EXPECT_EQ(value_as<Metrics>(*again.values.at("m").at("metrics")).data,
            value_as<Metrics>(*clean.values.at("m").at("metrics")).data);
}

TEST_F(Exec, ConcurrentRunsShareOneCache) {
  Cache cache(dir / "cache");
  Graph g = load(kChain, {{}, {"b.delay_ms=50"}});
  std::vector<RunReport> reports(4);
  std::vector<std::thread> ts;
  for (int i = 0; i < 4; ++i) ts.emplace_back([&, i] { reports[i] = run(g, cache); });
  for (auto& t : ts) t.join();
  for (const auto& r : reports) {
    EXPECT_TRUE(r.ok());
    EXPECT_DOUBLE_EQ(number(r, "c"), 60.0);
  }
  // no temporary files left behind
  for (const auto& e : fs::recursive_directory_iterator(dir / "cache"))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  auto r = run(g, cache);
  for (const auto& n : r.nodes) EXPECT_EQ(n.status, NodeStatus::Hit);
}

TEST_F(Exec, SameResultsWithOneAndTwoThreads) {
  Cache c1(dir / "c1"), c2(dir / "c2");
  ExecOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  auto r1 = run(load(kChain), c1, o1);
  auto r2 = run(load(kChain), c2, o2);
  for (const auto& n : r1.nodes) EXPECT_EQ(n.key, r2.node(n.id)->key);
  EXPECT_EQ(fs::file_size(c1.entry_path(r1.node("m")->key)), fs::file_size(c2.entry_path(r2.node("m")->key)));
}

TEST_F(Exec, TargetsRunOnlyWhatTheyNeed) {
  Cache cache(dir / "cache");
  ExecOptions o;
  o.targets = {"b"};
  auto r = run(load(kChain), cache, o);
  EXPECT_EQ(r.nodes.size(), 2u);  // a and b
  EXPECT_DOUBLE_EQ(number(r, "b"), 6.0);
  EXPECT_EQ(fixtures::runs("measure"), 0);
}

TEST_F(Exec, DisabledCacheAlwaysComputes) {
  Cache none{fs::path()};
  run(load(kChain), none);
  auto r = run(load(kChain), none);
  for (const auto& n : r.nodes) EXPECT_EQ(n.status, NodeStatus::Miss);
}

TEST_F(Exec, CacheListSizeGcClear) {
  Cache cache(dir / "cache");
  run(load(kChain), cache);
  auto entries = cache.list();
  EXPECT_EQ(entries.size(), 5u);
  EXPECT_GT(cache.size_bytes(), 0u);
  std::ofstream(dir / "cache" / "ab.entry.tmp.1.2") << "stale";
  fs::last_write_time(dir / "cache" / "ab.entry.tmp.1.2", fs::file_time_type::clock::now() - std::chrono::hours(2));
  EXPECT_EQ(cache.gc(1ull << 40), 1u);  // only the stale temporary
  EXPECT_EQ(cache.list().size(), 5u);
  cache.gc(0);  // everything was used just now: within the grace period
  EXPECT_EQ(cache.list().size(), 5u);
  cache.gc(0, std::chrono::seconds(0));
  EXPECT_EQ(cache.list().size(), 0u);
  run(load(kChain), cache);
  cache.clear();
  EXPECT_EQ(cache.list().size(), 0u);
}

TEST_F(Exec, GcKeepsWhatALiveLeaseHoldsAndForgetsLeasesOfDeadProcesses) {
  Cache cache(dir / "cache");
  auto g = load(kChain);
  run(g, cache);
  auto keys = Executor(reg, cache).keys(g);
  {
    CacheLease lease(cache);
    ASSERT_TRUE(lease.active());
    lease.hold(keys.at("b"));
    lease.hold(keys.at("m"));
    EXPECT_EQ(cache.leased_keys(), (std::set<std::string>{keys.at("b").hex(), keys.at("m").hex()}));
    cache.gc(0, std::chrono::seconds(0));
    EXPECT_TRUE(cache.contains(keys.at("b")));
    EXPECT_TRUE(cache.contains(keys.at("m")));
    EXPECT_FALSE(cache.contains(keys.at("a")));
    EXPECT_FALSE(cache.contains(keys.at("c")));
  }
  EXPECT_TRUE(cache.leased_keys().empty());
  cache.gc(0, std::chrono::seconds(0));
  EXPECT_TRUE(cache.list().empty());
  // A process killed with its lease: the file stays but its lock died with it.
  run(g, cache);
  pid_t pid = ::fork();
  if (pid == 0) {
    CacheLease lease(cache);
    lease.hold(keys.at("c"));
    ::_exit(lease.active() ? 0 : 1);  // no destructor: the lease file is left behind
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_FALSE(fs::is_empty(dir / "cache" / "leases"));
  EXPECT_TRUE(cache.leased_keys().empty());
  cache.gc(0, std::chrono::seconds(0));
  EXPECT_FALSE(cache.contains(keys.at("c")));
}

TEST_F(Exec, ReportJsonHasInputsNodesAndMetrics) {
  std::ofstream(dir / "x.txt") << "abc";
  Cache cache(dir / "cache");
  Graph g = load("inputs:\n  f: x.txt\nnodes:\n  n: {type: file-bytes, in: {file: inputs.f}}\n  m: {type: measure, in: {in: n.n}}\n");
  auto r = run(g, cache);
  auto j = report_json(g, r);
  EXPECT_EQ(j["inputs"][0]["name"], "f");
  EXPECT_EQ(j["inputs"][0]["hash"].get<std::string>().size(), 32u);
  EXPECT_EQ(j["nodes"][0]["cache"], "miss");
  EXPECT_EQ(j["metrics"]["m.metrics"]["value"], 3.0);
  // A hit decoded for the report alone holds only its Metrics; its entry must keep the
  // NODE.PORT name the miss gave it (a node with two outputs, one of them Metrics).
  Graph g2 = load("inputs:\n  f: x.txt\nnodes:\n  n: {type: file-bytes, in: {file: inputs.f}}\n"
                  "  p: {type: measure-pass, in: {in: n.n}}\n");
  auto miss = run(g2, cache);
  ASSERT_EQ(miss.nodes.back().status, NodeStatus::Miss);
  const auto jm = report_json(g2, miss)["metrics"];
  EXPECT_EQ(jm["p.metrics"]["value"], 3.0) << jm.dump();
  ExecOptions only;
  only.metrics_only_for_reports = true;
  auto hit = run(g2, cache, only);
  ASSERT_EQ(hit.nodes.back().status, NodeStatus::Hit);
  EXPECT_EQ(report_json(g2, hit)["metrics"], jm);
  write_reports(dir / "out", g, r);
  std::ifstream html(dir / "out" / "report.html");
  std::string text((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(text.find("<svg"), std::string::npos);  // histogram drawn
  EXPECT_NE(text.find("square"), std::string::npos);
}

TEST_F(Exec, SweepRowsAndSharedUpstreamWork) {
  std::ofstream(dir / "one.txt") << "a";
  std::ofstream(dir / "two.txt") << "bb";
  Cache cache(dir / "cache");
  Graph g = load(R"(
inputs:
  f: one.txt
nodes:
  n: {type: file-bytes, in: {file: inputs.f}}
  s: {type: scale, in: {in: n.n}}
  m: {type: measure, in: {in: s.out}}
sweep:
  inputs:
    f: [one.txt, two.txt]
  params:
    s.factor: [1, 2, 3]
)");
  ExecOptions o;
  o.progress = false;
  o.summary = false;
  auto res = run_sweep(g, reg, cache, o, dir / "sweep");
  ASSERT_EQ(res.rows.size(), 6u);
  EXPECT_EQ(res.rows[5]["s.factor"], 3.0);
  EXPECT_EQ(res.rows[5]["inputs.f"], "two.txt");
  EXPECT_EQ(res.rows[5]["m.metrics.value"], 6.0);
  EXPECT_EQ(fixtures::runs("file-bytes"), 2);  // once per input
  EXPECT_EQ(fixtures::runs("scale"), 6);
  for (const auto& [id, miss, hit] : res.node_counts)
    if (id == "n") {
      EXPECT_EQ(miss, 2);
      EXPECT_EQ(hit, 4);
    }
  EXPECT_TRUE(fs::exists(dir / "sweep" / "sweep.csv"));
  EXPECT_TRUE(fs::exists(dir / "sweep" / "v06" / "report.json"));
}

TEST(Params, ValidateAndParse) {
  auto p = ParamSpec::real("tol", 0.05, 0.0, 1.0, "tolerance");
  EXPECT_DOUBLE_EQ(p.parse_text("0.5").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(p.parse_text("1").get<double>(), 1.0);
  EXPECT_THROW(p.parse_text("2"), std::invalid_argument);
  EXPECT_THROW(p.parse_text("abc"), std::invalid_argument);
  auto b = ParamSpec::boolean("on", false, "flag");
  EXPECT_TRUE(b.parse_text("true").get<bool>());
  EXPECT_THROW(b.parse_text("1"), std::invalid_argument);
  auto j = ParamSpec::json("moves", nlohmann::json::array(), "list");
  EXPECT_EQ(j.parse_text("[1, 2]").size(), 2u);
}

}  // namespace
