#pragma once
//! The explicit list of everything nodes/ registers (docs/style.md: no static registrars).
#include "framework/registry.h"

namespace patina {

void register_all(Registry& registry);

// One function per module; each lives in its module's files.
void register_types(Registry& registry);             // nodes/geometry/types.cpp
void register_value_exporters(Registry& registry);   // nodes/io/exporters.cpp
void register_io_nodes(Registry& registry);          // nodes/io/load_mesh.cpp, save_mesh.cpp
void register_smooth_normals(Registry& registry);    // nodes/segmentation/smooth_normals.cpp
void register_segmentation_nodes(Registry& registry);  // nodes/segmentation/register.cpp
void register_domain_nodes(Registry& registry);      // nodes/domain/register.cpp
void register_resample_nodes(Registry& registry);    // nodes/multires/register.cpp
void register_metrics_nodes(Registry& registry);     // nodes/metrics/register.cpp
void register_atlas_nodes(Registry& registry);       // nodes/paint/register.cpp

}  // namespace patina
