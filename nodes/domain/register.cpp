#include "nodes/geometry/domain.h"
#include "nodes/domain/extract.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/register.h"

namespace patina {

void register_domain_nodes(Registry& registry) {
  register_domain_types(registry);
  registry.add_node(make_extract_spec());
  registry.add_node(make_quadrangulate_spec());
}

}  // namespace patina
