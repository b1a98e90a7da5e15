#pragma once
//! Node specifications: a pure function of typed inputs and parameters (docs/architecture.md, "Nodes, specs and the registry").
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "framework/errors.h"
#include "framework/params.h"
#include "framework/value.h"

namespace patina {

struct PortSpec {
  std::string name;
  std::string type;  //!< a registered value type name, e.g. "TriMesh"
  std::string doc;
  bool optional = false;  //!< inputs only
};

//! What a running node may ask of the runtime. Progress and log go to stderr; nothing here
//! may influence results.
class Context {
 public:
  virtual ~Context() = default;
  virtual const std::string& node_id() const = 0;
  //! fraction in [0, 1] of the node's main loop; drawn as a progress bar when slow
  virtual void progress(double fraction) = 0;
  virtual void log(const std::string& message) = 0;
  //! true once the run was cancelled; long loops may poll it and throw
  virtual bool cancelled() const { return false; }
  //! the run's output folder (`--out`), for side-effect nodes such as save-mesh
  virtual std::filesystem::path output_dir() const { return {}; }
};

//! A context that does nothing, for calling node functions from tests and benchmarks.
class NullContext : public Context {
 public:
  const std::string& node_id() const override { return id_; }
  void progress(double) override {}
  void log(const std::string&) override {}

 private:
  std::string id_ = "test";
};

class NodeInputs {
 public:
  NodeInputs() = default;
  explicit NodeInputs(std::map<std::string, ValuePtr> v) : values_(std::move(v)) {}
  bool has(const std::string& port) const { return values_.count(port) && values_.at(port); }
  const ValuePtr& ptr(const std::string& port) const;
  template <class T>
  const T& get(const std::string& port) const {
    return value_as<T>(*ptr(port));
  }
  template <class T>
  const T* get_opt(const std::string& port) const {
    return has(port) ? &value_as<T>(*values_.at(port)) : nullptr;
  }
  template <class T>
  std::shared_ptr<const T> shared(const std::string& port) const {
    get<T>(port);  // type check
    return std::static_pointer_cast<const T>(ptr(port));
  }
  const std::map<std::string, ValuePtr>& values() const { return values_; }

 private:
  std::map<std::string, ValuePtr> values_;
};

using NodeOutputs = std::map<std::string, ValuePtr>;
using NodeFn = std::function<NodeOutputs(const NodeInputs&, const ParamSet&, Context&)>;

struct NodeSpec {
  std::string type;           //!< kebab-case, e.g. "smooth-normals"
  std::uint32_t version = 1;  //!< bump when results change
  std::string doc;            //!< one line
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  std::vector<ParamSpec> params;
  NodeFn run;
  //! writes files (save-mesh): never cached, runs whenever its inputs are available
  bool side_effect = false;
  //! For parameters declared by a ParamBinding: reads a ParamSet into the node's Params struct
  //! and writes the struct back as {name: value}. The registry's self-check compares it with
  //! `params` (every parameter reaches its own member); empty for nodes without a binding.
  std::function<nlohmann::json(const ParamSet&)> bound_params;

  const PortSpec* input(const std::string& name) const;
  const PortSpec* output(const std::string& name) const;
  const ParamSpec* param(const std::string& name) const;
};

}  // namespace patina
