#pragma once
// The mesh-reader harnesses' shared body: the input is the file, read without and with repair.
#include <string>
#include <string_view>

#include "framework/errors.h"
#include "nodes/io/mesh_io.h"
#include "tests/fuzz/fuzz_target.h"

namespace patina::fuzz {

inline void load_both_ways(const std::filesystem::path& file) {
  for (bool repair : {false, true}) {
    try {
      LoadMeshOptions o;
      o.repair = repair;
      (void)load_mesh_file(file.string(), o);
    } catch (const patina::Error&) {
    }
  }
}

}  // namespace patina::fuzz
