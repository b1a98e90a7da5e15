#include "framework/executor.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "framework/allocator.h"
#include "framework/errors.h"

namespace patina {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* to_string(NodeStatus s) {
  switch (s) {
    case NodeStatus::Hit: return "hit";
    case NodeStatus::Miss: return "miss";
    case NodeStatus::Skipped: return "skipped";
    case NodeStatus::Failed: return "failed";
    case NodeStatus::NotRun: return "not run";
  }
  return "?";
}

const NodeRun* RunReport::node(const std::string& id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}
bool RunReport::ok() const {
  for (const auto& n : nodes)
    if (n.status == NodeStatus::Failed || n.status == NodeStatus::Skipped) return false;
  return true;
}

namespace {

std::mutex g_stderr_mutex;
bool stderr_is_tty() {
  static const bool tty = ::isatty(2);
  return tty;
}

class RunContext : public Context {
 public:
  RunContext(std::string id, bool show, fs::path out, const std::atomic<bool>* cancel)
      : id_(std::move(id)), show_(show), out_(std::move(out)), cancel_(cancel) {}
  const std::string& node_id() const override { return id_; }
  void progress(double f) override {
    if (!show_) return;
    auto now = Clock::now();
    if (now - start_ < std::chrono::milliseconds(700)) return;  // short loops draw nothing
    if (now - last_ < std::chrono::milliseconds(stderr_is_tty() ? 100 : 5000) && f < 1.0) return;
    last_ = now;
    std::lock_guard lock(g_stderr_mutex);
    int pct = int(std::clamp(f, 0.0, 1.0) * 100 + 0.5);
    if (stderr_is_tty()) {
      int bar = pct / 4;
      std::fprintf(stderr, "\r  %-16s [%-25s] %3d%%", id_.c_str(), std::string(bar, '#').c_str(), pct);
      if (f >= 1.0) std::fputc('\n', stderr);
      drew_ = f < 1.0;
    } else {
      std::fprintf(stderr, "  %s: %d%%\n", id_.c_str(), pct);
    }
  }
  void log(const std::string& m) override {
    if (!show_) return;
    std::lock_guard lock(g_stderr_mutex);
    std::fprintf(stderr, "%s  %s: %s\n", drew_ ? "\n" : "", id_.c_str(), m.c_str());
    drew_ = false;
  }
  fs::path output_dir() const override { return out_; }
  bool cancelled() const override { return cancel_ && cancel_->load(); }
  bool drew() const { return drew_; }

 private:
  std::string id_;
  bool show_;
  fs::path out_;
  const std::atomic<bool>* cancel_;
  Clock::time_point start_ = Clock::now(), last_{};
  bool drew_ = false;
};

struct State {
  const NodeDecl* decl = nullptr;
  const NodeSpec* spec = nullptr;
  NodeRun run;
  bool needed = false;      // on the way to a target
  bool need_value = false;  // some consumer or the caller wants its outputs
  bool report_only = false;  // ... only its Metrics, for the reports
  bool partial = false;      // value holds only the Metrics outputs
  bool processed = false;
  std::optional<NodeOutputs> value;
  std::mutex m;
  std::vector<std::string> users;
};

// Stops the process when a node computes longer than --node-timeout. One thread for the run,
// sleeping until the earliest deadline of the nodes computing.
class Watchdog {
 public:
  explicit Watchdog(double limit_s) : limit_(limit_s) {
    if (limit_ > 0) thread_ = std::thread([this] { loop(); });
  }
  ~Watchdog() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  int start(const std::string& id, const std::string& type) {
    if (limit_ <= 0) return -1;
    std::lock_guard lock(m_);
    auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit_));
    running_[next_] = Entry{id, type, deadline};
    cv_.notify_all();
    return next_++;
  }
  void stop(int token) {
    if (token < 0) return;
    std::lock_guard lock(m_);
    running_.erase(token);
  }
  std::string message(const std::string& id, const std::string& type) const {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", limit_);
    return "node '" + id + "' (" + type + ") computed longer than --node-timeout " + limit +
           " s; stopped the run (raise --node-timeout, or look at that node's input)";
  }

 private:
  struct Entry {
    std::string id, type;
    Clock::time_point deadline;
  };
  void loop() {
    std::unique_lock lock(m_);
    while (!quit_) {
      auto next = Clock::time_point::max();
      for (const auto& [t, e] : running_) next = std::min(next, e.deadline);
      if (next == Clock::time_point::max()) {
        cv_.wait(lock);
        continue;
      }
      if (Clock::now() < next) {
        cv_.wait_until(lock, next);
        continue;
      }
      for (const auto& [t, e] : running_)
        if (e.deadline <= Clock::now()) {
          std::lock_guard l2(g_stderr_mutex);
          std::fprintf(stderr, "\nerror: %s\n", message(e.id, e.type).c_str());
          std::fflush(stderr);
          // Entries and outputs are only ever published by rename, so leaving now loses
          // nothing but this node's work; the process's lease and temporaries are gc's.
          std::_Exit(1);
        }
    }
  }
  double limit_;
  std::mutex m_;
  std::condition_variable cv_;
  std::map<int, Entry> running_;
  int next_ = 0;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace

std::map<std::string, Hash128> Executor::keys(const Graph& graph) const {
  std::map<std::string, Hash128> file_keys;
  for (const auto& in : graph.inputs) file_keys[in.name] = registry_.hash_input_file(in.path);
  return keys(graph, file_keys);
}

std::map<std::string, Hash128> Executor::keys(const Graph& graph,
                                              const std::map<std::string, Hash128>& file_keys) const {
  std::map<std::string, Hash128> out;
  for (const auto& id : graph.topological_order()) {
    const NodeDecl* d = graph.node(id);
    const NodeSpec* spec = registry_.node(d->type);
    Hasher h;
    h.str("patina-node-key-v1").str(d->type).u64(spec->version);
    d->params.hash_into(h, spec->params);
    for (const auto& port : spec->inputs) {
      auto it = d->in.find(port.name);
      h.str(port.name);
      if (it == d->in.end()) {
        h.str("-");
      } else if (it->second.from_input) {
        h.str("file").hash(file_keys.at(it->second.node));
      } else {
        h.str("node").hash(out.at(it->second.node)).str(it->second.port);
      }
    }
    out[id] = h.digest();
  }
  return out;
}

// The run's plan in `st`: each node's state and key, what the targets need, hits leased and
// touched, and which values must be loaded (for the targets, for the reports' Metrics, and for
// consumers that will compute).
static void plan_run(const Graph& graph, const Registry& registry, const Cache& cache, CacheLease& lease,
              const std::vector<std::string>& order, const std::map<std::string, Hash128>& keys,
              const ExecOptions& opt, std::map<std::string, State>& st) {
  for (const auto& id : order) {
    auto& s = st[id];
    s.decl = graph.node(id);
    s.spec = registry.node(s.decl->type);
    s.run.id = id;
    s.run.type = s.decl->type;
    s.run.version = s.spec->version;
    s.run.params = s.decl->params.to_json();
    s.run.key = keys.at(id);
  }
  for (const auto& id : order)
    for (const auto& [p, w] : st[id].decl->in)
      if (!w.from_input) st[w.node].users.push_back(id);

  std::set<std::string> targets(opt.targets.begin(), opt.targets.end());
  for (const auto& t : targets)
    if (!st.count(t)) throw GraphError("no node '" + t + "' in the graph");
  const std::set<std::string> keep = opt.keep_values ? opt.keep_values(keys) : std::set<std::string>{};
  std::set<std::string> needed;
  if (targets.empty()) needed.insert(order.begin(), order.end());
  else
    for (const auto& t : targets)
      for (const auto& a : graph.ancestors_of(t)) needed.insert(a);
  for (const auto& id : order) {
    auto& s = st[id];
    s.needed = needed.count(id) > 0;
    if (!s.needed) continue;
    if (!s.spec->side_effect) lease.hold(s.run.key);
    bool hit = !s.spec->side_effect && cache.contains(s.run.key);
    if (hit) cache.touch(s.run.key);
    s.run.status = hit ? NodeStatus::Hit : NodeStatus::Miss;
  }
  // A value is needed by the caller's targets, by the reports (Metrics), and by consumers
  // that will compute.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    auto& s = st[*it];
    if (!s.needed) continue;
    bool full = targets.count(*it) > 0 || keep.count(*it) > 0;
    for (const auto& u : s.users)
      if (st[u].needed && st[u].run.status == NodeStatus::Miss) full = true;
    bool metrics = false;
    for (const auto& o : s.spec->outputs)
      if (o.type == "Metrics") metrics = true;
    s.need_value = full || metrics;
    s.report_only = !full && metrics && opt.metrics_only_for_reports;
  }
}

// Calls `process` once for every needed node, as a oneTBB task spawned when its last upstream
// node is processed; `process` must not throw for a node to count (what escapes it fails the
// node). Results never depend on the order or on `threads`.
static void run_in_dependency_order(const std::vector<std::string>& order, std::map<std::string, State>& st, int threads,
                             const std::function<void(const std::string&)>& process) {
  // kernels inside the nodes use TBB too, in the same pool
  std::mutex qm;
  std::map<std::string, int> waiting;
  std::vector<std::string> ready;
  for (const auto& id : order) {
    if (!st[id].needed) continue;
    int n = 0;
    for (const auto& [p, w] : st[id].decl->in)
      if (!w.from_input) ++n;
    waiting[id] = n;
    if (n == 0) ready.push_back(id);
  }
  tbb::task_group tasks;
  std::function<void(const std::string&)> launch = [&](const std::string& id) {
    tasks.run([&, id] {
      try {
        process(id);
      } catch (const std::exception& e) {
        // nothing may escape a task (it would cancel the others): whatever process() did not
        // turn into a node status (an allocation failing outside the kernel) fails the node here
        auto& s = st[id];
        s.run.status = NodeStatus::Failed;
        if (s.run.error.empty())
          s.run.error = dynamic_cast<const std::bad_alloc*>(&e) ? out_of_memory_message(static_cast<const std::bad_alloc&>(e))
                                                                 : e.what();
      }
      std::vector<std::string> now_ready;
      {
        std::lock_guard lock(qm);
        st[id].processed = true;
        for (const auto& u : st[id].users)
          if (st[u].needed && --waiting[u] == 0) now_ready.push_back(u);
      }
      for (const auto& u : now_ready) launch(u);
    });
  };
  // --threads bounds the nodes running at once and the kernels inside them (0: all cores); a
  // thread TBB cannot start (a small `ulimit -v`) leaves fewer, down to this one. Results
  // never depend on the count.
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    for (const auto& id : ready) launch(id);
    tasks.wait();
  });
}

// Runs node `id`'s kernel on its inputs and keeps the result in s.value and, unless the node has
// side effects, in the cache; a failure is recorded in s.run.
static void compute_node(const std::string& id, State& s, std::map<std::string, ValuePtr> inputs,
                         const ExecOptions& opt, const Registry& registry, const Cache& cache, Watchdog& watchdog) {
  RunContext ctx(id, opt.progress, opt.out_dir, opt.cancel);
  if (ctx.cancelled()) {
    s.run.status = NodeStatus::Skipped;
    s.run.error = "run cancelled";
    return;
  }
  const auto ts = Clock::now();
  auto watch = watchdog.start(id, s.run.type);
  try {
    NodeOutputs out = s.spec->run(NodeInputs(std::move(inputs)), s.decl->params, ctx);
    for (const auto& o : s.spec->outputs)
      if (!out.count(o.name) || !out.at(o.name))
        throw GraphError("internal: node type '" + s.run.type + "' produced no value for output '" + o.name + "'");
    watchdog.stop(watch);
    s.run.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
    if (!s.spec->side_effect) {
      try {
        cache.store(s.run.key, s.run.type, id, out, registry);
      } catch (const std::bad_alloc&) {
        s.run.warning = "not cached: out of memory while encoding the entry";
      } catch (const IoError& e) {
        // The value is good; only the cache could not keep it (full disk, read-only
        // folder). The run goes on; the next one recomputes this node.
        s.run.warning = std::string("not cached: ") + e.what();
      }
      if (!s.run.warning.empty() && opt.progress) {
        std::lock_guard l2(g_stderr_mutex);
        std::fprintf(stderr, "warning: node '%s': %s\n", id.c_str(), s.run.warning.c_str());
      }
    }
    s.value = std::move(out);
    s.partial = false;
  } catch (const std::bad_alloc& e) {
    watchdog.stop(watch);
    s.run.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
    s.run.status = NodeStatus::Failed;
    s.run.error = out_of_memory_message(e);
  } catch (const std::exception& e) {
    watchdog.stop(watch);
    s.run.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
    s.run.status = NodeStatus::Failed;
    s.run.error = e.what();
    s.run.bad_input = dynamic_cast<const InvalidInput*>(&e) != nullptr;
  }
}

RunReport Executor::run(const Graph& graph, const ExecOptions& opt) const {
  auto t0 = Clock::now();
  std::optional<tbb::global_control> limit;
  if (opt.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(opt.threads));

  RunReport report;
  std::map<std::string, Hash128> file_keys;
  for (const auto& in : graph.inputs) {
    report.inputs.push_back(InputRun{in.name, in.path, registry_.hash_input_file(in.path)});
    file_keys[in.name] = report.inputs.back().content;
  }
  auto keys = this->keys(graph, file_keys);  // input files are read once per run
  auto order = graph.topological_order();

  // Leased before they are looked up: a concurrent `cache gc` keeps what this run is about to
  // read, and what it writes (docs/framework.md, "Several processes, one cache").
  CacheLease lease(cache_);
  std::map<std::string, State> st;
  plan_run(graph, registry_, cache_, lease, order, keys, opt, st);
  std::size_t total = 0;
  for (const auto& [id, s] : st) total += s.needed ? 1 : 0;
  std::atomic<std::size_t> finished{0};
  Watchdog watchdog(opt.node_timeout);

  auto say = [&](const State& s) {
    if (!opt.progress) return;
    std::lock_guard lock(g_stderr_mutex);
    std::fprintf(stderr, "[%zu/%zu] %-16s %-16s %-7s %8.3f s%s%s\n", ++finished, total, s.run.id.c_str(),
                 s.run.type.c_str(), to_string(s.run.status), s.run.seconds, s.run.error.empty() ? "" : "  ",
                 s.run.error.c_str());
  };

  // Makes st[id].value available: loads it from the cache, or computes it (after making its
  // inputs available). Called only for processed nodes' upstreams or from process().
  // `report_only`: the caller wants just the node's Metrics (see State::partial).
  static const std::vector<std::string> kMetricsOnly = {"Metrics"};
  std::function<void(const std::string&, bool)> ensure = [&](const std::string& id, bool report_only) {
    auto& s = st[id];
    std::lock_guard lock(s.m);
    if ((s.value && (!s.partial || report_only)) || s.run.status == NodeStatus::Failed ||
        s.run.status == NodeStatus::Skipped)
      return;
    auto ts = Clock::now();
    if (s.run.status == NodeStatus::Hit) {
      std::string warning;
      std::optional<NodeOutputs> v;
      try {
        v = cache_.load(s.run.key, registry_, &warning, report_only ? &kMetricsOnly : nullptr);
      } catch (const std::bad_alloc& e) {
        s.run.status = NodeStatus::Failed;
        s.run.error = "loading its cache entry: " + out_of_memory_message(e);
        return;
      }
      if (v) {
        s.value = std::move(*v);
        s.partial = report_only;
        s.run.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
        return;
      }
      if (!warning.empty() && opt.progress) {
        std::lock_guard l2(g_stderr_mutex);
        std::fprintf(stderr, "warning: node '%s': %s\n", id.c_str(), warning.c_str());
      }
      s.run.status = NodeStatus::Miss;
    }
    std::map<std::string, ValuePtr> inputs;
    for (const auto& [port, w] : s.decl->in) {
      if (w.from_input) {
        auto f = std::make_shared<FileValue>();
        f->path = graph.input(w.node)->path;
        for (const auto& in : report.inputs)
          if (in.name == w.node) f->content = in.content;
        inputs[port] = f;
        continue;
      }
      ensure(w.node, false);
      auto& u = st[w.node];
      if (!u.value) {
        s.run.status = NodeStatus::Skipped;
        s.run.error = "upstream node '" + w.node + "' " + to_string(u.run.status);
        return;
      }
      inputs[port] = u.value->at(w.port);
    }
    compute_node(id, s, std::move(inputs), opt, registry_, cache_, watchdog);
  };

  auto process = [&](const std::string& id) {
    auto& s = st[id];
    bool upstream_bad = false;
    std::string why;
    for (const auto& [p, w] : s.decl->in) {
      if (w.from_input) continue;
      auto status = st[w.node].run.status;
      if (status == NodeStatus::Failed || status == NodeStatus::Skipped) {
        upstream_bad = true;
        why = "upstream node '" + w.node + "' " + to_string(status);
      }
    }
    if (upstream_bad) {
      s.run.status = NodeStatus::Skipped;
      s.run.error = why;
    } else if (s.run.status == NodeStatus::Miss || s.need_value) {
      ensure(id, s.run.status == NodeStatus::Hit && s.report_only);
    } else {
      // A hit nobody needs to decode: still check it, so damage is reported and repaired now.
      std::string warning;
      if (!cache_.verify(s.run.key, &warning)) {
        if (opt.progress) {
          std::lock_guard l2(g_stderr_mutex);
          std::fprintf(stderr, "warning: node '%s': %s\n", id.c_str(),
                       warning.empty() ? "cache entry vanished; recomputing" : warning.c_str());
        }
        s.run.status = NodeStatus::Miss;
        ensure(id, false);
      }
    }
    say(s);
  };
  run_in_dependency_order(order, st, opt.threads, process);

  for (const auto& id : order) {
    auto& s = st[id];
    if (!s.needed) continue;
    report.nodes.push_back(s.run);
    if (s.value) report.values[id] = *s.value;
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (opt.summary) {
    std::lock_guard lock(g_stderr_mutex);
    std::fputs(summary_table(report).c_str(), stderr);
  }
  if (opt.throw_on_failure) {
    for (const auto& n : report.nodes)
      if (n.status == NodeStatus::Failed)
        throw GraphError("node '" + n.id + "' (" + n.type + ") failed: " + n.error);
  }
  return report;
}

std::string summary_table(const RunReport& r) {
  std::ostringstream s;
  s << "\n" << std::left << std::setw(18) << "node" << std::setw(18) << "type" << std::setw(9) << "cache"
    << std::right << std::setw(10) << "seconds" << "\n";
  int hits = 0, misses = 0;
  for (const auto& n : r.nodes) {
    s << std::left << std::setw(18) << n.id << std::setw(18) << n.type << std::setw(9) << to_string(n.status)
      << std::right << std::setw(10) << std::fixed << std::setprecision(3) << n.seconds << "\n";
    hits += n.status == NodeStatus::Hit;
    misses += n.status == NodeStatus::Miss;
  }
  s << "total " << std::fixed << std::setprecision(3) << r.seconds << " s, " << hits << " hit, " << misses
    << " miss\n";
  return s.str();
}

}  // namespace patina
