#include "framework/sweep.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "framework/errors.h"
#include "framework/report.h"

namespace patina {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<SweepVariant> sweep_variants(const Graph& graph, const Registry& registry) {
  std::vector<SweepVariant> out;
  SweepVariant base;
  base.graph = graph;
  base.graph.sweep.reset();
  out.push_back(base);
  if (!graph.sweep) {
    out[0].name = "v01";
    return out;
  }
  for (const auto& [name, files] : graph.sweep->inputs) {
    std::vector<SweepVariant> next;
    for (const auto& v : out)
      for (const auto& f : files) {
        SweepVariant w = v;
        for (auto& in : w.graph.inputs)
          if (in.name == name) in.path = f;
        w.values.emplace_back("inputs." + name, f.filename().string());
        next.push_back(std::move(w));
      }
    out = std::move(next);
  }
  for (const auto& [key, values] : graph.sweep->params) {
    std::vector<SweepVariant> next;
    for (const auto& v : out)
      for (const auto& val : values) {
        SweepVariant w = v;
        auto dot = key.find('.');
        NodeDecl* d = w.graph.node(key.substr(0, dot));
        auto pv = d->params.values();
        pv[key.substr(dot + 1)] = val;
        d->params = ParamSet(std::move(pv));
        w.values.emplace_back(key, val);
        next.push_back(std::move(w));
      }
    out = std::move(next);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "v%02zu", i + 1);
    out[i].name = buf;
  }
  (void)registry;
  return out;
}

namespace {
void flatten_scalars(const json& v, const std::string& prefix, std::vector<std::pair<std::string, json>>& out) {
  if (v.is_object()) {
    if (v.contains("bins") && v.contains("counts")) return;  // histograms stay in the reports
    for (const auto& [k, x] : v.items()) flatten_scalars(x, prefix.empty() ? k : prefix + "." + k, out);
  } else if (!v.is_array()) {
    out.emplace_back(prefix, v);
  }
}
// header, rule, rows; with right_align, every column after the first is right-aligned
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                           bool right_align) {
  std::ostringstream s;
  s << "|";
  for (const auto& h : header) s << " " << h << " |";
  s << "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s << (right_align && i ? "---:|" : "---|");
  s << "\n";
  for (const auto& row : rows) {
    s << "|";
    for (const auto& c : row) s << " " << c << " |";
    s << "\n";
  }
  return s.str();
}
std::string cell(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();
}
}  // namespace

SweepResult run_sweep(const Graph& graph, const Registry& registry, const Cache& cache, const ExecOptions& options,
                      const fs::path& dir) {
  SweepResult result;
  auto variants = sweep_variants(graph, registry);
  Executor ex(registry, cache);
  std::map<std::string, std::pair<int, int>> counts;
  std::vector<std::string> node_order;
  std::vector<std::string> columns = {"variant"};
  auto add_col = [&](const std::string& c) {
    if (std::find(columns.begin(), columns.end(), c) == columns.end()) columns.push_back(c);
  };
  for (const auto& v : variants) {
    if (options.progress) {
      std::string what;
      for (const auto& [k, x] : v.values) what += " " + k + "=" + cell(x);
      std::fprintf(stderr, "\n== sweep %s/%zu:%s\n", v.name.c_str(), variants.size(), what.c_str());
    }
    ExecOptions o = options;
    o.summary = false;
    o.throw_on_failure = false;
    o.out_dir = dir / v.name;
    RunReport run = ex.run(v.graph, o);
    write_reports(dir / v.name, v.graph, run);
    json row = json::object();
    row["variant"] = v.name;
    for (const auto& [k, x] : v.values) {
      row[k] = x;
      add_col(k);
    }
    json rep = report_json(v.graph, run);
    for (const auto& [id, m] : rep["metrics"].items()) {
      std::vector<std::pair<std::string, json>> scalars;
      flatten_scalars(m, id, scalars);
      for (const auto& [k, x] : scalars) {
        row[k] = x;
        add_col(k);
      }
    }
    row["ok"] = run.ok();
    for (const auto& n : run.nodes) {
      if (!counts.count(n.id)) node_order.push_back(n.id);
      if (n.status == NodeStatus::Miss) counts[n.id].first++;
      if (n.status == NodeStatus::Hit) counts[n.id].second++;
      if (n.status == NodeStatus::Failed) row["error"] = n.id + ": " + n.error;
    }
    result.rows.push_back(row);
  }
  add_col("ok");
  result.columns = columns;
  for (const auto& id : node_order) result.node_counts.emplace_back(id, counts[id].first, counts[id].second);

  fs::create_directories(dir);
  std::ofstream(dir / "sweep.json") << json{{"columns", columns}, {"rows", result.rows}}.dump(2) << "\n";
  std::ofstream(dir / "sweep.csv") << sweep_csv(result);
  std::ofstream(dir / "sweep.md") << sweep_markdown(result);
  if (!graph.sweep->table.empty()) {
    result.summary = sweep_summary_markdown(result, *graph.sweep);
    std::ofstream(dir / "table.md") << result.summary;
  }
  if (options.summary) {
    std::fprintf(stderr, "\n%-18s %8s %8s   (over %zu variants)\n", "node", "computed", "reused", variants.size());
    for (const auto& [id, miss, hit] : result.node_counts) std::fprintf(stderr, "%-18s %8d %8d\n", id.c_str(), miss, hit);
  }
  return result;
}

std::string sweep_csv(const SweepResult& r) {
  std::ostringstream s;
  auto esc = [](const std::string& x) {
    if (x.find_first_of(",\"\n") == std::string::npos) return x;
    std::string o = "\"";
    for (char c : x) o += c == '"' ? std::string("\"\"") : std::string(1, c);
    return o + "\"";
  };
  for (std::size_t i = 0; i < r.columns.size(); ++i) s << (i ? "," : "") << esc(r.columns[i]);
  s << "\n";
  for (const auto& row : r.rows) {
    for (std::size_t i = 0; i < r.columns.size(); ++i)
      s << (i ? "," : "") << esc(row.contains(r.columns[i]) ? cell(row[r.columns[i]]) : "");
    s << "\n";
  }
  return s.str();
}

std::string sweep_markdown(const SweepResult& r) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& row : r.rows) {
    std::vector<std::string> cells;
    for (const auto& c : r.columns) cells.push_back(row.contains(c) ? cell(row[c]) : "");
    rows.push_back(std::move(cells));
  }
  return markdown_table(r.columns, rows, false);
}

std::string sweep_summary_markdown(const SweepResult& r, const SweepDecl& decl) {
  auto fmt = [](const json& v) -> std::string {
    if (v.is_number_float()) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
      return buf;
    }
    if (v.is_null()) return "—";
    return cell(v);
  };
  std::vector<std::string> labels;
  for (const auto& [label, key] : decl.table) labels.push_back(label);
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> missing;
  for (const auto& [label, key] : decl.table) {
    bool any = false;
    for (const auto& row : r.rows) any |= row.contains(key);
    if (!any) missing.push_back(key);
  }
  for (const auto& row : r.rows) {
    std::vector<std::string> cells;
    for (const auto& [label, key] : decl.table) {
      if (!row.contains(key)) cells.push_back("—");
      else cells.push_back(fmt(row[key]));
    }
    if (!row.value("ok", true)) cells.back() += " (failed: " + row.value("error", std::string("?")) + ")";
    rows.push_back(std::move(cells));
  }
  std::ostringstream s;
  s << markdown_table(labels, rows, true);
  if (!missing.empty()) {
    s << "\nNot in any row (check the key against sweep.csv's header):";
    for (const auto& k : missing) s << " `" << k << "`";
    s << "\n";
  }
  if (!decl.reference_rows.empty()) {
    s << "\n" << (decl.reference_title.empty() ? std::string("Reference") : decl.reference_title) << ":\n\n";
    std::vector<std::vector<std::string>> ref;
    for (const auto& row : decl.reference_rows) {
      std::vector<std::string> cells;
      for (const auto& v : row) cells.push_back(v.is_number_float() ? fmt(v) : cell(v));
      ref.push_back(std::move(cells));
    }
    s << markdown_table(decl.reference_columns, ref, true);
  }
  return s.str();
}

}  // namespace patina
