// Shared by every harness (linked into each libFuzzer executable and into the replay test).
#include <unistd.h>

#include <fstream>
#include <memory>

#include "framework/registry.h"
#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/register.h"
#include "tests/fuzz/fuzz_target.h"

namespace patina {
NodeSpec make_load_multires_spec();  // nodes/multires/surface_io.cpp
}

namespace patina::fuzz {

std::filesystem::path write_scratch(const std::string& name, std::string_view bytes) {
  auto p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  return p;
}

const Registry& registry() {
  static const std::unique_ptr<Registry> r = [] {
    auto reg = std::make_unique<Registry>();
    register_types(*reg);
    register_value_exporters(*reg);
    register_multires_type(*reg);
    register_domain_types(*reg);
    register_io_nodes(*reg);
    register_smooth_normals(*reg);
    reg->add_node(make_load_multires_spec());
    return reg;
  }();
  return *r;
}

}  // namespace patina::fuzz
