#include "nodes/register.h"

namespace patina {

// Filled in as the module's nodes land.
void register_domain_nodes(Registry&) {}

}  // namespace patina
