#include "nodes/register.h"

namespace patina {

// Filled in as the module's nodes land.
void register_metrics_nodes(Registry&) {}

}  // namespace patina
