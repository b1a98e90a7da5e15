#pragma once
// Shared pieces of the `patina` subcommands.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "framework/cache.h"
#include "framework/executor.h"
#include "framework/graph.h"
#include "framework/registry.h"

namespace patina::app {

struct CommonOptions {
  std::string graph;
  std::vector<std::string> inputs, sets;
  std::string cache_dir;
  bool no_cache = false;
  int threads = 0;
  bool quiet = false;
  double node_timeout = 0;
};

void add_common(CLI::App* cmd, CommonOptions& o);
std::filesystem::path cache_dir_for(const CommonOptions& o);
Graph load(const CommonOptions& o, const Registry& r);
ExecOptions exec_options(const CommonOptions& o);

//! Set by the viewer: renders every intermediate of a finished run into DIR (PNG files).
extern std::function<std::vector<std::filesystem::path>(const Graph&, const RunReport&, const std::filesystem::path&)>
    render_run;

//! Registers `patina edit` (app/edit_command.cpp).
void add_edit_command(CLI::App& app, const Registry& registry);

//! Registers the viewer subcommands (view, render) when the viewer is built.
void add_viewer_commands(CLI::App& app, const Registry& registry);

}  // namespace patina::app
