#include "nodes/register.h"

namespace patina {

void register_all(Registry& registry) {
  register_types(registry);
  register_value_exporters(registry);
  register_io_nodes(registry);
  register_smooth_normals(registry);
  register_segmentation_nodes(registry);
  register_domain_nodes(registry);
  register_resample_nodes(registry);
  register_metrics_nodes(registry);
  register_atlas_nodes(registry);
}

}  // namespace patina
