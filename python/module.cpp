// The `patina` Python module's C++ part, `patina._patina` (docs/python.md): graphs loaded and
// run by the same framework functions as the CLI (load_graph with GraphOverrides, Executor,
// the default cache folder), node kernels called through their registered NodeSpec, values as
// NumPy arrays (python/values.cpp). Runs and node calls compute on a worker thread without the
// GIL; the calling thread polls Python's signal handlers, so Ctrl-C raises KeyboardInterrupt at
// once and cancels what has not started (ExecOptions::cancel).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "framework/allocator.h"
#include "framework/cache.h"
#include "framework/errors.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "framework/hash.h"
#include "framework/registry.h"
#include "framework/report.h"
#include "nodes/geometry/types.h"
#include "nodes/io/image_io.h"
#include "nodes/register.h"
#include "python/values.h"

namespace fs = std::filesystem;

namespace patina::py {
namespace {

//! One registry for the process, never destroyed: a run cancelled by Ctrl-C may still be
//! finishing its current node on its thread while the interpreter shuts down.
const Registry& registry() {
  static const Registry* r = [] {
    auto* reg = new Registry;
    register_all(*reg);
    return reg;
  }();
  return *r;
}

// --- interruptible work ------------------------------------------------------------------

struct Job {
  std::function<void()> fn;
  std::atomic<bool> cancel{false};
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr error;
};

std::mutex g_abandoned_m;
std::vector<std::thread>* g_abandoned = new std::vector<std::thread>;  // never destroyed, see registry()

//! Waits (without the GIL) for cancelled jobs still finishing their current node.
void join_cancelled() {
  std::vector<std::thread> ts;
  {
    std::lock_guard lock(g_abandoned_m);
    ts.swap(*g_abandoned);
  }
  pb::gil_scoped_release nogil;
  for (auto& t : ts) t.join();
}

//! Runs job->fn on a worker thread; the caller waits without the GIL and checks for signals every
//! 50 ms. On a signal whose handler raised (Ctrl-C: KeyboardInterrupt) the job is cancelled, its
//! thread left to finish the node it computes, and the Python exception propagates at once.
void run_job(const std::shared_ptr<Job>& job) {
  join_cancelled();
  std::thread worker([job] {
    try {
      job->fn();
    } catch (...) {
      job->error = std::current_exception();
    }
    {
      std::lock_guard lock(job->m);
      job->done = true;
    }
    job->cv.notify_all();
  });
  bool interrupted = false;
  {
    pb::gil_scoped_release nogil;
    std::unique_lock lock(job->m);
    while (!job->done && !interrupted) {
      job->cv.wait_for(lock, std::chrono::milliseconds(50));
      if (job->done) break;
      lock.unlock();
      {
        pb::gil_scoped_acquire gil;
        interrupted = PyErr_CheckSignals() != 0;
      }
      lock.lock();
    }
  }
  if (interrupted) {
    job->cancel = true;
    std::lock_guard lock(g_abandoned_m);
    g_abandoned->push_back(std::move(worker));
    throw pb::error_already_set();
  }
  worker.join();
  if (job->error) std::rethrow_exception(job->error);
}

// --- graphs ------------------------------------------------------------------------------

struct PyGraph {
  Graph graph;
};

//! A temporary folder for the files written for Python values given where a file is taken.
struct Staging {
  fs::path dir;
  Staging() = default;
  Staging(const Staging&) = delete;
  ~Staging() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

//! What a run leaves: the report, and what is needed to load values it did not decode.
struct RunState {
  Graph graph;
  std::unique_ptr<Cache> cache;
  RunReport report;
  std::map<std::string, NodeOutputs> loaded;  //!< hits decoded on access
  Staging staging;
};

struct PyResult {
  std::shared_ptr<RunState> s;
};

//! A Python value given as a graph input: a path, or a mesh / image written to a file (a graph
//! input is a file, keyed by its content; docs/python.md, "Inputs").
std::string input_path(const std::string& name, const pb::handle& v, Staging& st) {
  if (pb::isinstance<pb::str>(v) || pb::hasattr(v, "__fspath__")) return pb::str(pb::module_::import("os").attr("fspath")(v));
  ValuePtr value = unwrap(v, "inputs['" + name + "']");
  if (st.dir.empty()) {
    st.dir = fs::temp_directory_path() / ("patina-py-inputs-" + std::to_string(::getpid()) + "-" +
                                          std::to_string(std::uintptr_t(&st)));
    fs::create_directories(st.dir);
  }
  if (value->type_name() == TriMesh::kTypeName) {
    fs::path p = st.dir / (name + ".ply");
    write_mesh(static_cast<const TriMesh&>(*value), p.string());
    return p.string();
  }
  if (value->type_name() == Image::kTypeName) {
    fs::path p = st.dir / (name + ".tif");
    save_image(static_cast<const Image&>(*value), p.string());
    return p.string();
  }
  throw pb::type_error("inputs['" + name + "']: a graph input is a file; give a path, a TriMesh or an Image, not a " +
                       std::string(value->type_name()));
}

//! "node.param" = value as the text --set takes (strings as they are, the rest as JSON).
std::string set_text(const pb::handle& v) {
  if (pb::isinstance<pb::str>(v)) return v.cast<std::string>();
  return python_to_json(v).dump();
}

pb::object run_graph(const PyGraph& g, const pb::object& inputs, const pb::object& sets, const pb::object& cache_dir,
                     bool no_cache, int threads, const std::vector<std::string>& targets, const pb::object& out_dir,
                     bool progress, double node_timeout) {
  auto st = std::make_shared<RunState>();
  GraphOverrides ov;
  if (!inputs.is_none())
    for (auto [k, v] : inputs.cast<pb::dict>()) {
      const std::string name = pb::str(k);
      ov.inputs.push_back(name + "=" + input_path(name, v, st->staging));
    }
  if (!sets.is_none())
    for (auto [k, v] : sets.cast<pb::dict>()) ov.sets.push_back(std::string(pb::str(k)) + "=" + set_text(v));
  if (!g.graph.file.empty()) {
    // the CLI's path: the file loaded again with the overrides (`patina run --input --set`)
    st->graph = load_graph(g.graph.file, registry(), ov);
  } else {
    // a graph from text has no file to read again: the overrides go onto the loaded graph
    st->graph = g.graph;
    for (const auto& a : ov.inputs) {
      const auto eq = a.find('=');
      auto it = std::find_if(st->graph.inputs.begin(), st->graph.inputs.end(),
                             [&](const GraphInput& in) { return in.name == a.substr(0, eq); });
      if (it == st->graph.inputs.end())
        throw ConfigError("inputs: the graph has no input named '" + a.substr(0, eq) + "'");
      it->path = fs::absolute(a.substr(eq + 1));
    }
    for (const auto& a : ov.sets) apply_set(st->graph, registry(), a, "set");
  }
  fs::path dir = no_cache ? fs::path()
                 : cache_dir.is_none() ? (st->graph.file.empty() ? fs::absolute(".patina-cache") : default_cache_dir(st->graph.file))
                                       : fs::absolute(fs::path(std::string(pb::str(cache_dir))));
  st->cache = std::make_unique<Cache>(dir);
  ExecOptions eo;
  eo.threads = threads;
  eo.progress = progress;
  eo.summary = progress;
  eo.throw_on_failure = false;
  eo.metrics_only_for_reports = true;  // as `patina run`: other values of hits are decoded on access
  eo.targets = targets;
  eo.node_timeout = node_timeout;
  eo.out_dir = out_dir.is_none() ? fs::absolute("out") / st->graph.file.stem()
                                 : fs::absolute(fs::path(std::string(pb::str(out_dir))));
  auto job = std::make_shared<Job>();
  eo.cancel = &job->cancel;
  job->fn = [st, eo] {
    Executor ex(registry(), *st->cache);
    st->report = ex.run(st->graph, eo);
  };
  run_job(job);
  for (const auto& n : st->report.nodes)
    if (n.status == NodeStatus::Failed) {
      const std::string msg = "node '" + n.id + "' (" + n.type + ") failed: " + n.error;
      if (n.bad_input) throw InvalidInput(msg);
      throw GraphError(msg);
    }
  return pb::cast(PyResult{st});
}

pb::object result_get(const PyResult& r, const std::string& spec) {
  auto& s = *r.s;
  const std::string where = "result['" + spec + "']";
  auto [id, port] = resolve_node_port(s.graph, registry(), spec, "", where);
  const NodeRun* n = s.report.node(id);
  if (!n) throw pb::key_error(where + ": node '" + id + "' was not run (not among the targets' ancestors)");
  if (n->status == NodeStatus::Skipped || n->status == NodeStatus::Failed)
    throw GraphError(where + ": node '" + id + "' " + to_string(n->status) + ": " + n->error);
  auto it = s.report.values.find(id);
  if (it != s.report.values.end() && it->second.count(port)) return wrap(it->second.at(port));
  auto lt = s.loaded.find(id);
  if (lt == s.loaded.end()) {
    std::string warning;
    std::optional<NodeOutputs> v;
    {
      pb::gil_scoped_release nogil;
      v = s.cache->load(n->key, registry(), &warning);
    }
    if (!v)
      throw IoError(where + ": the cache entry of node '" + id + "' is gone" + (warning.empty() ? "" : " (" + warning + ")") +
                    "; run the graph again");
    lt = s.loaded.emplace(id, std::move(*v)).first;
  }
  return wrap(lt->second.at(port));
}

pb::list result_nodes(const PyResult& r) {
  pb::list l;
  for (const auto& n : r.s->report.nodes) {
    pb::dict d;
    d["id"] = n.id;
    d["type"] = n.type;
    d["status"] = to_string(n.status);
    d["seconds"] = n.seconds;
    d["key"] = n.key.hex();
    d["error"] = n.error;
    d["warning"] = n.warning;
    l.append(d);
  }
  return l;
}

// --- node calls --------------------------------------------------------------------------

class CallContext : public Context {
 public:
  CallContext(std::string id, const std::atomic<bool>* cancel) : id_(std::move(id)), cancel_(cancel) {}
  const std::string& node_id() const override { return id_; }
  void progress(double) override {}
  void log(const std::string&) override {}
  bool cancelled() const override { return cancel_->load(); }
  fs::path output_dir() const override { return fs::current_path(); }

 private:
  std::string id_;
  const std::atomic<bool>* cancel_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

//! patina.nodes.<name>(*inputs, params={...}, **inputs_and_params): the node's run with its spec's
//! checks. A keyword naming both an input and a parameter is the input; `params` takes any parameter.
pb::object call_node(const std::string& type, const pb::tuple& args, const pb::dict& kwargs, const pb::dict& params) {
  const NodeSpec* spec = registry().node(type);
  if (!spec) {
    auto near = registry().closest_node_types(type, 1);
    throw ConfigError("no node type '" + type + "'" + (near.empty() ? "" : "; did you mean '" + near[0] + "'?"));
  }
  if (args.size() > spec->inputs.size())
    throw pb::type_error(type + ": takes " + std::to_string(spec->inputs.size()) + " inputs, " +
                         std::to_string(args.size()) + " given");
  std::map<std::string, pb::handle> given;
  for (std::size_t i = 0; i < args.size(); ++i) given[spec->inputs[i].name] = args[i];
  // parameters: the declared defaults, each given value checked as in a graph file
  std::map<std::string, nlohmann::json> values;
  for (const auto& p : spec->params) values[p.name] = p.default_value;
  std::vector<std::string> names;
  for (const auto& p : spec->params) names.push_back(p.name);
  std::vector<std::pair<std::string, pb::handle>> param_args;
  for (auto [k, v] : kwargs) {
    const std::string name = pb::str(k);
    if (spec->input(name)) {
      if (given.count(name)) throw pb::type_error(type + ": input '" + name + "' given twice");
      given[name] = v;
    } else {
      param_args.emplace_back(name, v);
    }
  }
  for (auto [k, v] : params) param_args.emplace_back(pb::str(k), v);
  std::set<std::string> seen;
  for (const auto& [name, v] : param_args) {
    if (!seen.insert(name).second) throw pb::type_error(type + ": parameter '" + name + "' given twice");
    const ParamSpec* ps = spec->param(name);
    if (!ps) {
      auto near = closest_names(name, names, 1);
      throw ConfigError(type + ": unknown parameter '" + name + "'" + (near.empty() ? "" : "; did you mean '" + near[0] + "'?") +
                        " (valid: " + (names.empty() ? std::string("none") : join(names)) + ")");
    }
    try {
      values[name] = ps->validate(python_to_json(v));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(type + ": parameter '" + name + "' " + e.what());
    }
  }
  std::map<std::string, ValuePtr> in;
  Staging staging;
  for (const auto& port : spec->inputs) {
    auto it = given.find(port.name);
    if (it == given.end() || it->second.is_none()) {
      if (port.optional) continue;
      throw pb::type_error(type + ": missing input '" + port.name + "' (" + port.type + ")");
    }
    if (port.type == FileValue::kTypeName) {
      auto f = std::make_shared<FileValue>();
      f->path = fs::absolute(fs::path(input_path(port.name, it->second, staging)));
      f->content = registry().hash_input_file(f->path);
      in[port.name] = f;
      continue;
    }
    ValuePtr v = unwrap(it->second, type + " input '" + port.name + "'");
    if (v->type_name() != port.type)
      throw pb::type_error(type + ": input '" + port.name + "' takes a " + port.type + ", got a " +
                           std::string(v->type_name()));
    in[port.name] = v;
  }
  auto job = std::make_shared<Job>();
  auto out = std::make_shared<NodeOutputs>();
  ParamSet ps(std::move(values));
  job->fn = [spec, in = NodeInputs(std::move(in)), ps, out, job_ptr = job.get()]() mutable {
    CallContext ctx(spec->type, &job_ptr->cancel);
    *out = spec->run(in, ps, ctx);
  };
  run_job(job);
  for (const auto& o : spec->outputs)
    if (!out->count(o.name) || !out->at(o.name))
      throw GraphError("internal: node type '" + type + "' produced no value for output '" + o.name + "'");
  if (spec->outputs.size() == 1) return wrap(out->at(spec->outputs[0].name));
  pb::dict d;
  for (const auto& o : spec->outputs) d[pb::str(o.name)] = wrap(out->at(o.name));
  return d;
}

//! Python exception classes mirroring errors.h; messages pass through unchanged.
void define_errors(pb::module_& m) {
  static PyObject* error = PyErr_NewException("patina.Error", PyExc_RuntimeError, nullptr);
  static PyObject* config = PyErr_NewException("patina.ConfigError", pb::make_tuple(pb::handle(error), pb::handle(PyExc_ValueError)).release().ptr(), nullptr);
  static PyObject* graph = PyErr_NewException("patina.GraphError", error, nullptr);
  static PyObject* invalid = PyErr_NewException("patina.InvalidInput", pb::make_tuple(pb::handle(error), pb::handle(PyExc_ValueError)).release().ptr(), nullptr);
  static PyObject* io = PyErr_NewException("patina.IoError", pb::make_tuple(pb::handle(error), pb::handle(PyExc_OSError)).release().ptr(), nullptr);
  static PyObject* solver = PyErr_NewException("patina.SolverError", error, nullptr);
  m.attr("Error") = pb::handle(error);
  m.attr("ConfigError") = pb::handle(config);
  m.attr("GraphError") = pb::handle(graph);
  m.attr("InvalidInput") = pb::handle(invalid);
  m.attr("IoError") = pb::handle(io);
  m.attr("SolverError") = pb::handle(solver);
  pb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      PyErr_SetString(config, e.what());
    } catch (const InvalidInput& e) {
      PyErr_SetString(invalid, e.what());
    } catch (const GraphError& e) {
      PyErr_SetString(graph, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io, e.what());
    } catch (const SolverError& e) {
      PyErr_SetString(solver, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    }
  });
}

}  // namespace
}  // namespace patina::py

PYBIND11_MODULE(_patina, m) {
  using namespace patina;
  using namespace patina::py;
  m.doc() = "Patina's graphs, cache, nodes and values (docs/python.md)";
  // the CLI's malloc settings (framework/allocator.h): large temporaries are not mapped afresh
  // and page-faulted in by every node; the interpreter keeps freed memory up to its peak
  tune_malloc_thresholds();
  define_errors(m);
  define_values(m, registry());

  pb::class_<PyGraph>(m, "Graph", "A validated graph file")
      .def_property_readonly("file", [](const PyGraph& g) { return g.graph.file; })
      .def_property_readonly("nodes",
                             [](const PyGraph& g) {
                               pb::dict d;
                               for (const auto& n : g.graph.nodes) d[pb::str(n.id)] = n.type;
                               return d;
                             })
      .def_property_readonly("inputs",
                             [](const PyGraph& g) {
                               pb::dict d;
                               for (const auto& in : g.graph.inputs) d[pb::str(in.name)] = in.path;
                               return d;
                             })
      .def("params", [](const PyGraph& g, const std::string& id) {
        const NodeDecl* d = g.graph.node(id);
        if (!d) throw pb::key_error("no node '" + id + "' in " + g.graph.file.string());
        return json_to_python(d->params.to_json());
      }, pb::arg("node"))
      .def("to_dot", [](const PyGraph& g) { return g.graph.to_dot(); })
      .def("run", &run_graph, pb::arg("inputs") = pb::none(), pb::arg("set") = pb::none(),
           pb::arg("cache_dir") = pb::none(), pb::arg("no_cache") = false, pb::arg("threads") = 0,
           pb::arg("targets") = std::vector<std::string>{}, pb::arg("out_dir") = pb::none(),
           pb::arg("progress") = false, pb::arg("node_timeout") = 0.0,
           "Runs the graph like `patina run` (same overrides, cache and keys); returns a Result")
      .def("__repr__", [](const PyGraph& g) { return "<patina.Graph " + g.graph.file.string() + ">"; });

  pb::class_<PyResult>(m, "Result", "The values of a run, addressed like on the CLI: result['surface.finest']")
      .def("__getitem__", &result_get, pb::arg("node_port"))
      .def_property_readonly("nodes", &result_nodes)
      .def_property_readonly("seconds", [](const PyResult& r) { return r.s->report.seconds; })
      .def_property_readonly("cache_dir", [](const PyResult& r) { return r.s->cache->dir(); })
      .def("status", [](const PyResult& r, const std::string& id) {
        const NodeRun* n = r.s->report.node(id);
        if (!n) throw pb::key_error("node '" + id + "' was not run");
        return std::string(to_string(n->status));
      }, pb::arg("node"))
      .def("write_reports", [](const PyResult& r, const fs::path& dir) {
        write_reports(fs::absolute(dir), r.s->graph, r.s->report);
      }, pb::arg("dir"), "report.json / .md / .html of the run into DIR, as `patina run` writes them");

  m.def("load_graph", [](const fs::path& path) { return PyGraph{load_graph(path, registry())}; }, pb::arg("path"),
        "Parses and validates a graph file; mistakes raise ConfigError 'file:line:col: message'");
  m.def("load_graph_text", [](const std::string& text, const std::string& name, const fs::path& base_dir) {
    return PyGraph{load_graph_text(text, name, fs::absolute(base_dir), registry())};
  }, pb::arg("text"), pb::arg("name") = "<string>", pb::arg("base_dir") = fs::path("."));
  m.def("call_node", &call_node, pb::arg("type"), pb::arg("args"), pb::arg("kwargs"), pb::arg("params"));
  m.def("node_types", [] { return registry().node_types(); });
  m.def("catalogue", [] { return json_to_python(registry().catalogue_json()); },
        "What `patina nodes --json` prints");
  m.def("default_cache_dir", [](const fs::path& graph) { return default_cache_dir(graph); }, pb::arg("graph_file"));
  m.def("_join_cancelled_runs", &join_cancelled, "waits for runs cancelled by Ctrl-C to finish their current node");
  m.attr("__version__") = kPatinaVersion;
}
