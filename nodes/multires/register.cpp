#include "framework/node.h"
#include "nodes/geometry/multires.h"
#include "nodes/register.h"

namespace patina {

NodeSpec make_resample_spec();       // nodes/multires/resample.cpp
NodeSpec make_edit_spec();           // nodes/multires/edit.cpp
NodeSpec make_load_multires_spec();  // nodes/multires/surface_io.cpp

void register_resample_nodes(Registry& registry) {
  register_multires_type(registry);
  // resample's inputs PolyMesh / QuadMesh are registered by the domain module (earlier in
  // register_all); without them the node cannot be declared
  if (registry.type("PolyMesh") && registry.type("QuadMesh")) registry.add_node(make_resample_spec());
  registry.add_node(make_edit_spec());
  registry.add_node(make_load_multires_spec());
}

}  // namespace patina
