// Fuzz harness: the .pmr hierarchy reader (nodes/multires/surface_io.cpp read_pmr), and what a
// load-multires node's consumers do first with the surface read: export every level.
#include "framework/errors.h"
#include "nodes/geometry/multires.h"
#include "tests/fuzz/fuzz_target.h"

PATINA_FUZZ_TARGET(pmr) {
  const auto file = patina::fuzz::write_scratch("input.pmr", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const patina::MultiresSurface s = patina::read_pmr(file.string());
    const auto out = patina::fuzz::scratch_dir();
    for (int l = 0; l < int(s.levels.size()); ++l) patina::write_level_obj(s, l, (out / "level.obj").string());
    if (!s.levels.empty()) {
      patina::write_finest_ply(s, (out / "finest.ply").string(), false);
      patina::write_finest_ply(s, (out / "limit.ply").string(), true);
    }
  } catch (const patina::Error&) {
  }
}
