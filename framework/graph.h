#pragma once
//! A graph is plain data (taskflow style): inputs, node declarations with wiring and
//! parameters, outputs and an optional sweep. `load_graph` parses YAML and validates
//! everything against a Registry before anything runs; problems are ConfigErrors of the
//! form `file:line:col: message`.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/hash.h"
#include "framework/params.h"

namespace patina {

class Registry;

struct SourceLoc {
  std::string file;
  int line = 0, col = 0;  //!< 1-based; 0 = unknown
  std::string str() const;  //!< "file:line:col"
};

//! One end of a wire: `node.port`, or a graph input written `inputs.name`.
struct Wire {
  bool from_input = false;
  std::string node;  //!< node id, or the input's name when from_input
  std::string port;  //!< empty when from_input
  SourceLoc loc;
  std::string str() const;
};

struct GraphInput {
  std::string name;
  std::filesystem::path path;  //!< absolute (resolved against the YAML file's folder)
  SourceLoc loc;
};

struct NodeDecl {
  std::string id;
  std::string type;
  std::map<std::string, Wire> in;  //!< input port -> source
  ParamSet params;                 //!< effective: defaults filled in, validated
  std::map<std::string, SourceLoc> param_locs;
  SourceLoc loc;
};

struct OutputDecl {
  std::string file;  //!< relative to the output folder; extension picks the format
  Wire source;
};

struct SweepDecl {
  //! "node.param" -> values (canonical, validated)
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> params;
  //! input name -> alternative files (absolute)
  std::vector<std::pair<std::string, std::vector<std::filesystem::path>>> inputs;
  //! optional summary table: (column label, row key of the sweep table), in order
  std::vector<std::pair<std::string, std::string>> table;
  //! optional reference numbers printed beside the summary (e.g. a paper's table)
  std::string reference_title;
  std::vector<std::string> reference_columns;
  std::vector<std::vector<nlohmann::json>> reference_rows;
  SourceLoc loc;
};

struct Graph {
  std::filesystem::path file;  //!< absolute path of the YAML file (empty if from a string)
  Hash128 file_hash;
  std::vector<GraphInput> inputs;
  std::vector<NodeDecl> nodes;  //!< in file order
  std::vector<OutputDecl> outputs;
  std::optional<SweepDecl> sweep;

  const NodeDecl* node(const std::string& id) const;
  NodeDecl* node(const std::string& id);
  const GraphInput* input(const std::string& name) const;
  //! node ids in a deterministic topological order (file order among ready nodes)
  std::vector<std::string> topological_order() const;
  //! ids of `id` and everything it depends on
  std::vector<std::string> ancestors_of(const std::string& id) const;
  std::string to_dot() const;
};

//! Overrides given on the command line.
struct GraphOverrides {
  std::vector<std::string> inputs;  //!< "name=path" (path relative to the current folder)
  std::vector<std::string> sets;    //!< "node.param=value"
};

//! Parses and validates. \throw ConfigError listing every problem found, one per line.
Graph load_graph(const std::filesystem::path& file, const Registry& registry,
                 const GraphOverrides& overrides = {});
//! Same, from text (file name used in messages; relative paths resolve against base_dir).
Graph load_graph_text(const std::string& text, const std::string& file_name,
                      const std::filesystem::path& base_dir, const Registry& registry,
                      const GraphOverrides& overrides = {});

//! Applies one "node.param=value" override to a validated graph. \throw ConfigError
void apply_set(Graph& g, const Registry& registry, const std::string& assignment,
               const std::string& where = "--set");

//! "id.port" or "id" (single output) -> (id, port), as `--node` and the Python module's results
//! address values. `ext` (export): a node with several outputs given without .PORT means its first
//! output that has an exporter for that file extension (resample's `surface` for .obj / .ply /
//! .pmr). `where` starts the messages (default "--node SPEC"). \throw ConfigError
std::pair<std::string, std::string> resolve_node_port(const Graph& g, const Registry& r, const std::string& spec,
                                                      const std::string& ext = "", const std::string& where = "");

}  // namespace patina
