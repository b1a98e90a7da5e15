#include "nodes/io/load_constraints.h"
#include "nodes/register.h"
#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"

namespace patina {

void register_segmentation_nodes(Registry& registry) {
  registry.add_node(make_detect_features_spec());
  registry.add_node(make_load_constraints_spec());
  registry.add_node(make_normal_cvt_spec());
  registry.add_node(make_sample_regions_spec());
  registry.add_node(make_spatial_cvt_spec());
  registry.add_node(make_cleanup_spec());
}

}  // namespace patina
