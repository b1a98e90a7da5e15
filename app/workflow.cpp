// `patina workflow MANIFEST`: a collection manifest (docs/collections.md) checked and expanded
// into one `patina run` job per (scan, graph, sweep point), as JSON for workflow/Snakefile or
// as a table for people.
#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "app/collection.h"
#include "framework/errors.h"
#include "framework/graph.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace patina::app {

namespace {

//! Job memory when the manifest does not give `mem_mb`: a base for the program and its
//! libraries plus a multiple of the scan file's size (bench/RESULTS.md, "Collections": peak
//! RSS of the shipped graphs on the meshes in data/).
constexpr long long kBaseMemMb = 512;
constexpr long long kMemMbPerScanMb = 384;
constexpr long long kDefaultRuntimeMin = 60;

struct Resources {
  std::optional<int> threads;
  std::optional<long long> mem_mb;
  std::optional<long long> runtime_min;
};

//! An override with the place it was written (for error messages).
struct Set {
  std::string key, value, where;
  bool every_graph = true;  //!< false: applies to the graphs that have the node (manifest- and scan-level)
};
struct Input {
  std::string name;
  fs::path path;
  std::string where;
};
struct Axis {
  std::string key;
  std::vector<std::string> values;
  std::string where;
  bool every_graph = true;
};

struct GraphEntry {
  std::string name, where;
  fs::path file;
  std::string input;  //!< the graph input a scan binds to
  std::vector<Set> sets;
  std::vector<Input> inputs;
  std::vector<Axis> sweep;
  Resources res;
  Graph graph;
};

struct ScanEntry {
  std::string name, where;
  fs::path file;
  std::vector<Set> sets;
  std::vector<Input> inputs;
  Resources res;
};

class ManifestReader {
 public:
  ManifestReader(const fs::path& file, const Registry& registry)
      : file_(file.string()), dir_(fs::absolute(file).lexically_normal().parent_path()), registry_(registry) {}

  std::string at(const YAML::Node& n) const {
    auto m = n.Mark();
    if (m.is_null()) return file_;
    return file_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const { throw ConfigError(at(n) + ": " + what); }

  void check_keys(const YAML::Node& map, const std::string& what, const std::vector<std::string>& known) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      std::string list;
      for (const auto& x : known) list += (list.empty() ? "" : ", ") + x;
      fail(kv.first, "unknown key '" + k + "' in " + what + " (keys: " + list + ")");
    }
  }

  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a single value (a string or a number), not a list or a mapping");
    return n.Scalar();
  }

  //! A parameter value as `--set` text: scalars as written, lists and mappings as JSON-like
  //! flow YAML (what `--set` parses).
  std::string value_text(const YAML::Node& n) const {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsNull()) return "null";
    YAML::Emitter e;
    e << YAML::Flow << YAML::DoubleQuoted << n;
    return e.c_str();
  }

  fs::path path(const YAML::Node& n, const std::string& what) const {
    std::string s = scalar(n, what);
    if (s.empty()) fail(n, what + " is empty; give a file path (relative to the manifest's folder)");
    fs::path p = s;
    if (p.is_relative()) p = dir_ / p;
    return p.lexically_normal();
  }

  fs::path existing_file(const YAML::Node& n, const std::string& what) const {
    fs::path p = path(n, what);
    std::error_code ec;
    if (!fs::exists(p, ec))
      fail(n, what + " '" + n.Scalar() + "': no such file (" + p.string() + "); paths are relative to the manifest's folder");
    if (!fs::is_regular_file(p, ec)) fail(n, what + " '" + n.Scalar() + "' is not a regular file (a folder?)");
    return p;
  }

  long long positive(const YAML::Node& n, const std::string& what, long long max) const {
    const std::string s = scalar(n, what);
    long long v = 0;
    std::size_t pos = 0;
    try {
      v = std::stoll(s, &pos);
    } catch (...) {
      pos = 0;
    }
    if (pos != s.size() || s.empty() || v < 1 || v > max)
      fail(n, what + " '" + s + "': expected a whole number from 1 to " + std::to_string(max));
    return v;
  }

  Resources resources(const YAML::Node& n) const {
    Resources r;
    if (!n) return r;
    if (!n.IsMap()) fail(n, "resources: expected a mapping like {threads: 2, mem_mb: 4000, runtime: 60}");
    check_keys(n, "resources", {"threads", "mem_mb", "runtime"});
    if (n["threads"]) r.threads = int(positive(n["threads"], "resources: threads", 1024));
    if (n["mem_mb"]) r.mem_mb = positive(n["mem_mb"], "resources: mem_mb", 1ll << 30);
    if (n["runtime"]) r.runtime_min = positive(n["runtime"], "resources: runtime (minutes)", 1000000);
    return r;
  }

  std::vector<Set> sets(const YAML::Node& n) const {
    std::vector<Set> out;
    if (!n) return out;
    if (!n.IsMap()) fail(n, "set: expected a mapping of NODE.PARAM: VALUE, e.g. {surface.levels: 3}");
    for (const auto& kv : n) {
      const std::string key = scalar(kv.first, "a set: key");
      if (key.find('.') == std::string::npos || key.front() == '.' || key.back() == '.')
        fail(kv.first, "set: key '" + key + "' is not NODE.PARAM (e.g. surface.levels)");
      out.push_back({key, value_text(kv.second), at(kv.first)});
    }
    return out;
  }

  std::vector<Input> inputs(const YAML::Node& n) const {
    std::vector<Input> out;
    if (!n) return out;
    if (!n.IsMap()) fail(n, "inputs: expected a mapping of INPUT: FILE, e.g. {texture: scans/bust.png}");
    for (const auto& kv : n) {
      const std::string name = scalar(kv.first, "an inputs: key");
      out.push_back({name, existing_file(kv.second, "inputs: " + name), at(kv.first)});
    }
    return out;
  }

  std::vector<Axis> sweep(const YAML::Node& n) const {
    std::vector<Axis> out;
    if (!n) return out;
    if (!n.IsMap()) fail(n, "sweep: expected a mapping of NODE.PARAM: [VALUES], e.g. {surface.levels: [3, 4]}");
    for (const auto& kv : n) {
      Axis a{scalar(kv.first, "a sweep: key"), {}, at(kv.first)};
      if (a.key.find('.') == std::string::npos)
        fail(kv.first, "sweep: key '" + a.key + "' is not NODE.PARAM (e.g. surface.levels)");
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        fail(kv.second, "sweep: " + a.key + ": expected a non-empty list of values, e.g. [3, 4]");
      std::set<std::string> seen;
      for (const auto& v : kv.second) {
        std::string t = scalar(v, "a sweep value of " + a.key);
        if (!seen.insert(t).second) fail(v, "sweep: " + a.key + ": the value '" + t + "' is listed twice");
        a.values.push_back(t);
      }
      out.push_back(std::move(a));
    }
    return out;
  }

  std::string name_of(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    if (s.empty() || s == "." || s == ".." ||
        !std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.' || c == '+'; }))
      fail(n, what + " '" + s + "': use letters, digits and . _ - + (it names a folder)");
    return s;
  }

  const std::string& file() const { return file_; }
  const fs::path& dir() const { return dir_; }
  const Registry& registry() const { return registry_; }

 private:
  std::string file_;
  fs::path dir_;
  const Registry& registry_;
};

//! A file name made safe as one folder name: letters, digits and . _ - + (others become _).
std::string folder_name(const std::string& s) {
  std::string o = s;
  for (char& c : o)
    if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.' || c == '+' || c == '=' || c == ','))
      c = '_';
  if (o.empty() || o == "." || o == "..") o = "_" + o;
  return o;
}

bool has_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

//! The regular files a pattern matches (POSIX glob, sorted); folders are left out.
std::vector<fs::path> glob_files(const fs::path& pattern) {
  glob_t g{};
  std::vector<fs::path> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) {
      std::error_code ec;
      if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
    }
  ::globfree(&g);
  return out;
}

long long default_mem_mb(const fs::path& scan) {
  std::error_code ec;
  const double mb = double(fs::file_size(scan, ec)) / (1024.0 * 1024.0);
  const long long m = kBaseMemMb + (long long)std::ceil(mb * double(kMemMbPerScanMb));
  return (m + 63) / 64 * 64;
}

// manifest- and scan-level overrides and axes apply to the graphs that have the node
template <class V>
V for_graphs_with_node(V v) {
  for (auto& x : v) x.every_graph = false;
  return v;
}

std::string node_of(const std::string& key) { return key.substr(0, key.find('.')); }

// the manifest's `graphs:` (graph_keys: the YAML key of each, for messages)
std::vector<GraphEntry> manifest_graphs(const ManifestReader& r, YAML::Node root, const std::string& default_input,
                                        std::vector<YAML::Node>& graph_keys) {
  std::vector<GraphEntry> graphs;
  const YAML::Node gn = root["graphs"];
  if (!gn.IsMap() || gn.size() == 0)
    r.fail(gn, "graphs: expected a mapping of NAME: graph file, e.g. {shape: ../graphs/shape.yaml}");
  for (const auto& kv : gn) {
    GraphEntry g;
    g.name = r.name_of(kv.first, "graph name");
    g.where = r.at(kv.first);
    for (const auto& other : graphs)
      if (other.name == g.name) r.fail(kv.first, "the graph name '" + g.name + "' is used twice (also at " + other.where + ")");
    g.input = default_input;
    const YAML::Node v = kv.second;
    if (v.IsMap()) {
      r.check_keys(v, "graph '" + g.name + "'", {"graph", "input", "set", "inputs", "sweep", "resources"});
      if (!v["graph"]) r.fail(v, "graph '" + g.name + "': no `graph:` (the graph file)");
      g.file = r.existing_file(v["graph"], "graph '" + g.name + "'");
      if (v["input"]) g.input = r.scalar(v["input"], "input");
      g.sets = r.sets(v["set"]);
      g.inputs = r.inputs(v["inputs"]);
      g.sweep = r.sweep(v["sweep"]);
      g.res = r.resources(v["resources"]);
    } else {
      g.file = r.existing_file(v, "graph '" + g.name + "'");
    }
    graph_keys.push_back(kv.first);
    graphs.push_back(std::move(g));
  }
  return graphs;
}

// the manifest's `scans:`, globs expanded, each with its name
std::vector<ScanEntry> manifest_scans(const ManifestReader& r, YAML::Node root) {
  std::vector<ScanEntry> scans;
  const YAML::Node sn = root["scans"];
  if (!sn.IsSequence() || sn.size() == 0)
    r.fail(sn, "scans: expected a list of mesh files or globs, e.g. [scans/*.ply, {path: bust.obj, set: {...}}]");
  std::map<std::string, std::string> name_where;
  for (const auto& item : sn) {
    YAML::Node pn = item;
    ScanEntry proto;
    std::optional<std::string> name;
    if (item.IsMap()) {
      r.check_keys(item, "a scan", {"path", "name", "set", "inputs", "resources"});
      if (!item["path"]) r.fail(item, "a scan needs `path:` (a mesh file or a glob)");
      pn.reset(item["path"]);  // rebinds (operator= would write into item)
      if (item["name"]) name = r.name_of(item["name"], "scan name");
      proto.sets = for_graphs_with_node(r.sets(item["set"]));
      proto.inputs = r.inputs(item["inputs"]);
      proto.res = r.resources(item["resources"]);
    }
    const std::string text = r.scalar(pn, "a scan path");
    std::vector<fs::path> files;
    if (has_glob(text)) {
      files = glob_files(r.path(pn, "a scan glob"));
      if (files.empty()) r.fail(pn, "the glob '" + text + "' matches no file (relative to " + r.dir().string() + ")");
      if (name && files.size() > 1)
        r.fail(item["name"], "`name:` with a glob matching " + std::to_string(files.size()) +
                                 " files; a name is for one scan (drop it: each file is named by its stem)");
    } else {
      files.push_back(r.existing_file(pn, "scan"));
    }
    for (const auto& f : files) {
      ScanEntry s = proto;
      s.file = f;
      s.where = r.at(pn);
      s.name = name ? *name : folder_name(f.stem().string());
      auto [it, fresh] = name_where.emplace(s.name, s.where);
      if (!fresh)
        r.fail(pn, "two scans are named '" + s.name + "' (" + f.filename().string() + " here and one at " + it->second +
                       "); give one a `name:`");
      scans.push_back(std::move(s));
    }
  }
  return scans;
}

// each graph loaded with the first scan (and the graph's own inputs) in place of its
// default inputs, which need not exist
void load_graphs(const ManifestReader& r, const Registry& registry, std::vector<GraphEntry>& graphs,
                 const std::vector<YAML::Node>& graph_keys, const std::vector<ScanEntry>& scans) {
  for (std::size_t gi = 0; gi < graphs.size(); ++gi) {
    GraphEntry& g = graphs[gi];
    GraphOverrides ov;
    ov.inputs.push_back(g.input + "=" + scans.front().file.string());
    for (const auto& in : g.inputs) ov.inputs.push_back(in.name + "=" + in.path.string());
    try {
      g.graph = load_graph(g.file, registry, ov);
    } catch (const ConfigError& e) {
      // an input name the graph does not have: said in the manifest's terms when the graph
      // loads without the overrides
      std::optional<Graph> plain;
      try {
        plain = load_graph(g.file, registry);
      } catch (const ConfigError&) {
      }
      auto inputs_of = [](const Graph& x) {
        std::string list;
        for (const auto& in : x.inputs) list += (list.empty() ? "" : ", ") + in.name;
        return list;
      };
      if (plain && !plain->input(g.input))
        r.fail(graph_keys[gi], "graph '" + g.name + "' has no input '" + g.input + "' for the scans (its inputs: " +
                                   inputs_of(*plain) + "); say which with `input:`");
      for (const auto& in : g.inputs)
        if (plain && !plain->input(in.name))
          throw ConfigError(in.where + ": inputs: graph '" + g.name + "' has no input '" + in.name + "' (its inputs: " +
                            inputs_of(*plain) + ")");
      throw ConfigError(g.where + ": graph '" + g.name + "' does not load: " + e.what());
    }
    if (g.graph.sweep)
      r.fail(graph_keys[gi], "graph '" + g.name + "' (" + g.file.filename().string() +
                                 ") has its own `sweep:` section; a collection runs one variant per job: move the axes "
                                 "into the manifest's `sweep:` (or use a graph without one)");
  }
}

// every override and input of the manifest and its scans names a node or input some graph has
void check_override_targets(const std::vector<GraphEntry>& graphs, const std::vector<ScanEntry>& scans,
                            const std::vector<Set>& top_sets, const std::vector<Axis>& top_sweep) {
  auto check_some_graph_has = [&](const std::string& key, const std::string& where) {
    for (const auto& g : graphs)
      if (g.graph.node(node_of(key))) return;
    std::string list;
    for (const auto& g : graphs) list += (list.empty() ? "" : ", ") + g.name;
    throw ConfigError(where + ": " + key + ": no graph of the collection (" + list + ") has a node '" + node_of(key) +
                      "'; check the node id against the graph files");
  };
  for (const auto& x : top_sets) check_some_graph_has(x.key, x.where);
  for (const auto& a : top_sweep) check_some_graph_has(a.key, a.where);
  for (const auto& sc : scans) {
    for (const auto& x : sc.sets) check_some_graph_has(x.key, x.where);
    for (const auto& in : sc.inputs)
      if (std::none_of(graphs.begin(), graphs.end(), [&](const GraphEntry& g) { return g.graph.input(in.name); }))
        throw ConfigError(in.where + ": inputs: no graph of the collection has an input '" + in.name +
                          "'; check the name against the graphs' `inputs:`");
  }
}

// the jobs: scans outermost, then graphs, then sweep points (row-major, file order)
void add_jobs(Collection& c, const Registry& registry, const std::vector<GraphEntry>& graphs,
             const std::vector<ScanEntry>& scans, const std::vector<Set>& top_sets, const std::vector<Axis>& top_sweep,
             const Resources& top_res) {
  std::set<std::string> job_ids;
  for (const auto& s : scans)
    for (const auto& g : graphs) {
      std::vector<Axis> axes;
      for (const auto& a : top_sweep)
        if (g.graph.node(node_of(a.key))) axes.push_back(a);
      for (const auto& a : g.sweep) {
        auto it = std::find_if(axes.begin(), axes.end(), [&](const Axis& x) { return x.key == a.key; });
        if (it != axes.end()) *it = a;
        else axes.push_back(a);
      }
      std::size_t n_points = 1;
      for (const auto& a : axes) n_points *= a.values.size();
      for (std::size_t p = 0; p < n_points; ++p) {
        CollectionJob j;
        j.scan = s.name;
        j.graph = g.name;
        j.graph_file = g.file;
        std::vector<Set> sets = top_sets;
        sets.insert(sets.end(), g.sets.begin(), g.sets.end());
        sets.insert(sets.end(), s.sets.begin(), s.sets.end());
        std::size_t rest = p;
        std::vector<std::size_t> idx(axes.size());
        for (std::size_t a = axes.size(); a-- > 0;) {
          idx[a] = rest % axes[a].values.size();
          rest /= axes[a].values.size();
        }
        std::string point;
        for (std::size_t a = 0; a < axes.size(); ++a) {
          const std::string& v = axes[a].values[idx[a]];
          j.point.emplace_back(axes[a].key, v);
          sets.push_back({axes[a].key, v, axes[a].where});
          point += (point.empty() ? "" : ",") + axes[a].key + "=" + v;
        }
        j.id = s.name + "/" + g.name + (point.empty() ? "" : "/" + folder_name(point));
        if (!job_ids.insert(j.id).second)
          throw ConfigError((axes.empty() ? s.where : axes.back().where) +
                            ": two sweep points of " + s.name + "/" + g.name + " make the folder name '" + j.id +
                                "' (values that differ only in characters a folder name cannot hold); change one");
        j.dir = c.out / "runs" / j.id;
        // later overrides of one key replace earlier ones (scan over graph over manifest)
        Graph check = g.graph;
        for (const auto& x : sets) {
          if (!x.every_graph && !check.node(node_of(x.key))) continue;
          const std::string assignment = x.key + "=" + x.value;
          try {
            apply_set(check, registry, assignment, x.where + ": set");
          } catch (const ConfigError& e) {
            throw ConfigError(std::string(e.what()) + " (in job " + j.id + ")");
          }
          auto it = std::find_if(j.sets.begin(), j.sets.end(),
                                 [&](const std::string& y) { return y.rfind(x.key + "=", 0) == 0; });
          if (it != j.sets.end()) j.sets.erase(it);
          j.sets.push_back(assignment);
        }
        j.inputs.emplace_back(g.input, s.file);
        for (const auto* ins : {&g.inputs, &s.inputs})
          for (const auto& in : *ins) {
            if (ins == &s.inputs && !check.input(in.name)) continue;  // a scan's: graphs that have it
            if (!check.input(in.name)) {
              std::string list;
              for (const auto& gi : check.inputs) list += (list.empty() ? "" : ", ") + gi.name;
              throw ConfigError(in.where + ": inputs: graph '" + g.name + "' has no input '" + in.name +
                                "' (its inputs: " + list + ")");
            }
            if (in.name == g.input)
              throw ConfigError(in.where + ": inputs: '" + in.name + "' is the input the scans bind to; give another input");
            auto it = std::find_if(j.inputs.begin(), j.inputs.end(), [&](const auto& y) { return y.first == in.name; });
            if (it != j.inputs.end()) it->second = in.path;
            else j.inputs.emplace_back(in.name, in.path);
          }
        Resources res = top_res;
        for (const Resources* o : {&g.res, &s.res}) {
          if (o->threads) res.threads = o->threads;
          if (o->mem_mb) res.mem_mb = o->mem_mb;
          if (o->runtime_min) res.runtime_min = o->runtime_min;
        }
        j.threads = res.threads.value_or(1);
        j.mem_mb = res.mem_mb.value_or(default_mem_mb(s.file));
        j.runtime_min = res.runtime_min.value_or(kDefaultRuntimeMin);
        c.jobs.push_back(std::move(j));
      }
    }
}

}  // namespace

Collection load_collection(const fs::path& manifest, const Registry& registry, const std::string& out_arg,
                           const std::string& cache_arg) {
  ManifestReader r(manifest, registry);
  const std::string file = manifest.string();
  std::error_code ec;
  if (!fs::exists(manifest, ec)) throw ConfigError(file + ": no such manifest file");
  if (!fs::is_regular_file(manifest, ec))
    throw ConfigError(file + ":1:1: not a regular file (a folder?); give a collection manifest (YAML)");
  // a manifest is a few KB of YAML; anything this large is the wrong file
  if (fs::file_size(manifest, ec) > (16u << 20))
    throw ConfigError(file + ":1:1: the manifest is larger than 16 MB; a manifest is YAML text of a few KB: is this the right file?");
  YAML::Node root;
  try {
    std::ifstream in(manifest, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    if (text.find('\0') != std::string::npos)
      throw ConfigError(file + ":1:1: NUL byte in the manifest; a manifest is UTF-8 YAML text (is this a binary file?)");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap())
    throw ConfigError(file + ":1:1: a collection manifest is a YAML mapping with `scans:` and `graphs:` (docs/collections.md)");
  r.check_keys(root, "the manifest", {"description", "scans", "graphs", "input", "set", "sweep", "resources", "cache", "out"});
  if (!root["scans"]) throw ConfigError(file + ":1:1: the manifest has no `scans:` (a list of mesh files or globs)");
  if (!root["graphs"]) throw ConfigError(file + ":1:1: the manifest has no `graphs:` (a mapping of NAME: graph file)");

  Collection c;
  c.manifest = fs::absolute(manifest).lexically_normal();
  if (!out_arg.empty()) c.out = fs::absolute(out_arg).lexically_normal();
  else if (root["out"]) c.out = r.path(root["out"], "out");
  else c.out = (fs::absolute("out") / manifest.stem()).lexically_normal();
  if (!cache_arg.empty()) c.cache = fs::absolute(cache_arg).lexically_normal();
  else if (root["cache"]) c.cache = r.path(root["cache"], "cache");
  else c.cache = r.dir() / ".patina-cache";

  const std::string default_input = root["input"] ? r.scalar(root["input"], "input") : "mesh";
  const auto top_sets = for_graphs_with_node(r.sets(root["set"]));
  const auto top_sweep = for_graphs_with_node(r.sweep(root["sweep"]));
  const Resources top_res = r.resources(root["resources"]);

  std::vector<YAML::Node> graph_keys;
  std::vector<GraphEntry> graphs = manifest_graphs(r, root, default_input, graph_keys);
  const std::vector<ScanEntry> scans = manifest_scans(r, root);
  load_graphs(r, registry, graphs, graph_keys, scans);
  check_override_targets(graphs, scans, top_sets, top_sweep);
  add_jobs(c, registry, graphs, scans, top_sets, top_sweep, top_res);
  return c;
}

json collection_json(const Collection& c) {
  json j;
  j["manifest"] = c.manifest.string();
  j["out"] = c.out.string();
  j["cache"] = c.cache.string();
  j["table"] = {{"csv", (c.out / "collection.csv").string()},
                {"html", (c.out / "collection.html").string()},
                {"json", (c.out / "collection.json").string()}};
  j["jobs"] = json::array();
  for (const auto& job : c.jobs) {
    json args = json::array({"run", job.graph_file.string()});
    json files = json::object({{"graph", job.graph_file.string()}});
    for (const auto& [name, p] : job.inputs) {
      args.push_back("--input");
      args.push_back(name + "=" + p.string());
      files[name] = p.string();
    }
    for (const auto& s : job.sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    args.push_back("--cache-dir");
    args.push_back(c.cache.string());
    json point = json::object();
    for (const auto& [k, v] : job.point) point[k] = v;
    j["jobs"].push_back({{"id", job.id},
                         {"scan", job.scan},
                         {"graph", job.graph},
                         {"point", point},
                         {"dir", job.dir.string()},
                         {"inputs", files},
                         {"args", args},
                         {"threads", job.threads},
                         {"mem_mb", job.mem_mb},
                         {"runtime", job.runtime_min}});
  }
  return j;
}

namespace {

//! workflow/Snakefile of the source tree this program was built from, when it is there.
fs::path shipped_snakefile() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  for (const fs::path& p : {exe.parent_path().parent_path() / "workflow" / "Snakefile",
                            exe.parent_path().parent_path() / "share" / "patina" / "workflow" / "Snakefile"})
    if (fs::is_regular_file(p, ec)) return p.lexically_normal();
  return {};
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._/=,+-:@") ==
                        std::string::npos)
    return s;
  std::string o = "'";
  for (char ch : s) o += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return o + "'";
}

}  // namespace

void add_collect_command(CLI::App& app);

void add_collection_commands(CLI::App& app, const Registry& registry) {
  struct Args {
    std::string manifest, out, cache;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* wf = app.add_subcommand("workflow",
                                "check a collection manifest and print its jobs (one `patina run` per scan, graph and "
                                "sweep point) for workflow/Snakefile");
  wf->add_option("manifest", a->manifest, "collection manifest (YAML, docs/collections.md)")->required();
  wf->add_option("--out", a->out, "results folder (default: the manifest's `out:`, else out/<manifest name>)");
  wf->add_option("--cache-dir", a->cache, "shared cache folder (default: the manifest's `cache:`, else .patina-cache next to it)");
  wf->add_flag("--json", a->json, "print the expanded workflow as JSON (what workflow/Snakefile reads)");
  wf->callback([a, &registry] {
    Collection c = load_collection(a->manifest, registry, a->out, a->cache);
    if (a->json) {
      std::printf("%s\n", collection_json(c).dump(2).c_str());
      return;
    }
    std::printf("%zu jobs; results in %s, shared cache %s\n", c.jobs.size(), c.out.string().c_str(),
                c.cache.string().c_str());
    std::printf("%-48s %7s %8s %8s\n", "job", "threads", "mem_mb", "minutes");
    for (const auto& j : c.jobs)
      std::printf("%-48s %7d %8lld %8lld\n", j.id.c_str(), j.threads, j.mem_mb, j.runtime_min);
    const fs::path sf = shipped_snakefile();
    const std::string s = sf.empty() ? std::string("workflow/Snakefile") : sf.string();
    std::string cfg = "manifest=" + shell_quote(c.manifest.string());
    if (!a->out.empty()) cfg += " out=" + shell_quote(c.out.string());
    if (!a->cache.empty()) cfg += " cache=" + shell_quote(c.cache.string());
    std::printf("\nrun it on this machine:  snakemake -s %s --config %s --cores 2\n", shell_quote(s).c_str(), cfg.c_str());
    std::printf("on a Slurm cluster:      snakemake -s %s --config %s --profile %s\n", shell_quote(s).c_str(),
                cfg.c_str(), shell_quote((sf.empty() ? fs::path("workflow") : sf.parent_path()).string() + "/slurm").c_str());
  });
  add_collect_command(app);
}

}  // namespace patina::app
