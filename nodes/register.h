#pragma once
//! The explicit list of everything nodes/ registers (STYLE.md: no static registrars).
#include "framework/registry.h"

namespace patina {

void register_all(Registry& registry);

// One function per module; each lives in its module's files.
void register_types(Registry& registry);             // nodes/types.cpp
void register_io_nodes(Registry& registry);          // nodes/load_mesh.cpp, save_mesh.cpp
void register_smooth_normals(Registry& registry);    // nodes/smooth_normals.cpp
void register_segmentation_nodes(Registry& registry);  // nodes/segmentation_register.cpp
void register_domain_nodes(Registry& registry);      // nodes/domain_register.cpp
void register_resample_nodes(Registry& registry);    // nodes/resample_register.cpp
void register_metrics_nodes(Registry& registry);     // nodes/metrics_register.cpp
void register_atlas_nodes(Registry& registry);       // nodes/atlas_register.cpp

}  // namespace patina
