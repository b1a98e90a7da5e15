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
  // The port types belong to other modules (io: TriMesh, domain: QuadMesh/PolyMesh, resample:
  // MultiresSurface), registered earlier in register_all. When one of them is missing the
  // node is left out rather than making every `patina` command fail at start-up.
  NodeSpec spec = make_metrics_spec();
  for (const auto& port : spec.inputs)
    if (!registry.type(port.type)) return;
  registry.add_node(std::move(spec));
}

}  // namespace patina
