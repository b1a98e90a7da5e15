#pragma once
//! Sweeps (docs/architecture.md, "The runtime"): the grid of a graph's `sweep:` section (parameter lists ×
//! input-file lists) runs variant by variant against one cache, so upstream work is shared;
//! one table (CSV, JSON, Markdown) has a row per variant: the varied values, then every
//! scalar metric of every Metrics output.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/executor.h"

namespace patina {

struct SweepVariant {
  std::string name;  //!< "v01", ...
  std::vector<std::pair<std::string, nlohmann::json>> values;  //!< varied key -> value
  Graph graph;
};

//! All variants of a graph with a sweep section, in row-major grid order (inputs outermost).
std::vector<SweepVariant> sweep_variants(const Graph& graph, const Registry& registry);

struct SweepResult {
  nlohmann::json rows = nlohmann::json::array();  //!< one object per variant
  std::vector<std::string> columns;
  //! per node id: how many variants computed (miss) / reused (hit) it
  std::vector<std::tuple<std::string, int, int>> node_counts;
  //! the sweep's `table:` (and `reference:`) as Markdown; empty without a `table:`
  std::string summary;
};

//! Runs every variant; writes DIR/<variant>/report.* and DIR/sweep.{csv,json,md}.
SweepResult run_sweep(const Graph& graph, const Registry& registry, const Cache& cache, const ExecOptions& options,
                      const std::filesystem::path& dir);

std::string sweep_csv(const SweepResult& r);
std::string sweep_markdown(const SweepResult& r);
//! The `table:` columns of the rows (numbers to 4 significant digits, absent keys as "—"),
//! then the `reference:` rows under their title. Keys absent from every row are listed.
std::string sweep_summary_markdown(const SweepResult& r, const SweepDecl& decl);

}  // namespace patina
