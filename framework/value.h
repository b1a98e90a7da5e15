#pragma once
//! Immutable values carried on ports, and the registry of their types (docs/architecture.md, "Value types").
//! The framework owns the mechanism (hash, serialize, export hooks); geometric types live
//! in nodes/ and register themselves through `Registry::add_type`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>
#include <string_view>

#include <nlohmann/json.hpp>

#include "framework/binary.h"
#include "framework/hash.h"

namespace patina {

class Value {
 public:
  virtual ~Value() = default;
  virtual std::string_view type_name() const = 0;
};
using ValuePtr = std::shared_ptr<const Value>;

//! A node's result as the shared, immutable value the runtime passes on.
template <class T>
ValuePtr share_value(T v) {
  return std::make_shared<const T>(std::move(v));
}

//! How one value type is cached and exported. `write`/`read` are a versioned binary
//! round trip (read must reproduce the value exactly); `version` bumps invalidate old entries.
struct ValueType {
  std::string name;
  std::uint32_t version = 1;
  std::string doc;
  std::function<void(const Value&, BinaryWriter&)> write;
  std::function<ValuePtr(BinaryReader&)> read;
};

//! Writes a value to a file; the format is chosen by extension (".ply", ".vtp", ...).
using Exporter = std::function<void(const Value&, const std::filesystem::path&)>;

class NodeInputs;
//! An exporter that also needs the inputs of the node that produced the value (a Partition
//! is written as a PLY of the mesh it labels: the producer's TriMesh input supplies it).
using ContextExporter =
    std::function<void(const Value&, const NodeInputs& producer_inputs, const std::filesystem::path&)>;

//! Checked downcast; throws GraphError naming both types on mismatch.
template <class T>
const T& value_as(const Value& v) {
  if (v.type_name() != T::kTypeName) {
    throw std::runtime_error("value of type '" + std::string(v.type_name()) + "' where '" +
                             std::string(T::kTypeName) + "' was expected");
  }
  return static_cast<const T&>(v);
}

//! Helper base for concrete types: `struct TriMesh : TypedValue<TriMesh> { static constexpr
//! const char* kTypeName = "TriMesh"; ... }`.
template <class Derived>
class TypedValue : public Value {
 public:
  std::string_view type_name() const override { return Derived::kTypeName; }
};

//! A file handed to the graph (`inputs:`). Keyed by content, never by path.
struct FileValue : TypedValue<FileValue> {
  static constexpr const char* kTypeName = "File";
  std::filesystem::path path;  //!< absolute, for reading; not part of any key
  Hash128 content;             //!< XXH3-128 of the bytes (plus declared sidecar files)
};

//! A JSON-like table of numbers, e.g. what the metrics node measures. Any object of the form
//! {"bins": [...], "counts": [...]} is drawn as a histogram by the reports.
struct Metrics : TypedValue<Metrics> {
  static constexpr const char* kTypeName = "Metrics";
  nlohmann::json data = nlohmann::json::object();
};

//! The files an exporter wrote for one declared output (paths relative to the output folder,
//! with their bytes), kept in the cache so that a warm run copies them instead of decoding the
//! value and encoding the files again (docs/framework.md, "Outputs").
struct ExportedFiles : TypedValue<ExportedFiles> {
  static constexpr const char* kTypeName = "ExportedFiles";
  std::vector<std::pair<std::string, std::string>> files;  //!< (relative path, bytes), sorted by path
};

}  // namespace patina
