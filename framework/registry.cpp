#include "framework/registry.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "framework/errors.h"

namespace patina {

using nlohmann::json;

const PortSpec* NodeSpec::input(const std::string& name) const {
  for (const auto& p : inputs)
    if (p.name == name) return &p;
  return nullptr;
}
const PortSpec* NodeSpec::output(const std::string& name) const {
  for (const auto& p : outputs)
    if (p.name == name) return &p;
  return nullptr;
}
const ParamSpec* NodeSpec::param(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

const ValuePtr& NodeInputs::ptr(const std::string& port) const {
  auto it = values_.find(port);
  if (it == values_.end() || !it->second) throw GraphError("input port '" + port + "' is not connected");
  return it->second;
}

Registry::Registry() {
  add_type(ValueType{"File", 1, "a file handed to the graph, keyed by content", nullptr, nullptr});
  add_type(ValueType{
      "Metrics", 1, "a JSON table of measurements",
      [](const Value& v, BinaryWriter& w) { w.str(value_as<Metrics>(v).data.dump()); },
      [](BinaryReader& r) -> ValuePtr {
        auto m = std::make_shared<Metrics>();
        m->data = json::parse(r.str());
        return m;
      }});
  add_type(ValueType{
      ExportedFiles::kTypeName, 1, "the files written for one declared output (the export cache)",
      [](const Value& v, BinaryWriter& w) {
        const auto& f = value_as<ExportedFiles>(v).files;
        w.u64(f.size());
        for (const auto& [path, bytes] : f) {
          w.str(path);
          w.str(bytes);
        }
      },
      [](BinaryReader& r) -> ValuePtr {
        auto e = std::make_shared<ExportedFiles>();
        const auto n = r.count(16, "ExportedFiles files");
        e->files.resize(n);
        for (auto& [path, bytes] : e->files) {
          path = r.str();
          bytes = r.str();
        }
        return e;
      }});
  add_exporter("Metrics", ".json", "the table as JSON", [](const Value& v, const std::filesystem::path& p) {
    std::ofstream out(p);
    out << value_as<Metrics>(v).data.dump(2) << "\n";
    if (!out) throw IoError(p.string() + ": cannot write");
  });
}

void Registry::add_type(ValueType type) {
  auto name = type.name;
  if (types_.count(name)) throw Error("value type '" + name + "' registered twice");
  types_.emplace(name, std::move(type));
}

void Registry::add_node(NodeSpec spec) {
  if (nodes_.count(spec.type)) throw Error("node type '" + spec.type + "' registered twice");
  for (const auto& p : spec.inputs)
    if (!types_.count(p.type))
      throw Error("node '" + spec.type + "': input '" + p.name + "' has unregistered type '" + p.type + "'");
  for (const auto& p : spec.outputs)
    if (!types_.count(p.type))
      throw Error("node '" + spec.type + "': output '" + p.name + "' has unregistered type '" + p.type + "'");
  for (const auto& p : spec.params) {
    try {
      p.validate(p.default_value);
    } catch (const std::invalid_argument& e) {
      throw Error("node '" + spec.type + "': default of '" + p.name + "' " + e.what());
    }
  }
  nodes_.emplace(spec.type, std::move(spec));
}

void Registry::add_exporter(const std::string& type, const std::string& ext, std::string doc,
                            Exporter fn) {
  exporters_[type][ext] = ExporterEntry{std::move(doc), std::move(fn)};
}

void Registry::add_context_exporter(const std::string& type, const std::string& ext, std::string doc,
                                    ContextExporter fn) {
  context_exporters_[type][ext] = ContextExporterEntry{std::move(doc), std::move(fn)};
}
const ContextExporter* Registry::context_exporter(const std::string& type, const std::string& ext) const {
  auto it = context_exporters_.find(type);
  if (it == context_exporters_.end()) return nullptr;
  auto jt = it->second.find(ext);
  return jt == it->second.end() ? nullptr : &jt->second.fn;
}

void Registry::add_sidecar_resolver(const std::string& ext, SidecarResolver fn) { sidecars_[ext] = std::move(fn); }

std::vector<std::filesystem::path> Registry::sidecars(const std::filesystem::path& file) const {
  auto ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  auto it = sidecars_.find(ext);
  if (it == sidecars_.end()) return {};
  return it->second(file);
}

Hash128 Registry::hash_input_file(const std::filesystem::path& file) const {
  Hasher h;
  h.hash(hash_file(file.string()));
  for (const auto& s : sidecars(file)) {
    std::error_code ec;
    h.str(s.filename().string());
    if (std::filesystem::is_regular_file(s, ec)) h.hash(hash_file(s.string()));
    else h.str("(missing)");
  }
  return h.digest();
}

const ValueType* Registry::type(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}
const NodeSpec* Registry::node(const std::string& type) const {
  auto it = nodes_.find(type);
  return it == nodes_.end() ? nullptr : &it->second;
}
const Exporter* Registry::exporter(const std::string& type, const std::string& ext) const {
  auto it = exporters_.find(type);
  if (it == exporters_.end()) return nullptr;
  auto jt = it->second.find(ext);
  return jt == it->second.end() ? nullptr : &jt->second.fn;
}
std::vector<std::string> Registry::exporter_extensions(const std::string& type) const {
  std::vector<std::string> out;
  auto it = exporters_.find(type);
  if (it != exporters_.end())
    for (const auto& [ext, _] : it->second) out.push_back(ext);
  auto jt = context_exporters_.find(type);
  if (jt != context_exporters_.end())
    for (const auto& [ext, _] : jt->second)
      if (std::find(out.begin(), out.end(), ext) == out.end()) out.push_back(ext);
  std::sort(out.begin(), out.end());
  return out;
}
std::vector<std::string> Registry::node_types() const {
  std::vector<std::string> out;
  for (const auto& [k, _] : nodes_) out.push_back(k);
  return out;
}
std::vector<std::string> Registry::type_names() const {
  std::vector<std::string> out;
  for (const auto& [k, _] : types_) out.push_back(k);
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& known,
                                       std::size_t n) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& k : known) {
    std::size_t d = edit_distance(name, k);
    if (k.find(name) != std::string::npos || name.find(k) != std::string::npos) d = std::min<std::size_t>(d, 1);
    scored.emplace_back(d, k);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (const auto& [d, k] : scored) {
    if (out.size() >= n) break;
    if (d <= std::max<std::size_t>(3, name.size() / 2)) out.push_back(k);
  }
  return out;
}

std::vector<std::string> Registry::closest_node_types(const std::string& name, std::size_t n) const {
  return closest_names(name, node_types(), n);
}

static std::string default_text(const ParamSpec& p) {
  if (p.default_value.is_string()) return p.default_value.get<std::string>().empty() ? "\"\"" : p.default_value.get<std::string>();
  return p.default_value.dump();
}

std::string Registry::catalogue_text(const std::string& only) const {
  std::ostringstream s;
  for (const auto& [type, spec] : nodes_) {
    if (!only.empty() && type != only) continue;
    s << type << " (v" << spec.version << ")  " << spec.doc << "\n";
    for (const auto& p : spec.inputs)
      s << "  in   " << p.name << ": " << p.type << (p.optional ? " (optional)" : "") << "  " << p.doc << "\n";
    for (const auto& p : spec.outputs) s << "  out  " << p.name << ": " << p.type << "  " << p.doc << "\n";
    for (const auto& p : spec.params)
      s << "  param " << p.name << " = " << default_text(p) << "  " << p.range_text() << "  " << p.doc
        << (p.affects_result ? "" : " (does not change results)") << "\n";
    s << "\n";
  }
  if (!only.empty() && !nodes_.count(only)) {
    std::string msg = "unknown node type '" + only + "'";
    auto near = closest_node_types(only);
    if (!near.empty()) {
      msg += "; did you mean";
      for (std::size_t i = 0; i < near.size(); ++i) msg += (i ? ", '" : " '") + near[i] + "'";
      msg += "?";
    }
    throw ConfigError(msg);
  }
  return s.str();
}

std::string Registry::catalogue_markdown() const {
  std::ostringstream s;
  for (const auto& [type, spec] : nodes_) {
    s << "#### `" << type << "` (v" << spec.version << ")\n\n" << spec.doc << "\n\n";
    s << "| | name | type | default | range | doc |\n|---|---|---|---|---|---|\n";
    for (const auto& p : spec.inputs)
      s << "| in | `" << p.name << "` | " << p.type << (p.optional ? " (optional)" : "") << " | | | " << p.doc << " |\n";
    for (const auto& p : spec.outputs) s << "| out | `" << p.name << "` | " << p.type << " | | | " << p.doc << " |\n";
    for (const auto& p : spec.params)
      s << "| param | `" << p.name << "` | " << to_string(p.kind) << " | `" << default_text(p) << "` | " << p.range_text()
        << " | " << p.doc << (p.affects_result ? "" : " (does not change results)") << " |\n";
    s << "\n";
  }
  return s.str();
}

json Registry::catalogue_json() const {
  json nodes = json::array();
  for (const auto& [type, spec] : nodes_) {
    json n;
    n["type"] = type;
    n["version"] = spec.version;
    n["doc"] = spec.doc;
    n["side_effect"] = spec.side_effect;
    n["inputs"] = json::array();
    for (const auto& p : spec.inputs)
      n["inputs"].push_back({{"name", p.name}, {"type", p.type}, {"optional", p.optional}, {"doc", p.doc}});
    n["outputs"] = json::array();
    for (const auto& p : spec.outputs) n["outputs"].push_back({{"name", p.name}, {"type", p.type}, {"doc", p.doc}});
    n["params"] = json::array();
    for (const auto& p : spec.params) {
      json pj{{"name", p.name}, {"kind", to_string(p.kind)}, {"default", p.default_value}, {"doc", p.doc},
              {"affects_result", p.affects_result}, {"range", p.range_text()}};
      if (p.min) pj["min"] = *p.min;
      if (p.max) pj["max"] = *p.max;
      if (!p.choices.empty()) pj["choices"] = p.choices;
      n["params"].push_back(pj);
    }
    nodes.push_back(n);
  }
  json types = json::array();
  for (const auto& [name, t] : types_) {
    json tj{{"name", name}, {"version", t.version}, {"doc", t.doc}, {"exports", exporter_extensions(name)}};
    types.push_back(tj);
  }
  return json{{"nodes", nodes}, {"types", types}};
}

}  // namespace patina
