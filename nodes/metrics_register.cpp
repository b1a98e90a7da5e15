#include "nodes/metrics.h"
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
  registry.add_node(make_metrics_spec());
}

}  // namespace patina
