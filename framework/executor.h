#pragma once
//! Runs a validated graph: keys first (cheap, from specs, params and file contents), then
//! nodes in dependency order, independent ones concurrently (oneTBB). A failing node marks
//! its dependents skipped; the run then throws GraphError naming the node.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"

namespace patina {

enum class NodeStatus { Hit, Miss, Skipped, Failed, NotRun };
const char* to_string(NodeStatus s);

struct NodeRun {
  std::string id, type;
  std::uint32_t version = 0;
  nlohmann::json params;
  Hash128 key;
  NodeStatus status = NodeStatus::NotRun;
  double seconds = 0;  //!< compute time for a miss, load time for a hit
  std::string error;
  std::string warning;  //!< e.g. why the value could not be cached (full disk); the run goes on
  bool bad_input = false;  //!< failed on InvalidInput: bad data handed to the node (exit code 2)
};

struct InputRun {
  std::string name;
  std::filesystem::path path;
  Hash128 content;
};

struct RunReport {
  std::vector<InputRun> inputs;
  std::vector<NodeRun> nodes;  //!< topological order
  double seconds = 0;
  //! values of the nodes that were needed (targets and what they were loaded for)
  std::map<std::string, NodeOutputs> values;
  const NodeRun* node(const std::string& id) const;
  bool ok() const;
};

struct ExecOptions {
  int threads = 0;                   //!< 0 = all cores; never changes results
  std::vector<std::string> targets;  //!< node ids whose outputs are wanted; empty = all
  bool progress = true;              //!< per-node lines and bars on stderr
  bool summary = true;               //!< the table at the end
  bool throw_on_failure = true;
  std::filesystem::path out_dir;     //!< handed to side-effect nodes (Context::output_dir)
  //! true: a cached node that is loaded only for the reports gets just its Metrics outputs
  //! decoded (RunReport::values then lacks its other outputs); false: all of them
  bool metrics_only_for_reports = false;
  //! Called once with every node's key before anything runs: the nodes it names (among the
  //! needed ones) get their values decoded into RunReport::values even when they are cache
  //! hits, as if they were targets. A caller that knows from the keys which values it will
  //! use (outputs not exported before, renders) gets them from this one run.
  std::function<std::set<std::string>(const std::map<std::string, Hash128>& keys)> keep_values;
  //! > 0: a node computing longer than this many seconds stops the process with a message
  //! naming it (exit code 1): a batch job never waits on a runaway node. Kernels are not
  //! interruptible, so the stop is the process's; the cache and outputs stay consistent
  //! (docs/framework.md, "Faults").
  double node_timeout = 0;
  //! Set (by another thread, e.g. on Ctrl-C): no further node starts computing (those left are
  //! Skipped, "run cancelled"), running ones see Context::cancelled(). Entries already
  //! published stay valid; nothing partial is stored.
  const std::atomic<bool>* cancel = nullptr;
};

class Executor {
 public:
  Executor(const Registry& registry, const Cache& cache) : registry_(registry), cache_(cache) {}
  RunReport run(const Graph& graph, const ExecOptions& options = {}) const;
  //! The cache keys of every node (does not run anything; reads input files to hash them).
  std::map<std::string, Hash128> keys(const Graph& graph) const;

 private:
  //! keys from already computed input-file hashes (input name -> content hash)
  std::map<std::string, Hash128> keys(const Graph& graph, const std::map<std::string, Hash128>& file_keys) const;
  const Registry& registry_;
  const Cache& cache_;
};

std::string summary_table(const RunReport& report);

}  // namespace patina
