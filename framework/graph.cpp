#include "framework/graph.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "framework/errors.h"
#include "framework/registry.h"

namespace patina {

namespace fs = std::filesystem;
using nlohmann::json;

std::string SourceLoc::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(col);
}

std::string Wire::str() const { return from_input ? "inputs." + node : node + "." + port; }

const NodeDecl* Graph::node(const std::string& id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}
NodeDecl* Graph::node(const std::string& id) {
  for (auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}
const GraphInput* Graph::input(const std::string& name) const {
  for (const auto& i : inputs)
    if (i.name == name) return &i;
  return nullptr;
}

std::vector<std::string> Graph::topological_order() const {
  std::map<std::string, int> indeg;
  std::map<std::string, std::vector<std::string>> users;
  for (const auto& n : nodes) indeg[n.id] = 0;
  for (const auto& n : nodes)
    for (const auto& [port, w] : n.in)
      if (!w.from_input && indeg.count(w.node)) {
        ++indeg[n.id];
        users[w.node].push_back(n.id);
      }
  std::vector<std::string> order;
  std::vector<bool> done(nodes.size(), false);
  // Kahn's algorithm, always taking the first ready node in file order: deterministic.
  while (order.size() < nodes.size()) {
    bool progressed = false;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (done[i] || indeg[nodes[i].id] != 0) continue;
      done[i] = true;
      order.push_back(nodes[i].id);
      for (const auto& u : users[nodes[i].id]) --indeg[u];
      progressed = true;
      break;
    }
    if (!progressed) break;  // cycle: the loader reports it
  }
  return order;
}

std::vector<std::string> Graph::ancestors_of(const std::string& id) const {
  std::set<std::string> seen;
  std::function<void(const std::string&)> visit = [&](const std::string& n) {
    if (!seen.insert(n).second) return;
    if (const auto* d = node(n))
      for (const auto& [port, w] : d->in)
        if (!w.from_input) visit(w.node);
  };
  visit(id);
  std::vector<std::string> out;
  for (const auto& n : topological_order())
    if (seen.count(n)) out.push_back(n);
  return out;
}

std::string Graph::to_dot() const {
  std::ostringstream s;
  s << "digraph patina {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n";
  for (const auto& i : inputs)
    s << "  \"inputs." << i.name << "\" [shape=note, label=\"" << i.name << "\\n" << i.path.filename().string()
      << "\"];\n";
  for (const auto& n : nodes) s << "  \"" << n.id << "\" [label=\"" << n.id << "\\n(" << n.type << ")\"];\n";
  for (const auto& n : nodes)
    for (const auto& [port, w] : n.in)
      s << "  \"" << (w.from_input ? "inputs." + w.node : w.node) << "\" -> \"" << n.id << "\" [label=\""
        << (w.from_input ? "" : w.port + " → ") << port << "\"];\n";
  s << "}\n";
  return s.str();
}

namespace {

SourceLoc loc_of(const std::string& file, const YAML::Node& n) {
  auto m = n.Mark();
  if (m.is_null()) return SourceLoc{file, 0, 0};
  return SourceLoc{file, m.line + 1, m.column + 1};
}

//! A parameter value too large or too deeply nested to convert (aliases can make a few lines
//! of YAML stand for billions of values, or refer to themselves).
struct ValueTooLarge : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

json yaml_to_json(const YAML::Node& n, std::size_t& budget, int depth = 0) {
  if (budget == 0 || depth > 64)
    throw ValueTooLarge(depth > 64 ? "is nested more than 64 levels deep (a YAML alias that refers to itself?)"
                                   : "has more than 100000 values (YAML aliases expanding without end?)");
  --budget;
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Scalar: {
      const std::string& s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted: always a string
      if (s == "true" || s == "True" || s == "yes") return true;
      if (s == "false" || s == "False" || s == "no") return false;
      if (s == "null" || s == "~") return nullptr;
      try {
        std::size_t pos = 0;
        long long v = std::stoll(s, &pos);
        if (pos == s.size()) return v;
      } catch (...) {
      }
      if (!s.empty() && !std::isspace(static_cast<unsigned char>(s[0]))) {
        // a number, kept even when it overflows (1e999 -> inf), so that validation says why
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() + s.size()) return v;
      }
      return s;
    }
    case YAML::NodeType::Sequence: {
      json a = json::array();
      for (const auto& e : n) a.push_back(yaml_to_json(e, budget, depth + 1));
      return a;
    }
    case YAML::NodeType::Map: {
      json o = json::object();
      for (const auto& kv : n) o[kv.first.IsScalar() ? kv.first.Scalar() : std::string()] = yaml_to_json(kv.second, budget, depth + 1);
      return o;
    }
  }
  return nullptr;
}

json yaml_to_json(const YAML::Node& n) {
  std::size_t budget = 100000;
  return yaml_to_json(n, budget);
}

//! What YAML and JSON text must be: UTF-8 without NUL bytes. UTF-16 and UTF-32 files are
//! recognised by their byte-order mark; a UTF-8 one is dropped. \throw ConfigError at the
//! first bad byte, as file:line:col.
void check_text_encoding(std::string& text, const std::string& file) {
  auto at = [&](std::size_t i) {
    int line = 1, col = 1;
    for (std::size_t k = 0; k < i; ++k) {
      if (text[k] == '\n') ++line, col = 1;
      else if ((static_cast<unsigned char>(text[k]) & 0xC0) != 0x80) ++col;
    }
    return SourceLoc{file, line, col}.str();
  };
  auto starts = [&](std::initializer_list<unsigned char> bom) {
    if (text.size() < bom.size()) return false;
    std::size_t i = 0;
    for (unsigned char c : bom)
      if (static_cast<unsigned char>(text[i++]) != c) return false;
    return true;
  };
  if (starts({0x00, 0x00, 0xFE, 0xFF}) || starts({0xFF, 0xFE, 0x00, 0x00}))
    throw ConfigError(file + ":1:1: the file is UTF-32 encoded (byte-order mark); save it as UTF-8");
  if (starts({0xFE, 0xFF}) || starts({0xFF, 0xFE}))
    throw ConfigError(file + ":1:1: the file is UTF-16 encoded (byte-order mark); save it as UTF-8");
  if (starts({0xEF, 0xBB, 0xBF})) text.erase(0, 3);
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == 0)
      throw ConfigError(at(i) + ": NUL byte in the graph file; a graph is UTF-8 text (is this a binary or UTF-16 file?)");
    if (c < 0x80) {
      ++i;
      continue;
    }
    // the length and the smallest value of a multi-byte sequence (no overlongs, no surrogates)
    const int len = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= text.size();
    std::uint32_t cp = ok ? (c & (0x7F >> len)) : 0;
    for (int k = 1; ok && k < len; ++k) {
      const unsigned char d = static_cast<unsigned char>(text[i + k]);
      ok = (d & 0xC0) == 0x80;
      cp = (cp << 6) | (d & 0x3F);
    }
    if (ok) ok = (len == 2 && cp >= 0x80) || (len == 3 && cp >= 0x800 && (cp < 0xD800 || cp > 0xDFFF)) ||
                 (len == 4 && cp >= 0x10000 && cp <= 0x10FFFF);
    if (!ok) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      throw ConfigError(at(i) + ": invalid UTF-8 (byte " + hex + "); save the graph file as UTF-8");
    }
    i += std::size_t(len);
  }
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string quoted_list(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back("'" + s + "'");
  return join(q);
}

class Loader {
 public:
  Loader(const Registry& r, std::string file) : reg_(r), file_(std::move(file)) {}

  void error(const SourceLoc& loc, const std::string& msg) { errors_.push_back(loc.str() + ": " + msg); }
  void error(const YAML::Node& n, const std::string& msg) { error(loc_of(file_, n), msg); }
  bool failed() const { return !errors_.empty(); }
  [[noreturn]] void raise() {
    throw ConfigError(join(errors_, "\n"));
  }

  // Iterates a YAML map, reporting duplicate keys (yaml-cpp keeps both).
  template <class F>
  void each_pair(const YAML::Node& map, const std::string& what, F&& f) {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) {
        error(kv.first, what + " keys must be plain names");
        continue;
      }
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        error(kv.first, "duplicate " + what + " '" + key + "'");
        continue;
      }
      f(key, kv.first, kv.second);
    }
  }

  std::optional<Wire> parse_wire(const YAML::Node& n, const std::string& context) {
    if (!n.IsScalar()) {
      error(n, context + ": expected 'node.port' or 'inputs.NAME'");
      return std::nullopt;
    }
    Wire w;
    w.loc = loc_of(file_, n);
    const std::string s = n.Scalar();
    auto dot = s.find('.');
    if (s.rfind("inputs.", 0) == 0) {
      w.from_input = true;
      w.node = s.substr(7);
    } else if (dot == std::string::npos) {
      w.node = s;  // a node with exactly one output; resolved later
    } else {
      w.node = s.substr(0, dot);
      w.port = s.substr(dot + 1);
    }
    return w;
  }

  // the graph's inputs, then the --input overrides
  void load_inputs(Graph& g, const YAML::Node& inputs, const fs::path& base_dir, const GraphOverrides& ov) {
    if (inputs && !inputs.IsNull()) {
      if (!inputs.IsMap()) error(inputs, "'inputs' must map names to file paths");
      else
        each_pair(inputs, "input", [&](const std::string& k, const YAML::Node& kn, const YAML::Node& v) {
          if (!v.IsScalar()) {
            error(v, "input '" + k + "' must be a file path");
            return;
          }
          g.inputs.push_back(GraphInput{k, fs::absolute(base_dir / v.Scalar()).lexically_normal(), loc_of(file_, v)});
        });
    }
    for (const auto& o : ov.inputs) {
      auto eq = o.find('=');
      if (eq == std::string::npos) {
        errors_.push_back("--input " + o + ": expected NAME=PATH");
        continue;
      }
      std::string name = o.substr(0, eq);
      try {
        (void)json(o).dump();  // reports and manifests are JSON: the path must be UTF-8
      } catch (const json::type_error&) {
        errors_.push_back("--input " + json(o).dump(-1, ' ', false, json::error_handler_t::replace) +
                          ": not valid UTF-8; rename the file or give it through a link with a UTF-8 name");
        continue;
      }
      if (eq + 1 == o.size()) {
        errors_.push_back("--input " + o + ": no path after '='; expected NAME=PATH");
        continue;
      }
      std::error_code abs_ec;
      fs::path p = fs::absolute(o.substr(eq + 1), abs_ec).lexically_normal();
      if (abs_ec) {
        errors_.push_back("--input " + o + ": cannot make the path absolute (" + abs_ec.message() + ")");
        continue;
      }
      bool found = false;
      for (auto& in : g.inputs)
        if (in.name == name) {
          in.path = p;
          in.loc = SourceLoc{"--input", 0, 0};
          found = true;
        }
      if (!found) {
        std::vector<std::string> names;
        for (const auto& in : g.inputs) names.push_back(in.name);
        errors_.push_back("--input " + o + ": the graph has no input '" + name + "' (inputs: " + join(names) + ")");
      }
    }
  }

  // the nodes: type, inputs and parameters of each
  void load_nodes(Graph& g, const YAML::Node& root, const YAML::Node& nodes) {
    if (!nodes || !nodes.IsMap() || nodes.size() == 0) {
      error(nodes ? nodes : root, "'nodes' must be a non-empty map of node id -> {type, in, params}");
      raise();
    }
    std::map<std::string, YAML::Node> node_yaml;
    each_pair(nodes, "node id", [&](const std::string& id, const YAML::Node& kn, const YAML::Node& v) {
      NodeDecl d;
      d.id = id;
      d.loc = loc_of(file_, kn);
      if (id == "inputs" || id.find('.') != std::string::npos) {
        error(kn, "node id '" + id + "' is reserved or contains '.'");
        return;
      }
      if (!v.IsMap()) {
        error(v, "node '" + id + "' must be a map with 'type', 'in' and 'params'");
        return;
      }
      YAML::Node type, in, params;
      each_pair(v, "key", [&](const std::string& k, const YAML::Node& kkn, const YAML::Node& vv) {
        if (k == "type") type = vv;
        else if (k == "in") in = vv;
        else if (k == "params") params = vv;
        else if (k == "doc") {
        } else error(kkn, "node '" + id + "': unknown key '" + k + "' (valid: type, in, params, doc)");
      });
      if (!type || !type.IsScalar()) {
        error(v, "node '" + id + "': missing 'type'");
        return;
      }
      d.type = type.Scalar();
      const NodeSpec* spec = reg_.node(d.type);
      if (!spec) {
        auto near = reg_.closest_node_types(d.type);
        error(type, "node '" + id + "': unknown node type '" + d.type + "'" +
                        (near.empty() ? "" : "; did you mean " + quoted_list(near) + "?") +
                        " ('patina nodes' lists them)");
        return;
      }
      if (in && !in.IsNull()) {
        if (!in.IsMap()) error(in, "node '" + id + "': 'in' must map input ports to 'node.port'");
        else
          each_pair(in, "input port", [&](const std::string& port, const YAML::Node& pn, const YAML::Node& src) {
            if (!spec->input(port)) {
              std::vector<std::string> names;
              for (const auto& p : spec->inputs) names.push_back(p.name);
              error(pn, "node '" + id + "' (" + d.type + "): unknown input port '" + port + "' (ports: " +
                            join(names) + ")");
              return;
            }
            if (auto w = parse_wire(src, "node '" + id + "' input '" + port + "'")) d.in[port] = *w;
          });
      }
      std::map<std::string, json> values;
      for (const auto& p : spec->params) values[p.name] = p.default_value;
      if (params && !params.IsNull()) {
        if (!params.IsMap()) error(params, "node '" + id + "': 'params' must be a map");
        else
          each_pair(params, "parameter", [&](const std::string& name, const YAML::Node& pn, const YAML::Node& val) {
            const ParamSpec* ps = spec->param(name);
            if (!ps) {
              std::vector<std::string> names;
              for (const auto& p : spec->params) names.push_back(p.name);
              auto near = closest_names(name, names, 1);
              error(pn, "node '" + id + "' (" + d.type + "): unknown parameter '" + name + "'" +
                            (near.empty() ? "" : "; did you mean '" + near[0] + "'?") +
                            " (valid: " + (names.empty() ? std::string("none") : join(names)) + ")");
              return;
            }
            try {
              values[name] = ps->validate(yaml_to_json(val));
              d.param_locs[name] = loc_of(file_, val);
            } catch (const std::invalid_argument& e) {
              error(val, "node '" + id + "' (" + d.type + "): parameter '" + name + "' " + e.what());
            }
          });
      }
      d.params = ParamSet(std::move(values));
      node_yaml[id] = v;
      g.nodes.push_back(std::move(d));
    });
  }

  // wiring: sources exist, ports exist, types match, required inputs connected
  void check_wiring(Graph& g) {
    for (auto& d : g.nodes) {
      const NodeSpec* spec = reg_.node(d.type);
      for (auto& [port, w] : d.in) {
        const PortSpec* dst = spec->input(port);
        std::string src_type;
        if (w.from_input) {
          if (!g.input(w.node)) {
            std::vector<std::string> names;
            for (const auto& in : g.inputs) names.push_back(in.name);
            error(w.loc, "node '" + d.id + "' input '" + port + "': no graph input named '" + w.node +
                             "' (inputs: " + (names.empty() ? std::string("none") : join(names)) + ")");
            continue;
          }
          src_type = "File";
        } else {
          const NodeDecl* s = g.node(w.node);
          if (!s) {
            std::vector<std::string> ids;
            for (const auto& n : g.nodes) ids.push_back(n.id);
            auto near = closest_names(w.node, ids, 1);
            error(w.loc, "node '" + d.id + "' input '" + port + "': no node '" + w.node + "'" +
                             (near.empty() ? "" : "; did you mean '" + near[0] + "'?"));
            continue;
          }
          const NodeSpec* sspec = reg_.node(s->type);
          if (w.port.empty()) {
            if (sspec->outputs.size() == 1) w.port = sspec->outputs[0].name;
            else {
              error(w.loc, "node '" + d.id + "' input '" + port + "': node '" + w.node + "' has " +
                               std::to_string(sspec->outputs.size()) + " outputs; write '" + w.node + ".PORT'");
              continue;
            }
          }
          const PortSpec* src = sspec->output(w.port);
          if (!src) {
            std::vector<std::string> names;
            for (const auto& p : sspec->outputs) names.push_back(p.name);
            error(w.loc, "node '" + d.id + "' input '" + port + "': node '" + w.node + "' (" + s->type +
                             ") has no output '" + w.port + "' (outputs: " + join(names) + ")");
            continue;
          }
          src_type = src->type;
        }
        if (src_type != dst->type)
          error(w.loc, "node '" + d.id + "' input '" + port + "' expects " + dst->type + " but '" + w.str() +
                           "' is " + src_type);
      }
      for (const auto& p : spec->inputs)
        if (!p.optional && !d.in.count(p.name))
          error(d.loc, "node '" + d.id + "' (" + d.type + "): missing required input '" + p.name + "' (" + p.type +
                           ")");
    }
  }

  // cycles
  void check_cycles(const Graph& g) {
    if (!failed()) {
      auto order = g.topological_order();
      if (order.size() < g.nodes.size()) {
        // find one cycle by DFS for the message
        std::map<std::string, int> state;
        std::vector<std::string> stack, cycle;
        std::function<bool(const std::string&)> dfs = [&](const std::string& id) {
          state[id] = 1;
          stack.push_back(id);
          for (const auto& [port, w] : g.node(id)->in) {
            if (w.from_input || !g.node(w.node)) continue;
            if (state[w.node] == 1) {
              auto it = std::find(stack.begin(), stack.end(), w.node);
              cycle.assign(it, stack.end());
              cycle.push_back(w.node);
              return true;
            }
            if (state[w.node] == 0 && dfs(w.node)) return true;
          }
          stack.pop_back();
          state[id] = 2;
          return false;
        };
        for (const auto& n : g.nodes)
          if (!state[n.id] && dfs(n.id)) break;
        std::reverse(cycle.begin(), cycle.end());  // in data-flow direction
        error(cycle.empty() ? SourceLoc{file_} : g.node(cycle.front())->loc,
              "cycle in the graph: " + join(cycle, " -> "));
      }
    }
  }

  // the output files
  void load_outputs(Graph& g, const YAML::Node& outputs) {
    if (outputs && !outputs.IsNull()) {
      if (!outputs.IsMap()) error(outputs, "'outputs' must map file names to 'node.port'");
      else
        each_pair(outputs, "output", [&](const std::string& file, const YAML::Node& kn, const YAML::Node& v) {
          auto w = parse_wire(v, "output '" + file + "'");
          if (!w) return;
          const NodeDecl* s = w->from_input ? nullptr : g.node(w->node);
          if (!s) {
            error(v, "output '" + file + "': no node '" + w->node + "'");
            return;
          }
          const NodeSpec* sspec = reg_.node(s->type);
          if (w->port.empty() && sspec->outputs.size() == 1) w->port = sspec->outputs[0].name;
          const PortSpec* src = sspec->output(w->port);
          if (!src) {
            error(v, "output '" + file + "': node '" + w->node + "' has no output '" + w->port + "'");
            return;
          }
          auto ext = fs::path(file).extension().string();
          std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
          if (!reg_.exporter(src->type, ext) && !reg_.context_exporter(src->type, ext)) {
            auto exts = reg_.exporter_extensions(src->type);
            error(kn, "output '" + file + "': cannot write a " + src->type + " as '" + ext + "' (formats: " +
                          (exts.empty() ? std::string("none") : join(exts)) + ")");
            return;
          }
          g.outputs.push_back(OutputDecl{file, *w});
        });
    }
  }

  // the sweep: parameters, inputs, table, reference
  void load_sweep(Graph& g, const YAML::Node& sweep, const fs::path& base_dir) {
    if (sweep && !sweep.IsNull()) {
      SweepDecl sw;
      sw.loc = loc_of(file_, sweep);
      if (!sweep.IsMap()) error(sweep, "'sweep' must be a map with 'params' and/or 'inputs'");
      else
        each_pair(sweep, "sweep key", [&](const std::string& k, const YAML::Node& kn, const YAML::Node& v) {
          if (k == "params") {
            if (!v.IsMap()) return error(v, "sweep 'params' must map 'node.param' to a list of values");
            each_pair(v, "sweep parameter", [&](const std::string& np, const YAML::Node& pn, const YAML::Node& vals) {
              auto dot = np.find('.');
              const NodeDecl* d = dot == std::string::npos ? nullptr : g.node(np.substr(0, dot));
              if (!d) return error(pn, "sweep parameter '" + np + "': expected NODE.PARAM with a node of this graph");
              const ParamSpec* ps = reg_.node(d->type)->param(np.substr(dot + 1));
              if (!ps) return error(pn, "sweep parameter '" + np + "': node '" + d->id + "' (" + d->type +
                                           ") has no parameter '" + np.substr(dot + 1) + "'");
              if (!vals.IsSequence() || vals.size() == 0)
                return error(vals, "sweep parameter '" + np + "': expected a non-empty list of values");
              std::vector<json> list;
              for (const auto& e : vals) {
                try {
                  list.push_back(ps->validate(yaml_to_json(e)));
                } catch (const std::invalid_argument& ex) {
                  error(e, "sweep parameter '" + np + "' " + ex.what());
                }
              }
              sw.params.emplace_back(np, std::move(list));
            });
          } else if (k == "inputs") {
            if (!v.IsMap()) return error(v, "sweep 'inputs' must map input names to lists of files");
            each_pair(v, "sweep input", [&](const std::string& name, const YAML::Node& pn, const YAML::Node& vals) {
              if (!g.input(name)) return error(pn, "sweep input '" + name + "': the graph has no such input");
              if (!vals.IsSequence() || vals.size() == 0)
                return error(vals, "sweep input '" + name + "': expected a non-empty list of files");
              std::vector<fs::path> files;
              for (const auto& e : vals) {
                fs::path p = fs::absolute(base_dir / e.Scalar()).lexically_normal();
                if (!fs::is_regular_file(p)) error(e, "sweep input '" + name + "': no such file '" + p.string() + "'");
                files.push_back(p);
              }
              sw.inputs.emplace_back(name, std::move(files));
            });
          } else if (k == "table") {
            if (!v.IsSequence() || v.size() == 0)
              return error(v, "sweep 'table' must be a list of [LABEL, KEY] pairs, e.g. - [\"#F\", metrics.input_faces]");
            for (const auto& e : v) {
              if (!e.IsSequence() || e.size() != 2 || !e[0].IsScalar() || !e[1].IsScalar())
                return error(e, "sweep 'table': expected [LABEL, KEY], e.g. [HD, metrics.hausdorff.max_upper_pct_diag]");
              sw.table.emplace_back(e[0].Scalar(), e[1].Scalar());
            }
          } else if (k == "reference") {
            if (!v.IsMap()) return error(v, "sweep 'reference' must be a map with 'title', 'columns' and 'rows'");
            YAML::Node rows;
            each_pair(v, "sweep reference key", [&](const std::string& rk, const YAML::Node& rkn, const YAML::Node& rv) {
              if (rk == "title") sw.reference_title = rv.Scalar();
              else if (rk == "columns") {
                if (!rv.IsSequence() || rv.size() == 0) return error(rv, "sweep reference 'columns': expected a list of labels");
                for (const auto& c : rv) sw.reference_columns.push_back(c.Scalar());
              } else if (rk == "rows") rows = rv;
              else error(rkn, "unknown sweep reference key '" + rk + "' (valid: title, columns, rows)");
            });
            if (rows) {
              if (!rows.IsSequence()) return error(rows, "sweep reference 'rows': expected a list of rows");
              for (const auto& r : rows) {
                if (!r.IsSequence() || r.size() != sw.reference_columns.size())
                  return error(r, "sweep reference row: expected a list of " + std::to_string(sw.reference_columns.size()) +
                                      " values, one per column");
                std::vector<json> row;
                for (const auto& c : r) {
                  try {
                    row.push_back(yaml_to_json(c));
                  } catch (const std::invalid_argument& ex) {
                    return error(c, std::string("sweep reference value ") + ex.what());
                  }
                }
                sw.reference_rows.push_back(std::move(row));
              }
            }
          } else {
            error(kn, "unknown sweep key '" + k + "' (valid: params, inputs, table, reference)");
          }
        });
      g.sweep = std::move(sw);
    }
  }

  // input files exist (after overrides)
  void check_input_files(const Graph& g) {
    for (const auto& in : g.inputs) {
      bool used = false;
      for (const auto& d : g.nodes)
        for (const auto& [p, w] : d.in)
          if (w.from_input && w.node == in.name) used = true;
      if (!fs::is_regular_file(in.path))
        error(in.loc, "input '" + in.name + "': no such file '" + in.path.string() + "'" +
                          (in.loc.file == "--input" ? "" : " (paths are relative to the graph file's folder)"));
      (void)used;
    }
  }

  Graph load(const YAML::Node& root, const fs::path& base_dir, const GraphOverrides& ov) {
    Graph g;
    if (!root.IsMap()) {
      error(root, "a graph file is a map with 'inputs', 'nodes', 'outputs' and 'sweep'");
      raise();
    }
    static const std::set<std::string> top = {"inputs", "nodes", "outputs", "sweep", "description"};
    YAML::Node inputs, nodes, outputs, sweep;
    each_pair(root, "section", [&](const std::string& k, const YAML::Node& kn, const YAML::Node& v) {
      if (!top.count(k)) {
        std::vector<std::string> known(top.begin(), top.end());
        auto near = closest_names(k, known, 1);
        error(kn, "unknown section '" + k + "'" + (near.empty() ? "" : "; did you mean '" + near[0] + "'?") +
                      " (valid: inputs, nodes, outputs, sweep, description)");
      }
      if (k == "inputs") inputs = v;
      if (k == "nodes") nodes = v;
      if (k == "outputs") outputs = v;
      if (k == "sweep") sweep = v;
    });

    load_inputs(g, inputs, base_dir, ov);
    load_nodes(g, root, nodes);
    check_wiring(g);
    check_cycles(g);
    load_outputs(g, outputs);
    // --- --set overrides
    for (const auto& s : ov.sets) {
      try {
        apply_set(g, reg_, s);
      } catch (const ConfigError& e) {
        errors_.push_back(e.what());
      }
    }
    load_sweep(g, sweep, base_dir);
    check_input_files(g);

    if (failed()) raise();
    return g;
  }

  std::vector<std::string> errors_;

 private:
  const Registry& reg_;
  std::string file_;
};

}  // namespace

void apply_set(Graph& g, const Registry& registry, const std::string& assignment, const std::string& where) {
  auto eq = assignment.find('=');
  auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw ConfigError(where + " " + assignment + ": expected NODE.PARAM=VALUE");
  std::string id = assignment.substr(0, dot), name = assignment.substr(dot + 1, eq - dot - 1),
              text = assignment.substr(eq + 1);
  NodeDecl* d = g.node(id);
  if (!d) {
    std::vector<std::string> ids;
    for (const auto& n : g.nodes) ids.push_back(n.id);
    throw ConfigError(where + " " + assignment + ": no node '" + id + "' (nodes: " + join(ids) + ")");
  }
  const NodeSpec* spec = registry.node(d->type);
  const ParamSpec* ps = spec->param(name);
  if (!ps) {
    std::vector<std::string> names;
    for (const auto& p : spec->params) names.push_back(p.name);
    throw ConfigError(where + " " + assignment + ": node '" + id + "' (" + d->type + ") has no parameter '" + name +
                      "' (valid: " + join(names) + ")");
  }
  try {
    auto values = d->params.values();
    values[name] = ps->parse_text(text);
    d->params = ParamSet(std::move(values));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where + " " + assignment + ": node '" + id + "' (" + d->type + "): parameter '" + name + "' " +
                      e.what());
  }
}

Graph load_graph_text(const std::string& raw_text, const std::string& file_name, const fs::path& base_dir,
                      const Registry& registry, const GraphOverrides& overrides) {
  std::string text = raw_text;
  check_text_encoding(text, file_name);
  Loader loader(registry, file_name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(SourceLoc{file_name, e.mark.line + 1, e.mark.column + 1}.str() + ": YAML syntax error: " + e.msg);
  }
  Graph g = loader.load(root, base_dir, overrides);
  g.file_hash = hash_bytes(raw_text.data(), raw_text.size());
  return g;
}

Graph load_graph(const fs::path& file, const Registry& registry, const GraphOverrides& overrides) {
  std::error_code ec;
  if (fs::exists(file, ec) && !fs::is_regular_file(file, ec))
    throw ConfigError(file.string() + ":1:1: not a regular file (a folder, device or pipe); give a graph file");
  // a graph is a few KB of text; anything this large is the wrong file (and would take
  // yaml-cpp minutes and gigabytes to parse)
  constexpr std::uintmax_t kMaxGraphBytes = 16u << 20;
  const auto bytes = fs::file_size(file, ec);
  if (!ec && bytes > kMaxGraphBytes)
    throw ConfigError(file.string() + ":1:1: the graph file is " + std::to_string(bytes >> 20) +
                      " MB; graph files are YAML text of a few KB (the limit is 16 MB): is this the right file?");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open graph file");
  std::stringstream ss;
  ss << in.rdbuf();
  fs::path abs = fs::absolute(file).lexically_normal();
  Graph g = load_graph_text(ss.str(), file.string(), abs.parent_path(), registry, overrides);
  g.file = abs;
  return g;
}

std::pair<std::string, std::string> resolve_node_port(const Graph& g, const Registry& r, const std::string& spec,
                                                      const std::string& ext, const std::string& where) {
  const std::string at = where.empty() ? "--node " + spec : where;
  auto dot = spec.find('.');
  std::string id = spec.substr(0, dot), port = dot == std::string::npos ? "" : spec.substr(dot + 1);
  const NodeDecl* d = g.node(id);
  if (!d) {
    std::vector<std::string> ids;
    for (const auto& n : g.nodes) ids.push_back(n.id);
    std::string list;
    for (const auto& x : ids) list += (list.empty() ? "" : ", ") + x;
    throw ConfigError(at + ": no node '" + id + "' in " + g.file.filename().string() + " (nodes: " + list + ")");
  }
  const NodeSpec* ns = r.node(d->type);
  std::string lext = ext;
  std::transform(lext.begin(), lext.end(), lext.begin(), ::tolower);
  if (port.empty() && ns->outputs.size() > 1 && !lext.empty())
    for (const auto& p : ns->outputs)
      if (r.exporter(p.type, lext) || r.context_exporter(p.type, lext)) {
        port = p.name;
        break;
      }
  if (port.empty()) {
    if (ns->outputs.size() != 1) {
      std::string list;
      for (const auto& p : ns->outputs) list += (list.empty() ? "" : ", ") + p.name;
      throw ConfigError(at + ": node '" + id + "' has several outputs; write " + id + ".PORT (" + list + ")");
    }
    port = ns->outputs[0].name;
  } else if (!ns->output(port)) {
    std::string list;
    for (const auto& p : ns->outputs) list += (list.empty() ? "" : ", ") + p.name;
    throw ConfigError(at + ": node '" + id + "' (" + d->type + ") has no output '" + port +
                      "' (outputs: " + list + ")");
  }
  return {id, port};
}


}  // namespace patina
