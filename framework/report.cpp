#include "framework/report.h"

#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <optional>
#include <sstream>

#include "framework/cache.h"
#include "framework/errors.h"
#include "framework/hash.h"

namespace patina {

namespace fs = std::filesystem;
using nlohmann::json;

#ifndef PATINA_VERSION
#define PATINA_VERSION "dev"
#endif
const char* const kPatinaVersion = PATINA_VERSION;

json report_json(const Graph& graph, const RunReport& run) {
  json j;
  j["patina_version"] = kPatinaVersion;
  j["graph"] = {{"file", graph.file.filename().string()}, {"hash", graph.file_hash.hex()}};
  j["inputs"] = json::array();
  for (const auto& in : run.inputs)
    j["inputs"].push_back({{"name", in.name}, {"path", in.path.string()}, {"hash", in.content.hex()}});
  j["nodes"] = json::array();
  for (const auto& n : run.nodes) {
    json nj{{"id", n.id},
            {"type", n.type},
            {"version", n.version},
            {"params", n.params},
            {"key", n.key.hex()},
            {"cache", to_string(n.status)},
            {"seconds", n.seconds}};
    if (!n.error.empty()) nj["error"] = n.error;
    if (!n.warning.empty()) nj["warning"] = n.warning;
    j["nodes"].push_back(nj);
  }
  j["seconds"] = run.seconds;
  j["metrics"] = json::object();
  for (const auto& [id, outs] : run.values)
    for (const auto& [port, v] : outs)
      if (v && v->type_name() == Metrics::kTypeName) {
        const auto& m = value_as<Metrics>(*v).data;
        j["metrics"][id + "." + port] = m;  // always NODE.PORT: a hit may hold only its Metrics
      }
  return j;
}

namespace {

std::string read_file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read the render to embed it in the report");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// RFC 4648 base64 (for data: URIs)
std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 | (unsigned char)bytes[i + 2];
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = (unsigned char)bytes[i] << 16;
    if (i + 1 < bytes.size()) v |= (unsigned char)bytes[i + 1] << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

bool is_histogram(const json& v) {
  return v.is_object() && v.contains("bins") && v.contains("counts") && v["bins"].is_array() &&
         v["counts"].is_array() && v["bins"].size() == v["counts"].size();
}

std::string fmt_num(const json& v) {
  if (v.is_number_float()) {
    std::ostringstream s;
    double d = v.get<double>();
    if (d != 0 && (std::fabs(d) < 1e-3 || std::fabs(d) >= 1e6)) s << std::scientific << std::setprecision(4) << d;
    else s << std::setprecision(6) << d;
    return s.str();
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// Flattens scalars to "a.b.c" rows; collects histograms separately.
void flatten(const json& v, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& rows,
             std::vector<std::pair<std::string, json>>& hists) {
  if (is_histogram(v)) {
    hists.emplace_back(prefix, v);
    return;
  }
  if (v.is_object()) {
    for (const auto& [k, x] : v.items()) flatten(x, prefix.empty() ? k : prefix + "." + k, rows, hists);
    return;
  }
  if (v.is_array()) {
    if (v.size() <= 12) rows.emplace_back(prefix, v.dump());
    else rows.emplace_back(prefix, "[" + std::to_string(v.size()) + " values]");
    return;
  }
  rows.emplace_back(prefix, fmt_num(v));
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

namespace {

std::string svg_histogram(const std::string& title, const json& h) {
  const auto& bins = h["bins"];
  const auto& counts = h["counts"];
  double maxc = 1;
  for (const auto& c : counts) maxc = std::max(maxc, c.get<double>());
  const int n = int(bins.size()), bw = 44, H = 160, W = std::max(200, n * bw + 40);
  std::ostringstream s;
  s << "<figure class=\"hist\"><figcaption>" << html_escape(title) << "</figcaption><svg role=\"img\" width=\"" << W
    << "\" height=\"" << H + 50 << "\" viewBox=\"0 0 " << W << " " << H + 50 << "\">";
  for (int i = 0; i < n; ++i) {
    double c = counts[i].get<double>();
    int bh = int(std::round(c / maxc * H));
    int x = 30 + i * bw;
    s << "<rect class=\"bar\" x=\"" << x << "\" y=\"" << H - bh + 10 << "\" width=\"" << bw - 6 << "\" height=\"" << bh
      << "\"><title>" << html_escape(fmt_num(bins[i])) << ": " << fmt_num(counts[i]) << "</title></rect>";
    s << "<text x=\"" << x + (bw - 6) / 2 << "\" y=\"" << H - bh + 5 << "\" text-anchor=\"middle\" font-size=\"10\">"
      << fmt_num(counts[i]) << "</text>";
    s << "<text x=\"" << x + (bw - 6) / 2 << "\" y=\"" << H + 25 << "\" text-anchor=\"middle\" font-size=\"10\">"
      << html_escape(fmt_num(bins[i])) << "</text>";
  }
  s << "<line x1=\"28\" y1=\"" << H + 10 << "\" x2=\"" << W - 5 << "\" y2=\"" << H + 10 << "\" stroke=\"#333\"/>";
  s << "</svg></figure>\n";
  return s.str();
}

}  // namespace

std::string report_markdown(const json& r) {
  std::ostringstream s;
  s << "# Patina run report\n\n";
  s << "- graph: `" << r["graph"]["file"].get<std::string>() << "` (hash `" << r["graph"]["hash"].get<std::string>()
    << "`)\n- Patina " << r["patina_version"].get<std::string>() << ", total " << fmt_num(r["seconds"]) << " s\n\n";
  s << "## Inputs\n\n| name | file | content hash |\n|---|---|---|\n";
  for (const auto& in : r["inputs"])
    s << "| " << in["name"].get<std::string>() << " | `" << fs::path(in["path"].get<std::string>()).filename().string()
      << "` | `" << in["hash"].get<std::string>() << "` |\n";
  s << "\n## Nodes\n\n| node | type | cache | seconds | parameters |\n|---|---|---|---:|---|\n";
  for (const auto& n : r["nodes"]) {
    std::string params;
    for (const auto& [k, v] : n["params"].items()) params += (params.empty() ? "" : ", ") + k + "=" + fmt_num(v);
    s << "| " << n["id"].get<std::string>() << " | " << n["type"].get<std::string>() << " | "
      << n["cache"].get<std::string>() << " | " << fmt_num(n["seconds"]) << " | " << params << " |\n";
  }
  for (const auto& [id, m] : r["metrics"].items()) {
    std::vector<std::pair<std::string, std::string>> rows;
    std::vector<std::pair<std::string, json>> hists;
    flatten(m, "", rows, hists);
    s << "\n## Metrics: " << id << "\n\n";
    // a Metrics value's `headline` (an object of label: value) comes first
    if (m.contains("headline") && m["headline"].is_object())
      for (const auto& [k, v] : m["headline"].items()) s << "- **" << k << "**: " << fmt_num(v) << "\n";
    s << "\n| metric | value |\n|---|---:|\n";
    for (const auto& [k, v] : rows) s << "| " << k << " | " << v << " |\n";
    for (const auto& [k, h] : hists) {
      s << "\n**" << k << "**\n\n| bin | count |\n|---|---:|\n";
      for (std::size_t i = 0; i < h["bins"].size(); ++i)
        s << "| " << fmt_num(h["bins"][i]) << " | " << fmt_num(h["counts"][i]) << " |\n";
    }
  }
  return s.str();
}

std::string report_html(const json& r, const fs::path& dir) {
  std::ostringstream s;
  s << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>Patina report: "
    << html_escape(r["graph"]["file"].get<std::string>()) << "</title><style>"
    << "body{font-family:system-ui,sans-serif;margin:2em;max-width:1100px;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}"
    << "th{background:#f0f0f0}td.num{text-align:right}.hit{color:#2a7}.miss{color:#c60}.failed,.skipped{color:#c00}"
    << ".bar{fill:#4a7fb5}.hist{display:inline-block;margin:0 2em 1em 0}figcaption{font-weight:600}"
    << ".renders img{max-width:320px;margin:4px;border:1px solid #ddd}</style></head><body>\n";
  s << "<h1>Patina run report</h1><p>graph <code>" << html_escape(r["graph"]["file"].get<std::string>())
    << "</code> (hash <code>" << r["graph"]["hash"].get<std::string>() << "</code>), Patina "
    << html_escape(r["patina_version"].get<std::string>()) << ", total " << fmt_num(r["seconds"]) << " s</p>\n";
  s << "<h2>Inputs</h2><table><tr><th>name</th><th>file</th><th>content hash</th></tr>";
  for (const auto& in : r["inputs"])
    s << "<tr><td>" << html_escape(in["name"].get<std::string>()) << "</td><td>"
      << html_escape(fs::path(in["path"].get<std::string>()).filename().string()) << "</td><td><code>"
      << in["hash"].get<std::string>() << "</code></td></tr>";
  s << "</table>\n<h2>Nodes</h2><table><tr><th>node</th><th>type</th><th>cache</th><th>seconds</th><th>parameters</th></tr>";
  for (const auto& n : r["nodes"]) {
    std::string params;
    for (const auto& [k, v] : n["params"].items()) params += (params.empty() ? "" : ", ") + k + "=" + fmt_num(v);
    std::string c = n["cache"].get<std::string>();
    s << "<tr><td>" << html_escape(n["id"].get<std::string>()) << "</td><td>" << html_escape(n["type"].get<std::string>())
      << "</td><td class=\"" << (c == "not run" ? "skipped" : c) << "\">" << c << "</td><td class=\"num\">"
      << fmt_num(n["seconds"]) << "</td><td>" << html_escape(params) << "</td></tr>";
  }
  s << "</table>\n";
  for (const auto& [id, m] : r["metrics"].items()) {
    std::vector<std::pair<std::string, std::string>> rows;
    std::vector<std::pair<std::string, json>> hists;
    flatten(m, "", rows, hists);
    s << "<h2>Metrics: " << html_escape(id) << "</h2>";
    if (m.contains("headline") && m["headline"].is_object()) {
      s << "<ul class=\"headline\">";
      for (const auto& [k, v] : m["headline"].items())
        s << "<li><b>" << html_escape(k) << "</b>: " << html_escape(fmt_num(v)) << "</li>";
      s << "</ul>";
    }
    s << "<table class=\"metrics\"><tr><th>metric</th><th>value</th></tr>";
    for (const auto& [k, v] : rows) s << "<tr><td>" << html_escape(k) << "</td><td class=\"num\">" << html_escape(v) << "</td></tr>";
    s << "</table>\n";
    for (const auto& [k, h] : hists) s << svg_histogram(k, h);
  }
  // Renders written by `patina render DIR/renders` (or `run --render`), embedded in the page
  // as data: URIs: report.html is one self-contained file (copy it anywhere, no network).
  std::error_code ec;
  if (fs::is_directory(dir / "renders", ec)) {
    std::vector<fs::path> imgs;
    for (const auto& e : fs::directory_iterator(dir / "renders", ec))
      if (e.path().extension() == ".png") imgs.push_back(e.path());
    std::sort(imgs.begin(), imgs.end());
    if (!imgs.empty()) {
      s << "<h2>Renders</h2><div class=\"renders\">";
      for (const auto& p : imgs)
        s << "<figure class=\"hist\"><img src=\"data:image/png;base64," << base64(read_file_bytes(p)) << "\" alt=\""
          << html_escape(p.stem().string()) << "\"><figcaption>" << html_escape(p.stem().string()) << "</figcaption></figure>";
      s << "</div>\n";
    }
  }
  s << "</body></html>\n";
  return s.str();
}

// Written under a name of this process's own, then renamed: a reader (or a second process
// writing the same folder) sees the old file or the new one, never a part.
void write_text_atomic(const fs::path& p, const std::string& text) {
  fs::path tmp = p;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(p.string() + ": cannot write (disk full or no permission?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(p.string() + ": cannot write: " + ec.message());
  }
}

void write_reports(const fs::path& dir, const Graph& graph, const RunReport& run) {
  fs::create_directories(dir);
  json r = report_json(graph, run);
  write_text_atomic(dir / "report.json", r.dump(2) + "\n");
  write_text_atomic(dir / "report.md", report_markdown(r));
  write_text_atomic(dir / "report.html", report_html(r, dir));
}

void export_value(const Value& value, const fs::path& file, const Registry& registry) {
  export_value_with_context(value, NodeInputs(), file, registry);
}

void export_value_with_context(const Value& value, const NodeInputs& producer_inputs, const fs::path& file,
                               const Registry& registry) {
  auto ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  std::string type(value.type_name());
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  if (const Exporter* e = registry.exporter(type, ext)) return (*e)(value, file);
  if (const ContextExporter* e = registry.context_exporter(type, ext)) return (*e)(value, producer_inputs, file);
  auto exts = registry.exporter_extensions(type);
  std::string list;
  for (const auto& x : exts) list += (list.empty() ? "" : ", ") + x;
  throw IoError(file.string() + ": cannot write a " + type + " as '" + ext + "' (formats for " + type + ": " +
                (list.empty() ? std::string("none") : list) + ")");
}

namespace {
const std::string kStagingPrefix = ".patina-staging-";

// Staging folders left by processes that were killed while writing (same host: the folder
// names the pid).
void remove_stale_staging(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0) continue;
    const long pid = std::atol(name.c_str() + kStagingPrefix.size());
    std::error_code fe;
    if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove_all(it->path(), fe);
  }
}

std::string space_hint(const fs::path& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) return "";
  const double free_mib = double(v.f_bavail) * double(v.f_frsize) / (1024.0 * 1024.0);
  if (free_mib >= 64) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "; the disk holding it is full (%.1f MiB free): free space or choose another --out",
                free_mib);
  return buf;
}
}  // namespace

Hash128 export_key(const Hash128& node_key, const std::string& port, const std::string& file) {
  // the program version stands for the exporters' code: files written by another version are
  // written again
  Hasher h;
  h.str("patina-export").str(kPatinaVersion).hash(node_key).str(port).str(file);
  return h.digest();
}

namespace {

// The regular files under `root`, relative to it, sorted.
std::vector<fs::path> files_under(const fs::path& root) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) files.push_back(fs::relative(it->path(), root));
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw IoError(file.string() + ": cannot read back the exported file");
  return bytes;
}

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (!out) throw IoError(file.string() + ": write failed");
}

}  // namespace

void write_outputs(const fs::path& dir, const Graph& graph, const RunReport& keys, const Registry& registry,
                   const Cache* cache, const std::function<const RunReport&()>& values) {
  // Every file is written into a staging folder of this process, then renamed into place: a
  // run killed or out of disk space leaves each output either as it was or complete, never
  // half-written (exporters may write several files: an OBJ's material and texture, levels).
  fs::create_directories(dir);
  remove_stale_staging(dir);
  const fs::path staging = dir / (kStagingPrefix + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(staging, ec);
  auto fail = [&](const fs::path& file, const std::string& why) {
    fs::remove_all(staging, ec);
    throw IoError((dir / file).string() + ": cannot write the output (" + why + ")" + space_hint(dir));
  };
  fs::create_directories(staging, ec);
  if (ec) fail(staging.filename(), ec.message());
  const bool cached = cache && cache->enabled();
  std::optional<CacheLease> lease;
  if (cached) lease.emplace(*cache);
  const RunReport* vals = values ? nullptr : &keys;
  for (std::size_t k = 0; k < graph.outputs.size(); ++k) {
    const auto& o = graph.outputs[k];
    const NodeRun* producer = keys.node(o.source.node);
    const Hash128 ek = producer ? export_key(producer->key, o.source.port, o.file) : Hash128{};
    if (cached && producer) {
      lease->hold(ek);
      std::string warning;
      if (auto hit = cache->load(ek, registry, &warning)) {
        try {
          for (const auto& [path, bytes] : value_as<ExportedFiles>(*hit->at("files")).files)
            write_bytes(staging / path, bytes);
        } catch (const IoError& e) {
          fail(o.file, e.what());
        }
        continue;
      }
      if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
    }
    if (!vals) vals = &values();
    auto it = vals->values.find(o.source.node);
    if (it == vals->values.end() || !it->second.count(o.source.port)) {
      fs::remove_all(staging, ec);
      throw GraphError("output '" + o.file + "': node '" + o.source.node + "' produced no value");
    }
    NodeInputs ctx = producer_inputs(graph, *vals, o.source.node);
    // each output into its own folder first: which files it wrote is what the cache keeps
    const fs::path own = staging / (".output-" + std::to_string(k));
    auto exported = std::make_shared<ExportedFiles>();
    try {
      export_value_with_context(*it->second.at(o.source.port), ctx, own / o.file, registry);
      for (const auto& rel : files_under(own)) {
        if (cached) exported->files.emplace_back(rel.string(), read_bytes(own / rel));
        fs::create_directories((staging / rel).parent_path(), ec);
        fs::rename(own / rel, staging / rel, ec);
        if (ec) throw IoError(rel.string() + ": " + ec.message());
      }
      fs::remove_all(own, ec);
    } catch (const IoError& e) {
      fail(o.file, e.what());
    }
    if (cached && producer) {
      try {
        cache->store(ek, "export", o.file, {{"files", exported}}, registry);
      } catch (const IoError& e) {
        std::fprintf(stderr, "warning: %s (the output is written; the next run exports it again)\n", e.what());
      }
    }
  }
  for (const auto& rel : files_under(staging)) {
    const fs::path target = dir / rel;
    fs::create_directories(target.parent_path(), ec);
    fs::rename(staging / rel, target, ec);
    if (ec) fail(rel, ec.message());
  }
  fs::remove_all(staging, ec);
}

NodeInputs producer_inputs(const Graph& graph, const RunReport& run, const std::string& node_id) {
  std::map<std::string, ValuePtr> in;
  const NodeDecl* d = graph.node(node_id);
  if (!d) return NodeInputs();
  for (const auto& [port, w] : d->in) {
    if (w.from_input) continue;
    auto it = run.values.find(w.node);
    if (it != run.values.end() && it->second.count(w.port)) in[port] = it->second.at(w.port);
  }
  return NodeInputs(std::move(in));
}

}  // namespace patina
