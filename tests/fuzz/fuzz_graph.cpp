// Fuzz harness: the YAML graph loader with command-line overrides (framework/graph.cpp, as
// app/main.cpp calls it for `patina run --set ... --input ...`). The input is the graph text,
// optionally followed by a line "#@overrides" and lines "set NODE.PARAM=VALUE" or
// "input NAME=PATH". The graph's folder holds a file mesh.ply for inputs to name.
#include <memory>
#include <vector>

#include "framework/errors.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "tests/fuzz/fuzz_target.h"

PATINA_FUZZ_TARGET(graph) {
  static const patina::Registry& registry = []() -> const patina::Registry& {
    patina::fuzz::write_scratch("mesh.ply", "ply\n");
    return patina::fuzz::registry();
  }();
  std::string_view in(reinterpret_cast<const char*>(data), size);
  const std::string_view sep = "\n#@overrides\n";
  const auto cut = in.find(sep);
  patina::GraphOverrides ov;
  if (cut != std::string_view::npos) {
    std::string_view rest = in.substr(cut + sep.size());
    while (!rest.empty()) {
      auto e = rest.find('\n');
      std::string_view line = rest.substr(0, e);
      rest = e == std::string_view::npos ? std::string_view() : rest.substr(e + 1);
      if (line.rfind("set ", 0) == 0) ov.sets.emplace_back(line.substr(4));
      else if (line.rfind("input ", 0) == 0) ov.inputs.emplace_back(line.substr(6));
    }
  }
  try {
    auto g = patina::load_graph_text(std::string(in.substr(0, cut)), "fuzz.yaml", patina::fuzz::scratch_dir(),
                                     registry, ov);
    // what `patina run` and `patina graph dot` do next with a loaded graph, short of running it
    (void)g.topological_order();
    (void)g.to_dot();
  } catch (const patina::Error&) {
  }
}
