#pragma once
//! The explicit registry of value types, exporters and node specs. Registration is one line
//! per node in nodes/register.cpp (static registrars get dropped from static libraries).
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "framework/node.h"
#include "framework/value.h"

namespace patina {

class Registry {
 public:
  Registry();  //!< knows the framework's own types: File, Metrics
  void add_type(ValueType type);
  void add_node(NodeSpec spec);
  //! ext includes the dot, lower case: ".ply"
  void add_exporter(const std::string& type, const std::string& ext, std::string doc,
                    Exporter fn);

  //! For values without geometry of their own; see ContextExporter. Used when no plain
  //! exporter exists for (type, ext).
  void add_context_exporter(const std::string& type, const std::string& ext, std::string doc,
                            ContextExporter fn);
  const ContextExporter* context_exporter(const std::string& type, const std::string& ext) const;

  //! Files that a file of this extension depends on (an OBJ's .mtl and textures): their
  //! contents join the input's content hash, so editing a texture invalidates the cache.
  using SidecarResolver = std::function<std::vector<std::filesystem::path>(const std::filesystem::path&)>;
  void add_sidecar_resolver(const std::string& ext, SidecarResolver fn);
  std::vector<std::filesystem::path> sidecars(const std::filesystem::path& file) const;
  //! content hash of an input file plus its sidecars
  Hash128 hash_input_file(const std::filesystem::path& file) const;

  const ValueType* type(const std::string& name) const;
  const NodeSpec* node(const std::string& type) const;
  const Exporter* exporter(const std::string& type, const std::string& ext) const;
  std::vector<std::string> exporter_extensions(const std::string& type) const;
  std::vector<std::string> node_types() const;  //!< sorted
  std::vector<std::string> type_names() const;  //!< sorted
  //! known names closest to `name` (edit distance), for "did you mean" messages
  std::vector<std::string> closest_node_types(const std::string& name, std::size_t n = 3) const;

  //! Catalogue: all nodes or one, as text (for `patina nodes`) / Markdown (README) / JSON.
  std::string catalogue_text(const std::string& only = "") const;
  std::string catalogue_markdown() const;
  nlohmann::json catalogue_json() const;

 private:
  std::map<std::string, ValueType> types_;
  std::map<std::string, NodeSpec> nodes_;
  std::map<std::string, SidecarResolver> sidecars_;
  struct ExporterEntry {
    std::string doc;
    Exporter fn;
  };
  std::map<std::string, std::map<std::string, ExporterEntry>> exporters_;
  struct ContextExporterEntry {
    std::string doc;
    ContextExporter fn;
  };
  std::map<std::string, std::map<std::string, ContextExporterEntry>> context_exporters_;
};

//! Edit distance, for suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& known,
                                       std::size_t n = 3);

}  // namespace patina
