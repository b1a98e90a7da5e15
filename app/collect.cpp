// `patina collect DIR...`: the report.json of many runs gathered into one table
// (collection.csv, .json and an HTML page like the run report): the Table-1 columns, the
// parameters that differ between runs, timings, and failed runs as red rows with their error.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "app/collection.h"
#include "framework/errors.h"
#include "framework/report.h"
#include "framework/sweep.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace patina::app {

namespace {

//! The report's Table 1 (docs/table1.md): label, node type, output port, key in its Metrics.
struct Table1Column {
  const char* label;
  const char* node_type;
  const char* port;
  const char* key;
};
constexpr Table1Column kTable1[] = {
    {"#F", "metrics", "metrics", "input_faces"},
    {"#CF", "metrics", "metrics", "coarse_faces"},
    {"HD (% diag)", "metrics", "metrics", "hausdorff.max_upper_pct_diag"},
    {"HD lower (% diag)", "metrics", "metrics", "hausdorff.max_lower_pct_diag"},
    {"HD sampled (% diag)", "metrics", "metrics", "hausdorff.max_sampled_pct_diag"},
    {"HD sampled (% Metro)", "metrics", "metrics", "hausdorff.max_sampled_pct_metro"},
    {"mean (% diag)", "metrics", "metrics", "hausdorff.mean_pct_diag"},
    {"R_V", "metrics", "metrics", "volume_ratio"},
    {"H_S median", "metrics", "metrics", "shape_stats.median"},
    {"H_S p90", "metrics", "metrics", "shape_stats.p90"},
    {"H_V regular", "metrics", "metrics", "valence_stats.regular_interior_fraction"},
    {"failing regions", "cleanup", "report", "failing"},
};
//! Columns that describe how a run went rather than its result (they differ between two
//! runs of the same collection: machine load, what the shared cache held).
const std::vector<std::string> kTimingColumns = {"seconds", "computed", "reused"};

bool is_run_dir(const fs::path& d) {
  std::error_code ec;
  return fs::is_regular_file(d / "report.json", ec) || fs::is_regular_file(d / "job.json", ec);
}

std::vector<fs::path> find_runs(const fs::path& dir) {
  std::vector<fs::path> runs;
  if (is_run_dir(dir)) return {dir};
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
       !ec && it != end; it.increment(ec))
    if (it->is_directory(ec) && is_run_dir(it->path())) {
      runs.push_back(it->path());
      it.disable_recursion_pending();  // a run's own folders (renders/) hold no runs
    }
  std::sort(runs.begin(), runs.end());
  return runs;
}

fs::path common_parent(const std::vector<fs::path>& runs) {
  fs::path common = runs.front().parent_path();
  for (const auto& r : runs) {
    fs::path p;
    auto a = common.begin(), b = r.begin();
    for (; a != common.end() && b != r.end() && *a == *b; ++a, ++b) p /= *a;
    common = p;
  }
  return common;
}

const json* at_path(const json& j, const std::string& dotted) {
  const json* cur = &j;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    const std::string k = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(k)) return nullptr;
    cur = &(*cur)[k];
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

struct Row {
  fs::path dir;
  std::string name;
  json cells = json::object();
  std::map<std::string, json> params;  //!< NODE.PARAM -> value, from the report
  bool ok = false;
};

Row read_run(const fs::path& dir, const std::string& name) {
  Row row;
  row.dir = dir;
  row.name = name;
  row.cells["run"] = name;
  std::optional<int> exit_code;
  std::error_code ec;
  std::string error;
  if (fs::is_regular_file(dir / "job.json", ec)) {
    try {
      std::ifstream in(dir / "job.json");
      json j = json::parse(in);
      if (j.contains("exit_code") && j["exit_code"].is_number_integer()) exit_code = j["exit_code"].get<int>();
    } catch (const std::exception& e) {
      error = (dir / "job.json").string() + ": not valid JSON (" + e.what() + ")";
    }
  }
  json rep;
  if (fs::is_regular_file(dir / "report.json", ec)) {
    try {
      std::ifstream in(dir / "report.json");
      rep = json::parse(in);
      if (!rep.is_object() || !rep.contains("nodes") || !rep["nodes"].is_array())
        throw std::runtime_error("no `nodes` list: not a patina run report");
    } catch (const std::exception& e) {
      if (error.empty()) error = (dir / "report.json").string() + ": cannot read it (" + e.what() + ")";
      rep = json();
    }
  }
  bool node_failed = false;
  if (rep.is_object()) {
    if (rep.contains("graph") && rep["graph"].is_object()) row.cells["graph"] = rep["graph"].value("file", "");
    std::string ins;
    if (rep.contains("inputs") && rep["inputs"].is_array())
      for (const auto& in : rep["inputs"])
        if (in.is_object())
          ins += (ins.empty() ? "" : " ") + in.value("name", "") + "=" +
                 fs::path(in.value("path", "")).filename().string();
    row.cells["inputs"] = ins;
    int computed = 0, reused = 0;
    std::map<std::string, std::string> id_of_type;
    std::string node_errors;
    for (const auto& n : rep["nodes"]) {
      if (!n.is_object()) continue;
      const std::string id = n.value("id", ""), type = n.value("type", ""), cache = n.value("cache", "");
      id_of_type.emplace(type, id);  // the first node of each type
      if (cache == "miss") ++computed;
      if (cache == "hit") ++reused;
      if (cache == "failed") {
        node_failed = true;
        node_errors += (node_errors.empty() ? "" : "; ") + id + ": " + n.value("error", std::string("failed"));
      }
      if (n.contains("params") && n["params"].is_object())
        for (const auto& [k, v] : n["params"].items()) row.params[id + "." + k] = v;
    }
    if (!node_errors.empty()) error = node_errors;
    const json metrics = rep.value("metrics", json::object());
    for (const auto& c : kTable1) {
      auto it = id_of_type.find(c.node_type);
      if (it == id_of_type.end()) continue;
      const std::string port = it->second + "." + c.port;  // report.json keys metrics by NODE.PORT
      if (!metrics.is_object() || !metrics.contains(port)) continue;
      if (const json* v = at_path(metrics[port], c.key)) row.cells[c.label] = *v;
    }
    if (rep.contains("seconds") && rep["seconds"].is_number()) row.cells["seconds"] = rep["seconds"];
    row.cells["computed"] = computed;
    row.cells["reused"] = reused;
  }
  row.ok = rep.is_object() && !node_failed && error.empty() && (!exit_code || *exit_code == 0);
  if (!row.ok && error.empty()) {
    const std::string log_line = last_line(dir / "patina.log");
    if (!log_line.empty()) error = log_line;
    else if (exit_code && *exit_code >= 128)
      error = "exit code " + std::to_string(*exit_code) + " (killed by signal " + std::to_string(*exit_code - 128) +
              ": out of memory or a time limit?)";
    else if (exit_code) error = "exit code " + std::to_string(*exit_code);
    else error = "no report.json in " + dir.string() + " (the run did not finish)";
  }
  row.cells["status"] = row.ok ? "ok" : "failed";
  if (!error.empty()) row.cells["error"] = error;
  return row;
}

std::string html_cell(const json& v) {
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    return buf;
  }
  if (v.is_string()) return html_escape(v.get<std::string>());
  if (v.is_null()) return "";
  return html_escape(v.dump());
}

std::string collection_html(const std::vector<std::string>& columns, const std::vector<Row>& rows,
                            const fs::path& out) {
  std::size_t failed = 0;
  for (const auto& r : rows) failed += !r.ok;
  std::ostringstream s;
  s << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>Patina collection</title><style>"
    << "body{font-family:system-ui,sans-serif;margin:2em;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}"
    << "th{background:#f0f0f0}td.num{text-align:right}tr.failed td{background:#fdd;color:#a00}"
    << "th.timing{background:#f7f7e8}</style></head><body>\n";
  s << "<h1>Patina collection</h1><p>" << rows.size() << " runs, " << failed << " failed"
    << (failed ? " (red rows, with their error)" : "")
    << ". Table-1 columns as in docs/table1.md (— where a graph does not measure it); timing columns: "
       "seconds of the run, nodes computed and reused from the shared cache.</p>\n<table><tr>";
  for (const auto& c : columns) {
    const bool timing = std::find(kTimingColumns.begin(), kTimingColumns.end(), c) != kTimingColumns.end();
    s << "<th" << (timing ? " class=\"timing\"" : "") << ">" << html_escape(c) << "</th>";
  }
  s << "<th>report</th></tr>\n";
  for (const auto& r : rows) {
    s << "<tr class=\"" << (r.ok ? "ok" : "failed") << "\">";
    for (const auto& c : columns) {
      const bool has = r.cells.contains(c);
      const bool num = has && r.cells[c].is_number();
      s << "<td" << (num ? " class=\"num\"" : "") << ">" << (has ? html_cell(r.cells[c]) : std::string(r.ok ? "—" : ""))
        << "</td>";
    }
    std::error_code ec;
    if (fs::is_regular_file(r.dir / "report.html", ec))
      s << "<td><a href=\"" << html_escape((r.dir / "report.html").lexically_relative(out).generic_string())
        << "\">report</a></td>";
    else
      s << "<td></td>";
    s << "</tr>\n";
  }
  s << "</table></body></html>\n";
  return s.str();
}

}  // namespace

void add_collect_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out = "out/collection", root;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("collect",
                               "gather the report.json of runs (folders of `patina run --out`, or folders holding "
                               "them) into one table: OUT/collection.csv, .json, .html");
  c->add_option("dirs", a->dirs, "run folders, or folders searched for them")->required()->check(CLI::ExistingDirectory);
  c->add_option("--out", a->out, "where the table goes (default: out/collection)");
  c->add_option("--root", a->root, "name rows by their folder relative to this one (default: the runs' common parent)");
  c->callback([a] {
    // rows in the order given (a folder searched: its runs by path), each run once
    std::vector<fs::path> runs;
    std::set<fs::path> seen;
    for (const auto& d : a->dirs) {
      auto found = find_runs(fs::absolute(d).lexically_normal());
      if (found.empty())
        throw ConfigError(d + ": no run folder in it (a folder with the report.json that `patina run --out` writes)");
      for (auto& r : found)
        if (seen.insert(r).second) runs.push_back(r);
    }
    const fs::path root = a->root.empty() ? common_parent(runs) : fs::absolute(a->root).lexically_normal();
    std::vector<Row> rows;
    for (const auto& r : runs) {
      std::string name = r.lexically_relative(root).generic_string();
      if (name.empty() || name.rfind("..", 0) == 0) name = r.generic_string();
      rows.push_back(read_run(r, name));
    }
    // the parameters that differ between runs (of the runs that have them), in first-seen order
    std::vector<std::string> varied;
    {
      std::vector<std::string> order;
      std::map<std::string, std::set<std::string>> values;
      for (const auto& r : rows)
        for (const auto& [k, v] : r.params) {
          if (!values.count(k)) order.push_back(k);
          values[k].insert(v.dump());
        }
      for (const auto& k : order)
        if (values[k].size() > 1) varied.push_back(k);
    }
    for (auto& r : rows)
      for (const auto& k : varied)
        if (r.params.count(k)) r.cells[k] = r.params[k];
    std::vector<std::string> columns = {"run", "status", "graph", "inputs"};
    columns.insert(columns.end(), varied.begin(), varied.end());
    for (const auto& t : kTable1) columns.push_back(t.label);
    columns.insert(columns.end(), kTimingColumns.begin(), kTimingColumns.end());
    columns.push_back("error");

    const fs::path out = fs::absolute(a->out).lexically_normal();
    fs::create_directories(out);
    SweepResult table;
    table.columns = columns;
    json jrows = json::array();
    for (const auto& r : rows) {
      json cells = r.cells;
      std::error_code ec;
      if (fs::is_regular_file(r.dir / "report.html", ec))
        cells["report"] = (r.dir / "report.html").lexically_relative(out).generic_string();
      table.rows.push_back(cells);
      jrows.push_back(cells);
    }
    table.columns.push_back("report");
    write_text_atomic(out / "collection.csv", sweep_csv(table));
    write_text_atomic(out / "collection.json",
                      json{{"columns", table.columns}, {"timing_columns", kTimingColumns}, {"rows", jrows}}.dump(2) + "\n");
    write_text_atomic(out / "collection.html", collection_html(columns, rows, out));
    std::size_t failed = 0;
    for (const auto& r : rows) failed += !r.ok;
    std::printf("collection: %zu runs, %zu failed: %s (also .csv, .json)\n", rows.size(), failed,
                (out / "collection.html").string().c_str());
  });
}

}  // namespace patina::app
