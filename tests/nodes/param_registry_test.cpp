// Every parameter of every registered node, walked from the registry: the catalogue, the
// parsing of YAML values and --set strings, the range checks and the cache key agree with the
// node's ParamSpec, and every parameter reaches its own member of the node's Params struct
// (through the node's ParamBinding) and back.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "framework/hash.h"
#include "framework/params.h"
#include "framework/registry.h"
#include "nodes/register.h"

namespace patina {
namespace {

using nlohmann::json;

const Registry& registry() {
  static const Registry r = [] {
    Registry x;
    register_all(x);
    return x;
  }();
  return r;
}

std::map<std::string, json> defaults_of(const NodeSpec& spec) {
  std::map<std::string, json> m;
  for (auto& p : spec.params) m[p.name] = p.default_value;
  return m;
}

Hash128 key_of(const NodeSpec& spec, const std::map<std::string, json>& values) {
  Hasher h;
  ParamSet(values).hash_into(h, spec.params);
  return h.digest();
}

// A valid value different from the default, or null when the kind has none to offer.
json other_value(const ParamSpec& p) {
  const auto& d = p.default_value;
  switch (p.kind) {
    case ParamKind::Bool: return !d.get<bool>();
    case ParamKind::Choice:
      for (auto& c : p.choices)
        if (c != d.get<std::string>()) return c;
      return nullptr;
    case ParamKind::Int: {
      const long long v = d.get<long long>();
      if (!p.max || v + 1 <= *p.max) return v + 1;
      if (!p.min || v - 1 >= *p.min) return v - 1;
      return nullptr;
    }
    case ParamKind::Real: {
      const double v = d.get<double>();
      const double hi = p.max ? *p.max : v + 1, lo = p.min ? *p.min : v - 1;
      const double x = hi > v ? v + 0.5 * (hi - v) : lo < v ? v - 0.5 * (v - lo) : v;
      return x != v ? json(x) : json(nullptr);
    }
    case ParamKind::String: return d.get<std::string>() + "x";
    case ParamKind::Json: return nullptr;  // validated by the node itself
  }
  return nullptr;
}

// Values the range must refuse.
std::vector<json> bad_values(const ParamSpec& p) {
  std::vector<json> out;
  if (p.kind == ParamKind::Int || p.kind == ParamKind::Real) {
    const double step = p.kind == ParamKind::Int ? 1 : std::max(1e-9, 1e-6 * (p.max && p.min ? *p.max - *p.min : 1));
    // bounds beyond 2^52 (a seed's) are not exact as doubles: step over them by a factor
    auto below = [&](double b) {
      if (std::fabs(b) > 0x1p52) return json(b > 0 ? b / 2 : b * 2);
      return p.kind == ParamKind::Int ? json((long long)b - 1) : json(b - step);
    };
    auto above = [&](double b) {
      if (std::fabs(b) > 0x1p52) return json(b > 0 ? b * 2 : b / 2);
      return p.kind == ParamKind::Int ? json((long long)b + 1) : json(b + step);
    };
    if (p.min) out.push_back(below(*p.min));
    if (p.max) out.push_back(above(*p.max));
    out.push_back("seven");
  }
  if (p.kind == ParamKind::Choice) out.push_back("no-such-choice");
  if (p.kind == ParamKind::Bool) out.push_back(3);
  return out;
}

TEST(ParamRegistry, CatalogueListsEveryParameterAsDeclared) {
  const json cat = registry().catalogue_json();
  ASSERT_TRUE(cat.contains("nodes"));
  std::size_t nodes = 0, params = 0;
  for (const auto& n : cat["nodes"]) {
    const NodeSpec* spec = registry().node(n["type"].get<std::string>());
    ASSERT_NE(spec, nullptr) << n["type"];
    ++nodes;
    ASSERT_EQ(n["params"].size(), spec->params.size()) << spec->type;
    for (std::size_t k = 0; k < spec->params.size(); ++k) {
      const auto& p = spec->params[k];
      const auto& c = n["params"][k];
      SCOPED_TRACE(spec->type + "." + p.name);
      EXPECT_EQ(c["name"], p.name);
      EXPECT_EQ(c["default"], p.default_value);
      EXPECT_EQ(c["kind"], to_string(p.kind));
      EXPECT_EQ(c.contains("min"), p.min.has_value());
      EXPECT_EQ(c.contains("max"), p.max.has_value());
      if (p.min) {
        EXPECT_EQ(c["min"].get<double>(), *p.min);
      }
      if (p.max) {
        EXPECT_EQ(c["max"].get<double>(), *p.max);
      }
      ++params;
    }
  }
  EXPECT_EQ(nodes, registry().node_types().size());
  EXPECT_GT(params, 60u);
}

TEST(ParamRegistry, YamlSetStringsRangesAndCacheKeysAgree) {
  for (const auto& type : registry().node_types()) {
    const NodeSpec& spec = *registry().node(type);
    const auto defaults = defaults_of(spec);
    const Hash128 base = key_of(spec, defaults);
    for (const auto& p : spec.params) {
      SCOPED_TRACE(type + "." + p.name);
      EXPECT_EQ(p.validate(p.default_value), p.default_value) << "the default is not canonical";
      const json v = other_value(p);
      if (v.is_null()) continue;
      // a YAML scalar as written in a graph, and the same value as a --set string
      const YAML::Node y = YAML::Load(v.is_string() ? v.get<std::string>() : v.dump());
      const json from_yaml = p.kind == ParamKind::Bool   ? json(y.as<bool>())
                             : p.kind == ParamKind::Int  ? json(y.as<long long>())
                             : p.kind == ParamKind::Real ? json(y.as<double>())
                                                         : json(y.as<std::string>());
      EXPECT_EQ(p.validate(from_yaml), v);
      EXPECT_EQ(p.parse_text(v.is_string() ? v.get<std::string>() : v.dump()), v);
      for (const auto& bad : bad_values(p)) EXPECT_THROW(p.validate(bad), std::invalid_argument) << bad.dump();
      auto changed = defaults;
      changed[p.name] = v;
      if (p.affects_result)
        EXPECT_NE(key_of(spec, changed), base) << "changing it does not change the cache key";
      else
        EXPECT_EQ(key_of(spec, changed), base) << "declared no_effect but changes the cache key";
    }
  }
}

TEST(ParamRegistry, EveryParameterReachesItsOwnMember) {
  std::set<std::string> unbound;
  int bound = 0;
  for (const auto& type : registry().node_types()) {
    const NodeSpec& spec = *registry().node(type);
    if (!spec.bound_params) {
      if (!spec.params.empty()) unbound.insert(type);
      continue;
    }
    ++bound;
    const auto defaults = defaults_of(spec);
    EXPECT_EQ(spec.bound_params(ParamSet(defaults)), json(defaults)) << type << ": the struct's defaults differ";
    for (const auto& p : spec.params) {
      SCOPED_TRACE(type + "." + p.name);
      const json v = other_value(p);
      if (v.is_null()) continue;
      auto changed = defaults;
      changed[p.name] = v;
      // one member per name: a second name bound to the same member would overwrite it
      EXPECT_EQ(spec.bound_params(ParamSet(changed)), json(changed));
    }
  }
  EXPECT_GE(bound, 16);
  // a node with parameters but no binding would write its schema and copy lines by hand
  EXPECT_EQ(unbound, std::set<std::string>());
}


// The executor's cache key of every node type: a graph of that one node, each input wired to a
// graph input, changes its key when any input's content, any result-affecting parameter, or
// the presence of an optional input changes.
// The project's registry with one node type's version one higher.
Registry with_version_bumped(const std::string& node_type) {
  Registry r;
  for (const auto& t : registry().type_names())
    if (!r.type(t)) r.add_type(*registry().type(t));
  for (const auto& n : registry().node_types()) {
    NodeSpec spec = *registry().node(n);
    if (n == node_type) ++spec.version;
    r.add_node(std::move(spec));
  }
  return r;
}

TEST(NodeKeys, EveryNodeTypesKeyCoversItsVersionEachInputAndEachParameter) {
  const Cache no_cache{std::filesystem::path()};
  const Executor ex(registry(), no_cache);
  int checked = 0;
  for (const auto& type : registry().node_types()) {
    const NodeSpec& spec = *registry().node(type);
    SCOPED_TRACE(type);
    // each input port reads its own small file; `other` names a port whose file differs
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("patina_keys_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    auto file_for = [&](const std::string& port, bool other) {
      auto f = dir / (port + (other ? ".other" : "") + ".bin");
      std::ofstream(f, std::ios::binary | std::ios::trunc) << port << (other ? " changed" : "");
      return f;
    };
    auto key_of_graph = [&](const std::map<std::string, json>& params, const std::string& omit,
                            const std::string& other, const Executor* with = nullptr) {
      Graph g;
      NodeDecl d;
      d.id = "n";
      d.type = type;
      d.params = ParamSet(params);
      for (const auto& port : spec.inputs) {
        if (port.name == omit) continue;
        g.inputs.push_back({port.name, file_for(port.name, port.name == other), {}});
        Wire w;
        w.from_input = true;
        w.node = port.name;
        d.in[port.name] = w;
      }
      g.nodes.push_back(d);
      return (with ? *with : ex).keys(g).at("n");
    };
    const auto defaults = defaults_of(spec);
    const Hash128 base = key_of_graph(defaults, "", "");
    EXPECT_EQ(key_of_graph(defaults, "", ""), base) << "the key is not a function of its parts";
    const Registry bumped = with_version_bumped(type);
    const Executor bumped_ex(bumped, no_cache);
    EXPECT_NE(key_of_graph(defaults, "", "", &bumped_ex), base) << "version";
    for (const auto& port : spec.inputs) {
      EXPECT_NE(key_of_graph(defaults, "", port.name), base) << "input " << port.name;
      if (port.optional) {
        EXPECT_NE(key_of_graph(defaults, port.name, ""), base) << "optional input " << port.name;
      }
    }
    for (const auto& p : spec.params) {
      const json v = other_value(p);
      if (v.is_null() || !p.affects_result) continue;
      auto changed = defaults;
      changed[p.name] = v;
      EXPECT_NE(key_of_graph(changed, "", ""), base) << "param " << p.name;
    }
    std::filesystem::remove_all(dir);
    ++checked;
  }
  EXPECT_EQ(checked, int(registry().node_types().size()));
  EXPECT_GT(checked, 15);
}

}  // namespace
}  // namespace patina
