// Faults through the real `patina` binary: SIGKILL at points chosen by the run's progress, a
// full disk and a read-only cache (an LD_PRELOAD shim makes writes there fail as the file
// system would), a node that runs too long, an address space too small for the input. After
// each, the cache holds only entries that verify, --out holds no partial file, and the next
// run's outputs equal a clean run's.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "framework/cache.h"
#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

struct Job {
  std::string graph, mesh;  // relative to the source folder
  std::string options;
};
const Job kShape{"graphs/shape.yaml", "data/bunny_small.obj", ""};
// a smaller atlas image: the same nodes, a quarter of the baking and writing
const Job kPaint{"graphs/paint.yaml", "data/spot/spot.obj", "--set atlas.width=512 --set atlas.height=512"};

std::string args(const Job& job, const fs::path& cache, const fs::path& out, const std::string& extra = "") {
  return "run '" + (source_dir() / job.graph).string() + "' --input mesh='" + (source_dir() / job.mesh).string() +
         "' --cache-dir '" + cache.string() + "' --out '" + out.string() + "' " + job.options + " " + extra;
}

//! No half-written output: nothing temporary is left in --out. With `after_kill`, the staging
//! folder of the killed process may remain (its files are not outputs yet: the next run into
//! the folder removes it); anything staged by a process that still runs may not.
void expect_out_clean(const fs::path& out, bool after_kill = false) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(".patina-staging-", 0) == 0) {
      const long pid = std::atol(name.c_str() + 16);
      const bool dead = pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
      EXPECT_TRUE(after_kill && dead) << "left behind: " << it->path();
      it.disable_recursion_pending();
      continue;
    }
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << "left behind: " << it->path();
  }
}

//! Starts `patina ARGS`, reads its stderr line by line and SIGKILLs it when the `point`-th
//! progress line ("[k/n] ...", or the summary's "total") has appeared. Returns how many such
//! lines there were (fewer than `point`: the run finished first).
int kill_at_progress(const std::string& patina_args, int point) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    std::string cmd = std::string("exec '") + PATINA_BINARY + "' " + patina_args + " >/dev/null";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), (char*)nullptr);
    ::_exit(127);
  }
  ::close(fds[1]);
  FILE* err = ::fdopen(fds[0], "r");
  char line[4096];
  int seen = 0;
  bool killed = false;
  while (std::fgets(line, sizeof line, err)) {
    const std::string l = line;
    if (l.rfind("[", 0) == 0 || l.rfind("total ", 0) == 0) ++seen;
    if (!killed && seen >= point) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
  }
  std::fclose(err);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return seen;
}

class Faults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ref_ = new fs::path(temp_root() / "ref");
    for (const Job* job : {&kShape, &kPaint}) {
      auto r = run_patina(args(*job, *ref_ / "cache", *ref_ / job->graph, "-q"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!::testing::UnitTest::GetInstance()->failed_test_count() && !std::getenv("PATINA_KEEP_TEST_DIRS"))
      fs::remove_all(temp_root(), ec);
    delete ref_;
  }
  static fs::path temp_root() { return fs::temp_directory_path() / ("patina_faults_" + std::to_string(::getpid())); }
  static std::map<std::string, std::string> reference(const Job& job) { return declared_outputs(*ref_ / job.graph); }
  static fs::path* ref_;
};
fs::path* Faults::ref_ = nullptr;

TEST_F(Faults, SigkillAtTwentyProgressPointsThenTheNextRunEqualsACleanRun) {
  auto tmp = temp_dir("faults");
  // Points spread over both graphs' runs: every node line and the summary, after which the
  // reports and outputs are written. Each kill starts from what the killed runs before it
  // left; every fifth point starts again from an empty cache so that misses are killed too.
  int points = 0;
  for (const Job* job : {&kShape, &kPaint}) {
    for (int round = 0; round < 2; ++round) {
      const fs::path cache = tmp / ("cache" + std::to_string(round)), out = tmp / ("out" + std::to_string(round));
      for (int k = 1 + round; k <= 14; k += 3) {
        int seen = kill_at_progress(args(*job, cache, out / job->graph), k);
        ASSERT_GE(seen, 1) << "the run printed no progress";
        ++points;
        expect_cache_entries_verify(cache, /*allow_temporaries=*/true);
        expect_out_clean(out / job->graph, /*after_kill=*/true);
      }
      std::set<std::string> present;
      for (const auto& e : patina::Cache(cache).list()) present.insert(e.key.hex());
      auto r = run_patina(args(*job, cache, out / job->graph, "-q"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_EQ(declared_outputs(out / job->graph), reference(*job)) << job->graph << " round " << round;
      // it recomputed exactly what the killed runs had not published
      const auto report = read_json(out / job->graph / "report.json");
      ASSERT_GE(report["nodes"].size(), 5u);
      for (const auto& n : report["nodes"])
        EXPECT_EQ(n["cache"] == "hit", present.count(n["key"].get<std::string>()) > 0) << n["id"];
      expect_cache_entries_verify(cache, /*allow_temporaries=*/true);
      expect_out_clean(out / job->graph);
    }
  }
  EXPECT_EQ(points, 20);
}

TEST_F(Faults, FullCacheDiskWarnsNamingThePathAndTheRunStillDeliversItsOutputs) {
  auto tmp = temp_dir("faults");
  const fs::path cache = tmp / "cache", out = tmp / "out";
  const std::string shim = std::string("LD_PRELOAD='") + PATINA_FAIL_WRITES_SHIM + "' PATINA_SHIM_ERRNO=ENOSPC " +
                           "PATINA_SHIM_PREFIX='" + cache.string() + "' ";
  int code = -1;
  std::string err = run_shell(shim + "'" + PATINA_BINARY + "' " + args(kShape, cache, out) + " 2>&1 >/dev/null", &code);
  EXPECT_EQ(code, 0) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(err.find(cache.string()), std::string::npos) << "the warning names the cache path: " << err;
  EXPECT_EQ(declared_outputs(out), reference(kShape));
  expect_cache_entries_verify(cache);
  EXPECT_TRUE(patina::Cache(cache).list().empty()) << "nothing could be stored";
  // with space again: the next run computes and stores, and its outputs are the same
  auto r = run_patina(args(kShape, cache, out, "-q"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(declared_outputs(out), reference(kShape));
  EXPECT_FALSE(patina::Cache(cache).list().empty());
  expect_cache_entries_verify(cache);
}

TEST_F(Faults, FullOutputDiskIsAnErrorNamingTheFileAndLeavesNoPartialOutput) {
  auto tmp = temp_dir("faults");
  const fs::path cache = tmp / "cache", out = tmp / "out";
  const std::string shim = std::string("LD_PRELOAD='") + PATINA_FAIL_WRITES_SHIM + "' PATINA_SHIM_ERRNO=ENOSPC " +
                           "PATINA_SHIM_PREFIX='" + out.string() + "' ";
  int code = -1;
  std::string err = run_shell(shim + "'" + PATINA_BINARY + "' " + args(kShape, cache, out, "-q") + " 2>&1 >/dev/null", &code);
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find(out.string()), std::string::npos) << "the error names the output path: " << err;
  EXPECT_NE(err.find("disk full"), std::string::npos) << err;
  // whatever is in --out is complete: no staging folder, no temporary, and no output file
  // (none could be written whole)
  expect_out_clean(out);
  EXPECT_TRUE(declared_outputs(out).empty());
  expect_cache_entries_verify(cache);
  // the next run recomputes nothing (the cache was fine) and writes every output
  auto r = run_patina(args(kShape, cache, out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = read_json(out / "report.json");
  ASSERT_GE(report["nodes"].size(), 5u);
  for (const auto& n : report["nodes"]) EXPECT_EQ(n["cache"], "hit") << n["id"];
  EXPECT_EQ(declared_outputs(out), reference(kShape));
}

TEST_F(Faults, ReadOnlyCacheServesWhatItHasAndRunsWithoutStoring) {
  auto tmp = temp_dir("faults");
  const fs::path cache = tmp / "cache", out = tmp / "out", empty = tmp / "empty";
  ASSERT_EQ(run_patina(args(kShape, cache, tmp / "first", "-q")).exit_code, 0);
  fs::create_directories(empty);
  for (const fs::path& dir : {cache, empty}) {
    const std::string shim = std::string("LD_PRELOAD='") + PATINA_FAIL_WRITES_SHIM + "' PATINA_SHIM_ERRNO=EROFS " +
                             "PATINA_SHIM_PREFIX='" + dir.string() + "' ";
    fs::remove_all(out);
    int code = -1;
    std::string err = run_shell(shim + "'" + PATINA_BINARY + "' " + args(kShape, dir, out) + " 2>&1 >/dev/null", &code);
    EXPECT_EQ(code, 0) << dir << ": " << err;
    EXPECT_EQ(declared_outputs(out), reference(kShape)) << dir;
    if (dir == cache) {
      const auto report = read_json(out / "report.json");
  ASSERT_GE(report["nodes"].size(), 5u);
  for (const auto& n : report["nodes"]) EXPECT_EQ(n["cache"], "hit") << n["id"];
    } else {
      EXPECT_NE(err.find("not writable"), std::string::npos) << err;
      EXPECT_TRUE(patina::Cache(empty).list().empty());
    }
    expect_cache_entries_verify(dir);
  }
}

TEST_F(Faults, NodeTimeoutStopsTheRunNamingTheNode) {
  auto tmp = temp_dir("faults");
  // a millisecond: reading the scan alone takes longer
  auto r = run_patina(args(kShape, tmp / "cache", tmp / "out", "--node-timeout 0.001"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("computed longer than --node-timeout 0.001 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("node '"), std::string::npos) << r.err;
  expect_cache_entries_verify(tmp / "cache", /*allow_temporaries=*/true);
  std::error_code ec;
  if (fs::exists(tmp / "out")) {
    expect_out_clean(tmp / "out");
    EXPECT_TRUE(declared_outputs(tmp / "out").empty());
  }
  // the same command without the limit finishes from what the stopped run cached
  auto again = run_patina(args(kShape, tmp / "cache", tmp / "out", "-q"));
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

TEST_F(Faults, AddressSpaceTooSmallNamesTheNodeAndTheAllocation) {
  auto tmp = temp_dir("faults");
  const Job big{"graphs/shape.yaml", "data/bunny_closed.obj", ""};
  // enough to start; too little for loading the scan, then for the later nodes
  for (int kib : {100000, 300000}) {
    int code = -1;
    std::string err = run_shell("ulimit -v " + std::to_string(kib) + "; '" + std::string(PATINA_BINARY) + "' " +
                                    args(big, tmp / "cache", tmp / "out") + " 2>&1 >/dev/null",
                                &code);
    EXPECT_EQ(code, 1) << kib << " KiB; exit code (a signal is 128 + its number): " << err;
    EXPECT_NE(err.find("out of memory: an allocation of"), std::string::npos) << err;
    EXPECT_NE(err.find("error: node '"), std::string::npos) << err;
    expect_cache_entries_verify(tmp / "cache");
  }
}

}  // namespace
