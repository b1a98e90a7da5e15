// Fuzz harness: the .off reader (nodes/io/mesh_io.cpp read_raw_mesh / load_mesh_file).
#include "tests/fuzz/fuzz_mesh.h"

PATINA_FUZZ_TARGET(off) {
  const auto file = patina::fuzz::write_scratch("input.off", std::string_view(reinterpret_cast<const char*>(data), size));
  patina::fuzz::load_both_ways(file);
}
