#pragma once
//! Run reports: report.json (inputs with hashes, graph hash, program version, per-node
//! params / cache status / seconds, metrics of every Metrics output), report.md and a
//! self-contained report.html (no network; histograms as inline SVG; renders embedded
//! when present in DIR/renders/).
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "framework/executor.h"

namespace patina {

class Cache;

extern const char* const kPatinaVersion;

nlohmann::json report_json(const Graph& graph, const RunReport& run);
//! Writes report.json, report.md, report.html into dir (created if needed).
void write_reports(const std::filesystem::path& dir, const Graph& graph, const RunReport& run);
std::string report_markdown(const nlohmann::json& report);
std::string report_html(const nlohmann::json& report, const std::filesystem::path& dir);

//! `&`, `<`, `>` and `"` as HTML entities.
std::string html_escape(const std::string& s);
//! Writes a file under a temporary name of this process, then renames it into place: readers
//! see the old file or the new one, never a part. \throw IoError naming the file
void write_text_atomic(const std::filesystem::path& file, const std::string& text);

//! Writes every declared output of the graph into dir, staged and renamed into place (an
//! output is either as it was or complete). `keys` gives each node's cache key. With an
//! enabled `cache`, an output written before from the same key, port and file name is copied
//! from its ExportedFiles entry; the others are exported from their values — `values()` is
//! called at the first of them and returns a run that holds them (empty: `keys` holds them) —
//! and stored as entries for the next run. A store that fails is a warning on stderr.
void write_outputs(const std::filesystem::path& dir, const Graph& graph, const RunReport& keys,
                   const Registry& registry, const Cache* cache = nullptr,
                   const std::function<const RunReport&()>& values = {});
//! The cache key of the files written for one declared output.
Hash128 export_key(const Hash128& node_key, const std::string& port, const std::string& file);
//! Writes one value to a file, format by extension. \throw IoError naming the choices
void export_value(const Value& value, const std::filesystem::path& file, const Registry& registry);
//! Same, for values that need their producer's inputs (see ContextExporter).
void export_value_with_context(const Value& value, const NodeInputs& producer_inputs,
                               const std::filesystem::path& file, const Registry& registry);
//! The loaded input values of a node of a finished run (those the run kept).
NodeInputs producer_inputs(const Graph& graph, const RunReport& run, const std::string& node_id);

}  // namespace patina
