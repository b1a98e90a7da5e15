// TEMPORARY: lets `patina` link until the io module's nodes (load_mesh.cpp,
// smooth_normals.cpp) land; deleted by that merge.
#include "nodes/register.h"

namespace patina {
void register_io_nodes(Registry&) {}
void register_smooth_normals(Registry&) {}
}  // namespace patina
