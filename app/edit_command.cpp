// `patina edit GRAPH --node NODE`: a variational editing session on a multiresolution surface of
// the graph (nodes/multires/edit_session.h), driven by a script (--script) or, in the viewer
// build, by the mouse; `--save` writes a copy of the graph with the session's steps appended as
// `edit` nodes (mode: variational), which `patina run` reproduces bit for bit.
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "app/cli.h"
#include "framework/errors.h"
#include "nodes/multires/edit_session.h"
#ifdef PATINA_HAVE_VIEWER
#include "viewer/viewer.h"
#endif

namespace fs = std::filesystem;

namespace patina::app {

namespace {

struct EditArgs {
  CommonOptions common;
  std::string node, script, save, out, screenshot;
};

// --- the script ------------------------------------------------------------------------------

[[noreturn]] void script_error(const std::string& file, const YAML::Node& n, const std::string& what) {
  const auto m = n.Mark();
  throw ConfigError(file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " + what);
}

std::vector<int> script_ids(const std::string& file, const YAML::Node& n, const char* what) {
  if (!n.IsSequence()) script_error(file, n, std::string(what) + " must be a list of control point ids, e.g. [12, 40]");
  std::vector<int> out;
  for (const auto& e : n) {
    try {
      out.push_back(e.as<int>());
    } catch (const YAML::Exception&) {
      script_error(file, e, std::string(what) + ": '" + (e.IsScalar() ? e.Scalar() : "?") + "' is not an integer id");
    }
  }
  return out;
}

double script_real(const std::string& file, const YAML::Node& n, const char* what) {
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    script_error(file, n, std::string(what) + " must be a number");
  }
}

Vec3 script_vec3(const std::string& file, const YAML::Node& n, const char* what) {
  if (!n.IsSequence() || n.size() != 3) script_error(file, n, std::string(what) + " must be a list of 3 numbers");
  return Vec3(script_real(file, n[0], what), script_real(file, n[1], what), script_real(file, n[2], what));
}

void check_keys(const std::string& file, const YAML::Node& n, const std::vector<std::string>& keys, const char* step) {
  if (!n.IsMap()) script_error(file, n, std::string("'") + step + "' expects a mapping");
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      std::string list;
      for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
      script_error(file, kv.first, std::string("'") + step + "' has no key '" + k + "' (keys: " + list + ")");
    }
  }
}

// A drag `updates` intermediate positions long: update k of n moves by the fraction k/n of the
// transform (the last one by the transform itself).
EditTransform fraction_of(const EditTransform& t, int k, int n) {
  if (k == n) return t;
  const double f = double(k) / n;
  EditTransform x = t;
  x.translate = t.translate * f;
  x.normal_offset = t.normal_offset * f;
  x.rotate_deg = t.rotate_deg * f;
  x.scale = 1 + (t.scale - 1) * f;
  return x;
}

// --- the saved graph -------------------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// [first line, end) of a top-level block `key:` (block style), or {-1, -1}
std::pair<int, int> block_of(const std::vector<std::string>& lines, const std::string& key) {
  const std::regex head("^" + key + ":\\s*(#.*)?$");
  for (int i = 0; i < int(lines.size()); ++i) {
    if (!std::regex_match(lines[i], head)) continue;
    int end = i + 1, last = i;
    for (; end < int(lines.size()); ++end) {
      const auto& l = lines[end];
      if (l.empty() || l[0] == '#') continue;
      if (l[0] != ' ' && l[0] != '\t') break;
      last = end;
    }
    return {i, last + 1};
  }
  return {-1, -1};
}

std::string quoted(const std::string& s) {
  return nlohmann::json(s).dump();  // a JSON string is a YAML double-quoted scalar
}

// The graph file's text with the steps appended as edit nodes after `source` (ID.PORT), the
// inputs' paths written relative to the saved file's folder, and the last step's surface and
// finest mesh as outputs. Returns the text and the last node's id.
std::pair<std::string, std::string> saved_graph(const Graph& g, const std::string& source,
                                                const std::vector<EditParams>& steps, const fs::path& save_to) {
  std::ifstream in(g.file);
  std::stringstream buf;
  buf << in.rdbuf();
  auto lines = lines_of(buf.str());
  const std::string name = g.file.filename().string();
  const auto [nb, ne] = block_of(lines, "nodes");
  if (nb < 0)
    throw ConfigError(name + ": --save needs the graph's nodes as a block mapping ('nodes:' on a line of its own)");
  // the inputs, as the session loaded them, relative to where the copy goes
  const fs::path dir = fs::absolute(save_to).parent_path();
  const auto [ib, ie] = block_of(lines, "inputs");
  for (const auto& input : g.inputs) {
    const std::regex entry("^(\\s+)" + input.name + ":\\s*(\\S.*)?$");
    bool done = false;
    for (int i = ib + 1; ib >= 0 && i < ie && !done; ++i) {
      std::smatch m;
      if (!std::regex_match(lines[i], m, entry)) continue;
      lines[i] = m[1].str() + input.name + ": " + quoted(fs::relative(input.path, dir).generic_string());
      done = true;
    }
    if (!done)
      throw ConfigError(name + ": --save cannot find input '" + input.name +
                        "' as a line 'NAME: PATH' in the graph's 'inputs:' block");
  }
  std::string indent = "  ";
  for (int i = nb + 1; i < ne; ++i)
    if (!lines[i].empty() && lines[i][0] != '#') {
      indent = lines[i].substr(0, lines[i].find_first_not_of(" \t"));
      break;
    }
  // edit node ids not used by the graph
  auto free_id = [&](int k) {
    for (int suffix = 0;; ++suffix) {
      std::string id = "vedit" + std::to_string(k) + (suffix ? "_" + std::to_string(suffix) : "");
      if (!g.node(id)) return id;
    }
  };
  const auto& binding = edit_params();
  nlohmann::json defaults = nlohmann::json::object();
  for (const auto& spec : binding.specs()) defaults[spec.name] = spec.default_value;
  std::vector<std::string> added;
  std::string from = source, last;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::string id = free_id(int(k) + 1);
    nlohmann::json params = nlohmann::json::object();
    const nlohmann::json all = binding.to_json(edit_node_params(steps[k]));
    for (const auto& [key, value] : all.items())
      if (key == "mode" || value != defaults[key]) params[key] = value;
    added.push_back(indent + id + ": {type: edit, in: {surface: " + from + "}, params: " + params.dump() + "}");
    from = id + ".surface";
    last = id;
  }
  lines.insert(lines.begin() + ne, added.begin(), added.end());
  if (!last.empty()) {
    const std::vector<std::string> outs = {indent + last + ".pmr: " + last + ".surface",
                                           indent + last + ".ply: " + last + ".after"};
    const auto [ob, oe] = block_of(lines, "outputs");
    if (ob >= 0) {
      lines.insert(lines.begin() + oe, outs.begin(), outs.end());
    } else {
      lines.push_back("outputs:");
      lines.insert(lines.end(), outs.begin(), outs.end());
    }
  }
  std::string text = "# " + name + " with the steps of a `patina edit` session appended (vedit* nodes)\n";
  for (const auto& l : lines) text += l + "\n";
  return {text, last};
}

void write_text(const fs::path& file, const std::string& text) {
  fs::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(file.string() + ": cannot write (disk full or no permission?)");
    }
  }
  fs::rename(tmp, file);
}

// --- the command ------------------------------------------------------------------------------

struct Loaded {
  Graph graph;
  std::string source;  // ID.PORT of the surface
  std::shared_ptr<const MultiresSurface> surface;
};

Loaded load_surface(const EditArgs& a, const Registry& registry) {
  Loaded l{load(a.common, registry), "", nullptr};
  if (l.graph.sweep) throw ConfigError("patina edit: " + l.graph.file.filename().string() + " is a sweep; edit a plain graph");
  auto [id, port] = resolve_node_port(l.graph, registry, a.node, ".pmr");
  const NodeSpec* spec = registry.node(l.graph.node(id)->type);
  if (spec->output(port)->type != MultiresSurface::kTypeName)
    throw ConfigError("--node " + a.node + ": '" + id + "." + port + "' is a " + spec->output(port)->type +
                      ", patina edit needs a MultiresSurface (e.g. a resample node)");
  Cache cache(cache_dir_for(a.common));
  auto eo = exec_options(a.common);
  eo.summary = false;
  eo.targets = {id};
  RunReport rep = Executor(registry, cache).run(l.graph, eo);
  l.source = id + "." + port;
  l.surface = std::static_pointer_cast<const MultiresSurface>(rep.values.at(id).at(port));
  return l;
}

void screenshot_of(const EditSession& s, const EditArgs& a, const std::string& name) {
#ifdef PATINA_HAVE_VIEWER
  fs::create_directories(a.screenshot);
  ViewItem item;
  item.value = std::make_shared<MultiresSurface>(s.surface());
  item.label = name;
  ViewOptions o;
  o.interactive = false;
  o.color_mode = "shaded";
  o.view = "right";
  o.width = 800;
  o.height = 600;
  const fs::path file = fs::path(a.screenshot) / (name + ".png");
  screenshot(item, o, file.string());
  std::printf("wrote %s\n", file.string().c_str());
#else
  (void)s, (void)a, (void)name;
  throw ConfigError("--screenshot: this patina was built without the viewer (PATINA_BUILD_VIEWER=OFF)");
#endif
}

void run_script(EditSession& session, const EditArgs& a, std::string& save) {
  const std::string file = a.script;
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot read the script");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  const YAML::Node steps = root.IsMap() ? root["steps"] : YAML::Node();
  if (!steps || !steps.IsSequence())
    throw ConfigError(file + ": expected 'steps:' with a list of pick / roi / drag / undo / redo / screenshot / save");
  int level = 0;
  std::vector<int> handles;
  RoiSpec roi;
  int shots = 0;
  if (!a.screenshot.empty()) screenshot_of(session, a, "before");
  for (const auto& step : steps) {
    const std::string kind = step.IsScalar() ? step.Scalar()
                             : step.IsMap() && step.size() == 1 ? step.begin()->first.as<std::string>()
                                                                : std::string();
    const YAML::Node arg = step.IsMap() && step.size() == 1 ? step.begin()->second : YAML::Node();
    if (kind == "pick") {
      check_keys(file, arg, {"level", "handles"}, "pick");
      if (arg["level"]) level = arg["level"].as<int>();
      if (!arg["handles"]) script_error(file, arg, "'pick' needs 'handles': [ids of control points]");
      handles = script_ids(file, arg["handles"], "handles");
      try {
        session.select(level, handles, roi);
      } catch (const InvalidInput& e) {
        script_error(file, step, e.what());
      }
      std::printf("pick: %zu handles on level %d, ROI of %zu points\n", handles.size(), level,
                  session.region().roi().size());
    } else if (kind == "roi") {
      check_keys(file, arg, {"rings", "points", "fixed"}, "roi");
      roi = RoiSpec{};
      if (arg["rings"]) roi.rings = arg["rings"].as<int>();
      if (arg["points"]) roi.vertices = script_ids(file, arg["points"], "points");
      if (arg["fixed"]) roi.fixed = script_ids(file, arg["fixed"], "fixed");
      if (!handles.empty()) {  // else it applies from the next pick on
        session.select(level, handles, roi);
        std::printf("roi: %zu points (%d free)\n", session.region().roi().size(), session.region().num_free());
      }
    } else if (kind == "drag") {
      check_keys(file, arg, {"translate", "normal_offset", "rotate_axis", "rotate_deg", "scale", "updates"}, "drag");
      EditTransform t;
      if (arg["translate"]) t.translate = script_vec3(file, arg["translate"], "translate");
      if (arg["normal_offset"]) t.normal_offset = script_real(file, arg["normal_offset"], "normal_offset");
      if (arg["rotate_axis"]) t.rotate_axis = script_vec3(file, arg["rotate_axis"], "rotate_axis");
      if (arg["rotate_deg"]) t.rotate_deg = script_real(file, arg["rotate_deg"], "rotate_deg");
      if (arg["scale"]) t.scale = script_real(file, arg["scale"], "scale");
      const int updates = arg["updates"] ? arg["updates"].as<int>() : 1;
      if (updates < 1 || updates > 10000) script_error(file, arg["updates"], "updates must be in [1, 10000]");
      if (!session.has_selection()) script_error(file, step, "'drag' before any 'pick': pick the handles first");
      std::size_t changed = 0;
      for (int k = 1; k <= updates; ++k) changed = session.drag(fraction_of(t, k, updates)).size();
      session.release();
      std::printf("drag: %d updates, %zu finest points recomputed\n", updates, changed);
    } else if (kind == "undo" || kind == "redo") {
      const bool ok = kind == "undo" ? session.undo() : session.redo();
      std::printf("%s%s\n", kind.c_str(), ok ? "" : ": nothing to do");
    } else if (kind == "screenshot") {
      if (!a.screenshot.empty())
        screenshot_of(session, a, arg && arg.IsScalar() ? arg.Scalar() : "step" + std::to_string(++shots));
    } else if (kind == "save") {
      if (!arg || !arg.IsScalar()) script_error(file, step, "'save' needs a file name: save: edited.yaml");
      save = (fs::path(file).parent_path() / arg.Scalar()).string();
    } else {
      script_error(file, step, "unknown step '" + kind + "' (pick, roi, drag, undo, redo, screenshot, save)");
    }
  }
  if (!a.screenshot.empty()) screenshot_of(session, a, "after");
}

}  // namespace

void add_edit_command(CLI::App& app, const Registry& registry) {
  static EditArgs a;
  auto* c = app.add_subcommand("edit", "variational shape editing of a multiresolution surface (scripted or in the viewer)");
  add_common(c, a.common);
  c->add_option("--node", a.node, "ID.PORT (or ID) of the MultiresSurface to edit")->required();
  c->add_option("--script", a.script, "YAML script of pick / roi / drag / undo / redo / save steps (docs/editing.md)");
  c->add_option("--save", a.save, "write a copy of the graph with the session's edits appended as edit nodes");
  c->add_option("--out", a.out, "write the edited surface (.pmr) here");
  c->add_option("--screenshot", a.screenshot, "render before / after (and 'screenshot' steps) offscreen into DIR");
  c->callback([&registry] {
    if (!a.save.empty() && !a.common.sets.empty())
      throw ConfigError("patina edit: --save with --set: the saved graph would not hold the override; write the "
                        "parameter into the graph instead");
    Loaded l = load_surface(a, registry);
    EditSession session(*l.surface);
    std::string save = a.save;
    if (!a.script.empty()) {
      run_script(session, a, save);
    } else {
#ifdef PATINA_HAVE_VIEWER
      edit_interactively(session, ViewOptions{});
#else
      throw ConfigError("patina edit without --script opens the viewer: this patina was built without it "
                        "(configure with -DPATINA_BUILD_VIEWER=ON), or give the session as --script FILE");
#endif
    }
    if (!a.out.empty()) {
      write_pmr(session.surface(), a.out);
      std::printf("wrote %s\n", a.out.c_str());
    }
    if (!save.empty()) {
      const auto steps = session.step_params();
      auto [text, last] = saved_graph(l.graph, l.source, steps, save);
      write_text(save, text);
      std::printf("wrote %s (%zu edit nodes%s)\n", save.c_str(), steps.size(),
                  last.empty() ? "" : (", the result is " + last + ".surface").c_str());
    }
  });
}

}  // namespace patina::app
