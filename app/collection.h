#pragma once
//! Collections (docs/collections.md): a manifest of scans × graphs × sweep points expanded
//! into one `patina run` job each (`patina workflow`, read by workflow/Snakefile), and one
//! table gathered from the runs' reports (`patina collect`).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "framework/registry.h"

namespace patina::app {

//! One `patina run` of a collection: one scan, one graph, one sweep point.
struct CollectionJob {
  std::string id;     //!< "SCAN/GRAPH" or "SCAN/GRAPH/KEY=VALUE,...": its folder under OUT/runs
  std::string scan, graph;
  std::vector<std::pair<std::string, std::string>> point;  //!< sweep key -> value text
  std::filesystem::path graph_file, dir;
  std::vector<std::pair<std::string, std::filesystem::path>> inputs;  //!< graph input -> file
  std::vector<std::string> sets;  //!< NODE.PARAM=VALUE, later ones win
  int threads = 1;
  long long mem_mb = 0;
  long long runtime_min = 0;
};

struct Collection {
  std::filesystem::path manifest, out, cache;
  std::vector<CollectionJob> jobs;
};

//! Reads and validates a collection manifest (every graph loaded, every override applied);
//! `out` / `cache` (when not empty) replace the manifest's. \throw ConfigError as
//! `file:line:col: what, the bad value, the likely fix`
Collection load_collection(const std::filesystem::path& manifest, const Registry& registry,
                           const std::string& out = "", const std::string& cache = "");
//! The expanded workflow workflow/Snakefile reads (docs/collections.md, "patina workflow").
nlohmann::json collection_json(const Collection& c);

//! Registers `patina workflow` and `patina collect`.
void add_collection_commands(CLI::App& app, const Registry& registry);

}  // namespace patina::app
