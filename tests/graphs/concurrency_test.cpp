// Several `patina` processes on one cache folder, with `patina cache gc --max-size 0` and
// `cache clear` running at the same time: every run succeeds, every entry left verifies, and
// every declared output equals a sequential run's.
#include <unistd.h>

#include <atomic>
#include <map>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "framework/cache.h"
#include "tests/fixtures/cli.h"

using namespace patina::fixtures;
namespace fs = std::filesystem;

namespace {

struct Job {
  std::string name, graph, mesh, extra;
};
// Mixed graphs whose nodes overlap: the two shape variants share load, normals and features;
// the third shares everything up to the base domain.
const std::vector<Job> kJobs = {
    {"shape", "graphs/shape.yaml", "data/bunny_small.obj", ""},
    {"shape-normals5", "graphs/shape.yaml", "data/bunny_small.obj", "--set normals.iterations=5"},
    {"paint", "graphs/paint.yaml", "data/spot/spot.obj", "--set atlas.width=512 --set atlas.height=512"},
    {"shape-levels3", "graphs/shape.yaml", "data/bunny_small.obj", "--set surface.levels=3"},
};

std::string args(const Job& job, const fs::path& cache, const fs::path& out) {
  return "run '" + (source_dir() / job.graph).string() + "' --input mesh='" + (source_dir() / job.mesh).string() +
         "' --cache-dir '" + cache.string() + "' --out '" + out.string() + "' -q " + job.extra;
}

TEST(Concurrency, FourProcessesFiveRunsEachWithGcLoopingMatchSequentialRuns) {
  auto tmp = temp_dir("concurrency");
  // sequential reference, one cache per job
  std::map<std::string, std::map<std::string, std::string>> ref;
  for (const auto& job : kJobs) {
    auto r = run_patina(args(job, tmp / "ref" / job.name / "cache", tmp / "ref" / job.name / "out"));
    ASSERT_EQ(r.exit_code, 0) << job.name << ": " << r.err;
    ref[job.name] = declared_outputs(tmp / "ref" / job.name / "out");
    ASSERT_FALSE(ref[job.name].empty());
  }
  const fs::path cache = tmp / "shared-cache";
  std::atomic<bool> done{false};
  std::atomic<int> gc_runs{0}, gc_failures{0};
  std::string gc_error;
  std::thread gc([&] {
    const std::string bin = std::string("'") + PATINA_BINARY + "' cache ";
    while (!done) {
      // evict everything it may, and now and then wipe the lot
      const bool clear = gc_runs % 7 == 6;
      int code = -1;
      std::string out = run_shell(bin + (clear ? "clear" : "gc --max-size 0 --grace 0") + " --cache-dir '" +
                                      cache.string() + "' 2>&1",
                                  &code);
      ++gc_runs;
      if (code != 0) {
        ++gc_failures;
        gc_error = out;
      }
    }
  });
  struct Outcome {
    std::string job;
    int code = -1;
    std::string err;
    fs::path out;
  };
  std::vector<std::vector<Outcome>> outcomes(4);
  std::vector<std::thread> procs;
  for (int p = 0; p < 4; ++p)
    procs.emplace_back([&, p] {
      for (int r = 0; r < 5; ++r) {
        const Job& job = kJobs[(p + r) % kJobs.size()];
        const fs::path out = tmp / "runs" / ("p" + std::to_string(p) + "r" + std::to_string(r));
        auto res = run_patina(args(job, cache, out));
        outcomes[p].push_back({job.name, res.exit_code, res.err, out});
      }
    });
  for (auto& t : procs) t.join();
  done = true;
  gc.join();

  EXPECT_GE(gc_runs.load(), 2) << "gc ran alongside the runs";
  EXPECT_EQ(gc_failures.load(), 0) << gc_error;
  for (const auto& runs : outcomes)
    for (const auto& o : runs) {
      ASSERT_EQ(o.code, 0) << o.job << " in " << o.out << ": " << o.err;
      EXPECT_EQ(declared_outputs(o.out), ref.at(o.job)) << o.job << " in " << o.out;
    }
  expect_cache_entries_verify(cache);
  EXPECT_TRUE(patina::Cache(cache).leased_keys().empty()) << "every lease ended with its process";
}

TEST(Concurrency, TwoProcessesComputingTheSameNodesBothSucceedAndLeaveOneEntryEach) {
  auto tmp = temp_dir("concurrency");
  const fs::path cache = tmp / "cache";
  std::vector<CliResult> res(2);
  std::vector<std::thread> procs;
  for (int p = 0; p < 2; ++p)
    procs.emplace_back([&, p] { res[p] = run_patina(args(kJobs[0], cache, tmp / ("out" + std::to_string(p)))); });
  for (auto& t : procs) t.join();
  for (const auto& r : res) ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(declared_outputs(tmp / "out0"), declared_outputs(tmp / "out1"));
  // one entry per node key and one export entry per declared output, whichever process
  // published it
  std::set<std::string> keys;
  const auto report = read_json(tmp / "out0/report.json");
  for (const auto& n : report["nodes"]) keys.insert(n["key"].get<std::string>());
  ASSERT_GE(keys.size(), 5u);
  std::set<std::string> stored, exports;
  std::size_t export_entries = 0;
  for (const auto& e : patina::Cache(cache).list()) {
    if (e.node_type == "export") {
      exports.insert(e.node_id);
      ++export_entries;
    } else {
      stored.insert(e.key.hex());
    }
  }
  EXPECT_EQ(stored, keys);
  EXPECT_EQ(patina::Cache(cache).list().size(), keys.size() + export_entries);
  std::set<std::string> declared;
  for (const auto& [file, hash] : declared_outputs(tmp / "out0")) declared.insert(file);
  EXPECT_EQ(export_entries, exports.size()) << "an output stored twice";
  EXPECT_FALSE(exports.empty());
  for (const auto& f : exports) EXPECT_TRUE(declared.count(f)) << f << " is not a declared output";
  expect_cache_entries_verify(cache);
}

}  // namespace
