#include "nodes/metrics/metrics.h"
#include "nodes/register.h"

namespace patina {

void register_metrics_nodes(Registry& registry) {
  registry.add_type(error_field_type());
  registry.add_exporter(
      ErrorField::kTypeName, ".ply",
      "binary PLY of the output surface with a per-vertex double property 'error' (distance "
      "to the input)",
      [](const Value& v, const std::filesystem::path& path) {
        write_error_field_ply(value_as<ErrorField>(v), path);
      });
  // its port types (TriMesh, QuadMesh, PolyMesh, MultiresSurface) are registered earlier in
  // register_all; Registry::add_node refuses a node whose port type is missing
  NodeSpec spec = make_metrics_spec();
  registry.add_node(std::move(spec));
}

}  // namespace patina
