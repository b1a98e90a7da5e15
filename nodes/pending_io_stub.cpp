// TEMPORARY: lets `patina` link until the io module (types.cpp, load_mesh.cpp,
// smooth_normals.cpp) lands; deleted by that merge.
#include "nodes/register.h"

namespace patina {
void register_types(Registry&) {}
void register_io_nodes(Registry&) {}
void register_smooth_normals(Registry&) {}
}  // namespace patina
