// The `patina` command: run graphs, list nodes, export intermediates, manage the cache.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <set>

#include "app/cli.h"
#include "app/collection.h"
#include "framework/allocator.h"
#include "framework/errors.h"
#include "framework/report.h"
#include "framework/sweep.h"
#include "nodes/register.h"

namespace fs = std::filesystem;

namespace patina::app {

void add_common(CLI::App* cmd, CommonOptions& o) {
  cmd->add_option("graph", o.graph, "graph file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--input", o.inputs, "override a graph input: NAME=PATH (repeatable)");
  cmd->add_option("--set", o.sets, "override a parameter: NODE.PARAM=VALUE (repeatable)");
  cmd->add_option("--cache-dir", o.cache_dir, "cache folder (default: .patina-cache next to the graph)");
  cmd->add_flag("--no-cache", o.no_cache, "neither read nor write the cache");
  cmd->add_option("--threads", o.threads, "worker threads, 0 = all cores (results do not depend on it)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", o.quiet, "no per-node progress on stderr");
  cmd->add_option("--node-timeout", o.node_timeout,
                  "stop the run when one node computes longer than this many seconds (0 = no limit)")
      ->check(CLI::NonNegativeNumber);
}

fs::path cache_dir_for(const CommonOptions& o) {
  if (o.no_cache) return {};
  if (!o.cache_dir.empty()) return fs::absolute(o.cache_dir);
  return default_cache_dir(o.graph);
}

Graph load(const CommonOptions& o, const Registry& r) {
  GraphOverrides ov{o.inputs, o.sets};
  return load_graph(o.graph, r, ov);
}

ExecOptions exec_options(const CommonOptions& o) {
  ExecOptions e;
  e.threads = o.threads;
  e.progress = !o.quiet;
  e.summary = !o.quiet;
  e.node_timeout = o.node_timeout;
  return e;
}

std::function<std::vector<fs::path>(const Graph&, const RunReport&, const fs::path&)> render_run;

#ifndef PATINA_HAVE_VIEWER
// The viewer (VTK) lives in a second executable next to this one, `patina-view`, built from
// the same sources plus viewer/. Keeping VTK's ~50 shared libraries out of `patina` keeps its
// start-up (and so a warm, all-hits run) short. Commands that draw or write .vtp are handed
// over to it with the same arguments (see forward_to_viewer); these stubs keep them in --help.
void add_viewer_commands(CLI::App& app, const Registry&) {
  for (auto [name, doc] : {std::pair{"view", "open intermediates in the VTK viewer (runs what is not cached)"},
                           std::pair{"render", "render every intermediate of a run to PNGs in DIR"}}) {
    auto* c = app.add_subcommand(name, doc);
    c->allow_extras();
    c->callback([name = std::string(name)] {
      throw ConfigError("patina " + name + ": this build has no viewer (configure with -DPATINA_BUILD_VIEWER=ON)");
    });
  }
}
#endif

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

//! Whether the command line needs VTK: view, render, run --render, export to .vtp, edit without
//! a script or with screenshots.
bool needs_viewer(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string cmd = argv[1];
  if (cmd == "view" || cmd == "render") return true;
  bool script = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (cmd == "edit" && a.rfind("--screenshot", 0) == 0) return true;
    script |= cmd == "edit" && a.rfind("--script", 0) == 0;
    if (cmd == "run" && a == "--render") return true;
    if (cmd == "export" && ends_with(a, ".vtp")) return true;
  }
  return cmd == "edit" && !script;  // the interactive editor
}

//! The outputs' manifest written by an earlier run into this folder; empty when there is none
//! or it cannot be read (then every output is written again).
nlohmann::json read_manifest(const fs::path& file) {
  if (!fs::is_regular_file(file)) return nlohmann::json::object();
  try {
    std::ifstream in(file);
    nlohmann::json m = nlohmann::json::parse(in);
    return m.is_object() ? m : nlohmann::json::object();
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

//! The outputs' manifest, renamed into place like the outputs themselves.
void write_manifest(const fs::path& file, const nlohmann::json& manifest) {
  fs::path tmp = file;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    out << manifest.dump(2) << "\n";
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(file.string() + ": cannot write (disk full or no permission?)");
    }
  }
  fs::rename(tmp, file);
}

}  // namespace

//! In the viewer-less `patina`: replaces the process by `patina-view` (same folder) when the
//! command needs the viewer and that program exists. Returns only when it does not.
void forward_to_viewer(int argc, char** argv) {
#if !defined(PATINA_HAVE_VIEWER) && defined(PATINA_VIEWER_EXE)
  if (!needs_viewer(argc, argv)) return;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return;
  fs::path viewer = exe.parent_path() / PATINA_VIEWER_EXE;
  if (!fs::exists(viewer, ec)) return;  // the stubs above explain
  std::vector<char*> args(argv, argv + argc);
  args.push_back(nullptr);
  execv(viewer.c_str(), args.data());
  std::fprintf(stderr, "warning: cannot start %s (%s)\n", viewer.c_str(), std::strerror(errno));
#else
  (void)argc;
  (void)argv;
  (void)&needs_viewer;
#endif
}

//! `patina run`: the graph (or its sweep), its reports and its declared outputs. Returns the exit
//! code: 0, 1 (a node failed), 2 (bad input data).
int run_command(const Registry& registry, const CommonOptions& run_o, const std::string& out_dir, bool with_renders) {
  Graph g = load(run_o, registry);
  Cache c(cache_dir_for(run_o));
  fs::path out = out_dir.empty() ? fs::absolute("out") / g.file.stem() : fs::absolute(out_dir);
  auto eo = exec_options(run_o);
  eo.out_dir = out;
  if (g.sweep) {
    auto res = run_sweep(g, registry, c, eo, out);
    if (!res.summary.empty()) {
      std::printf("%s", res.summary.c_str());
      std::printf("summary: %s; every column: %s (also .csv, .json)\n", (out / "table.md").string().c_str(),
                  (out / "sweep.md").string().c_str());
    } else {
      std::printf("%s", sweep_markdown(res).c_str());
      std::printf("sweep table: %s (also .csv, .json)\n", (out / "sweep.md").string().c_str());
    }
    for (const auto& row : res.rows)
      if (!row["ok"].get<bool>()) return 1;
    return 0;
  }
  eo.throw_on_failure = false;
  eo.metrics_only_for_reports = true;  // the report needs Metrics; the rest as decided below
  if (with_renders && !render_run)
    throw ConfigError("--render: this patina was built without the viewer (PATINA_BUILD_VIEWER=OFF)");
  // What writing the declared outputs reads: their nodes and those nodes' inputs.
  auto output_nodes = [&](const std::vector<OutputDecl>& outs) {
    std::vector<std::string> t;
    for (const auto& o : outs) {
      t.push_back(o.source.node);
      for (const auto& [p, w] : g.node(o.source.node)->in)
        if (!w.from_input) t.push_back(w.node);
    }
    return t;
  };
  if (run_o.no_cache && !g.outputs.empty()) {
    // Without a cache nothing computed here could be loaded again: keep the outputs'
    // values from this run (the sinks as targets keep every node in the run).
    std::set<std::string> used;
    for (const auto& n : g.nodes)
      for (const auto& [p, w] : n.in)
        if (!w.from_input) used.insert(w.node);
    eo.targets = output_nodes(g.outputs);
    for (const auto& n : g.nodes)
      if (!used.count(n.id)) eo.targets.push_back(n.id);
  }
  // Outputs already written from the same node keys are up to date (like make): a manifest
  // in the output folder records which key each file was written from.
  const fs::path manifest_file = out / ".patina-outputs.json";
  const nlohmann::json old_manifest = read_manifest(manifest_file);
  auto stamp = [](const Hash128& key, const OutputDecl& o) { return key.hex() + "." + o.source.port; };
  auto up_to_date = [&](const OutputDecl& o, const Hash128& key) {
    auto it = old_manifest.find(o.file);
    return it != old_manifest.end() && it->is_string() && *it == stamp(key, o) && fs::exists(out / o.file);
  };
  // One executor run gives every value this command uses: the renders need all of them; an
  // output written before from the same key is copied from the cache's export entry, any other
  // needs its node's value (and its inputs', for exporters that need the producer's mesh).
  eo.keep_values = [&](const std::map<std::string, Hash128>& keys) {
    std::set<std::string> keep;
    if (with_renders) {
      for (const auto& n : g.nodes) keep.insert(n.id);
      return keep;
    }
    std::vector<OutputDecl> to_export;
    for (const auto& o : g.outputs) {
      const Hash128& key = keys.at(o.source.node);
      if (up_to_date(o, key)) continue;
      if (c.enabled() && c.contains(export_key(key, o.source.port, o.file))) continue;
      to_export.push_back(o);
    }
    for (const auto& id : output_nodes(to_export)) keep.insert(id);
    return keep;
  };
  Executor ex(registry, c);
  RunReport rep = ex.run(g, eo);
  write_reports(out, g, rep);
  bool failed = false, bad_input = false;
  for (const auto& n : rep.nodes)
    if (n.status == NodeStatus::Failed) {
      std::fprintf(stderr, "error: node '%s' (%s) failed: %s\n", n.id.c_str(), n.type.c_str(), n.error.c_str());
      failed = true;
      bad_input |= n.bad_input;
    }
  if (!failed && with_renders) {
    auto files = render_run(g, rep, out / "renders");
    write_reports(out, g, rep);  // the HTML embeds the renders
    std::fprintf(stderr, "rendered %zu intermediates into %s\n", files.size(), (out / "renders").string().c_str());
  }
  if (!failed && !g.outputs.empty()) {
    nlohmann::json manifest = old_manifest;
    Graph todo_graph = g;
    todo_graph.outputs.clear();
    for (const auto& o : g.outputs) {
      const Hash128& key = rep.node(o.source.node)->key;
      if (up_to_date(o, key)) continue;
      todo_graph.outputs.push_back(o);
      manifest[o.file] = stamp(key, o);
    }
    // An export entry removed by a concurrent `cache gc` between the run and the copy is the
    // one case in which the values are loaded by a second run.
    std::optional<RunReport> vals;
    auto load_values = [&]() -> const RunReport& {
      if (!vals) {
        auto eo2 = eo;
        eo2.targets = output_nodes(todo_graph.outputs);
        eo2.keep_values = nullptr;
        eo2.progress = false;
        eo2.summary = false;
        vals = ex.run(g, eo2);
        for (const auto& n : vals->nodes)
          if (n.status == NodeStatus::Failed)
            throw GraphError("node '" + n.id + "' (" + n.type + ") failed while loading the outputs: " + n.error);
      }
      return *vals;
    };
    auto kept = [&](const std::string& node, const std::string& port) {
      auto it = rep.values.find(node);
      return it != rep.values.end() && it->second.count(port);
    };
    bool rep_has_all = true;
    for (const auto& o : todo_graph.outputs) {
      rep_has_all &= kept(o.source.node, o.source.port);
      for (const auto& [p, w] : g.node(o.source.node)->in)
        if (!w.from_input) rep_has_all &= kept(w.node, w.port);
    }
    if (!todo_graph.outputs.empty()) {
      fs::remove(manifest_file);  // stale while files are rewritten
      if (run_o.no_cache)
        write_outputs(out, todo_graph, rep, registry);
      else if (rep_has_all)
        write_outputs(out, todo_graph, rep, registry, &c);
      else
        write_outputs(out, todo_graph, rep, registry, &c, load_values);
      write_manifest(manifest_file, manifest);
    }
  }
  std::printf("report: %s\n", (out / "report.html").string().c_str());
  std::printf("        %s\n", (out / "report.json").string().c_str());
  return failed ? (bad_input ? 2 : 1) : 0;  // 2: bad input data, like a bad graph
}

//! `patina cache ls|size|clear|verify|gc`. Returns the exit code (verify: 1 when an entry was damaged).
int cache_command(CLI::App& command, const std::string& cache_dir, const std::string& max_size, int grace_s) {
  Cache c(fs::absolute(cache_dir));
  auto* sub = command.get_subcommands().front();
  const std::string name = sub->get_name();
  if (name == "ls") {
    for (const auto& e : c.list())
      std::printf("%s  %-16s %-16s %10llu bytes\n", e.key.hex().c_str(), e.node_type.c_str(), e.node_id.c_str(),
                  static_cast<unsigned long long>(e.bytes));
  } else if (name == "size") {
    std::printf("%llu bytes in %zu entries (%s)\n", static_cast<unsigned long long>(c.size_bytes()), c.list().size(),
                c.dir().string().c_str());
  } else if (name == "clear") {
    c.clear();
    std::printf("cleared %s\n", c.dir().string().c_str());
  } else if (name == "verify") {
    std::size_t ok = 0, bad = 0;
    for (const auto& e : c.list()) {
      std::string why;
      if (e.node_type.rfind("(damaged", 0) == 0) {  // list() could not read its header
        std::error_code ec;
        fs::remove(e.file, ec);
        why = e.node_type;
      } else if (c.verify(e.key, &why)) {
        ++ok;
        continue;
      }
      if (!why.empty()) {  // no reason: removed meanwhile (a concurrent gc), not damaged
        ++bad;
        std::fprintf(stderr, "damaged: %s (%s)\n", e.file.string().c_str(), why.c_str());
      }
    }
    std::printf("%zu entries verified, %zu damaged (removed) in %s\n", ok, bad, c.dir().string().c_str());
    return bad ? 1 : 0;
  } else if (name == "gc") {
    double mult = 1;
    std::string num = max_size;
    char unit = num.empty() ? 0 : char(std::toupper(num.back()));
    if (unit == 'K' || unit == 'M' || unit == 'G') {
      mult = unit == 'K' ? 1e3 : unit == 'M' ? 1e6 : 1e9;
      num.pop_back();
    }
    double v;
    try {
      v = std::stod(num);
    } catch (...) {
      throw ConfigError("--max-size " + max_size + ": expected a size like 500M or 2G");
    }
    if (!(v >= 0) || v * mult > 1.8e19) throw ConfigError("--max-size " + max_size + ": expected a size like 500M or 2G");
    std::printf("removed %zu files\n", c.gc(static_cast<std::uint64_t>(v * mult), std::chrono::seconds(grace_s)));
  }
  return 0;
}

}  // namespace patina::app

using namespace patina;
using namespace patina::app;

int main(int argc, char** argv) {
  patina::tune_allocator(argv);
  forward_to_viewer(argc, argv);
  Registry registry;
  try {
    register_all(registry);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error while registering nodes: %s\n", e.what());
    return 3;
  }
  CLI::App app{"Patina: digital restoration of 3D-scanned cultural-heritage objects"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("patina ") + kPatinaVersion);

  // run
  CommonOptions run_o;
  std::string out_dir;
  auto* run = app.add_subcommand("run", "run a graph (or its sweep), write reports and outputs");
  add_common(run, run_o);
  run->add_option("--out", out_dir, "output folder (default: out/<graph name> in the current folder)");
  bool with_renders = false;
  run->add_flag("--render", with_renders, "also render every intermediate into OUT/renders for the HTML report (needs an X server: xvfb-run)");

  // nodes
  std::string node_type;
  bool nodes_json = false, nodes_md = false;
  auto* nodes = app.add_subcommand("nodes", "print the node catalogue");
  nodes->add_option("type", node_type, "one node type");
  nodes->add_flag("--json", nodes_json, "as JSON");
  nodes->add_flag("--markdown", nodes_md, "as Markdown (the README's catalogue)");

  // export
  CommonOptions exp_o;
  std::string exp_node, exp_file;
  auto* exp = app.add_subcommand("export", "write one intermediate to a file (format by extension)");
  add_common(exp, exp_o);
  exp->add_option("--node", exp_node, "ID.PORT, or ID for a node with one output")->required();
  exp->add_option("file", exp_file, "output file")->required();

  // graph dot
  auto* graph = app.add_subcommand("graph", "inspect a graph");
  graph->require_subcommand(1);
  CommonOptions dot_o;
  auto* dot = graph->add_subcommand("dot", "print the graph in Graphviz DOT");
  add_common(dot, dot_o);
  CommonOptions keys_o;
  auto* keysc = graph->add_subcommand("keys", "print every node's cache key");
  add_common(keysc, keys_o);

  // cache
  auto* cache = app.add_subcommand("cache", "inspect or clean a cache folder");
  cache->require_subcommand(1);
  std::string cache_dir = ".patina-cache";
  std::string max_size = "2G";
  int grace_s = 60;
  for (auto* c : {cache->add_subcommand("ls", "list entries"), cache->add_subcommand("size", "total size"),
                  cache->add_subcommand("clear", "remove every entry"),
                  cache->add_subcommand("gc", "remove stale temporaries and least recently used entries"),
                  cache->add_subcommand("verify", "check every entry's checksum; damaged entries are removed (exit 1)")}) {
    c->add_option("--cache-dir", cache_dir, "cache folder (default: ./.patina-cache)");
    if (c->get_name() == "gc") {
      c->add_option("--max-size", max_size, "keep at most this much (e.g. 500M, 2G)");
      c->add_option("--grace", grace_s, "keep entries used less than this many seconds ago (default 60)")
          ->check(CLI::NonNegativeNumber);
    }
  }

  add_viewer_commands(app, registry);
  add_edit_command(app, registry);
  add_collection_commands(app, registry);

  try {
    app.parse(argc, argv);  // view and render run as callbacks in here
    if (*run) return run_command(registry, run_o, out_dir, with_renders);
    if (*nodes) {
      if (nodes_json) std::printf("%s\n", registry.catalogue_json().dump(2).c_str());
      else if (nodes_md) std::printf("%s", registry.catalogue_markdown().c_str());
      else std::printf("%s", registry.catalogue_text(node_type).c_str());
      return 0;
    }
    if (*exp) {
      Graph g = load(exp_o, registry);
      auto [id, port] = resolve_node_port(g, registry, exp_node, fs::path(exp_file).extension().string());
      Cache c(cache_dir_for(exp_o));
      Executor ex(registry, c);
      auto eo = exec_options(exp_o);
      eo.summary = false;
      eo.targets = {id};
      for (const auto& [p, w] : g.node(id)->in)
        if (!w.from_input) eo.targets.push_back(w.node);
      RunReport rep = ex.run(g, eo);
      export_value_with_context(*rep.values.at(id).at(port), producer_inputs(g, rep, id), exp_file, registry);
      std::printf("wrote %s\n", exp_file.c_str());
      return 0;
    }
    if (*dot) {
      std::printf("%s", load(dot_o, registry).to_dot().c_str());
      return 0;
    }
    if (*keysc) {
      Graph g = load(keys_o, registry);
      Cache c(cache_dir_for(keys_o));
      for (const auto& [id, k] : Executor(registry, c).keys(g)) std::printf("%s %s\n", k.hex().c_str(), id.c_str());
      return 0;
    }
    if (*cache) return cache_command(*cache, cache_dir, max_size, grace_s);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
