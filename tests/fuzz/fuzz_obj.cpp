// Fuzz harness: the .obj reader with its material library (nodes/io/mesh_io.cpp). The input is
// the OBJ text, optionally followed by a line "#@mtl" and the text of `m.mtl` beside it
// (which the OBJ names with `mtllib m.mtl`, or not).
#include "tests/fuzz/fuzz_mesh.h"

PATINA_FUZZ_TARGET(obj) {
  std::string_view in(reinterpret_cast<const char*>(data), size);
  const std::string_view sep = "\n#@mtl\n";
  const auto cut = in.find(sep);
  const std::string_view obj = in.substr(0, cut);
  const std::string_view mtl = cut == std::string_view::npos ? std::string_view() : in.substr(cut + sep.size());
  std::error_code ec;
  std::filesystem::remove(patina::fuzz::scratch_dir() / "m.mtl", ec);
  if (cut != std::string_view::npos) patina::fuzz::write_scratch("m.mtl", mtl);
  patina::fuzz::load_both_ways(patina::fuzz::write_scratch("input.obj", obj));
}
