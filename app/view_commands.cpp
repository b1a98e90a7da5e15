// `patina view` and `patina render`: every intermediate of a run through the VTK viewer, and
// `.vtp` exports of values that need their producer's mesh.
#ifdef PATINA_HAVE_VIEWER

#include <cstdio>

#include "app/cli.h"
#include "framework/errors.h"
#include "framework/report.h"
#include "viewer/viewer.h"

namespace fs = std::filesystem;

namespace patina::app {

namespace {

// The TriMesh / Partition a value belongs to: the nearest one among its producer's inputs,
// else among the producer's ancestors (nearest first).
template <class T>
std::shared_ptr<const T> context_of(const Graph& g, const RunReport& run, const std::string& id) {
  auto order = g.ancestors_of(id);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const NodeDecl* d = g.node(*it);
    for (const auto& [port, w] : d->in) {
      if (w.from_input) continue;
      auto vit = run.values.find(w.node);
      if (vit == run.values.end() || !vit->second.count(w.port)) continue;
      const auto& v = vit->second.at(w.port);
      if (v && v->type_name() == T::kTypeName) return std::static_pointer_cast<const T>(v);
    }
  }
  return nullptr;
}

}  // namespace

std::vector<ViewItem> view_items(const Graph& g, const RunReport& run, const Registry& reg) {
  std::vector<ViewItem> items;
  for (const auto& id : g.topological_order()) {
    auto vit = run.values.find(id);
    if (vit == run.values.end()) continue;
    const NodeSpec* spec = reg.node(g.node(id)->type);
    for (const auto& port : spec->outputs) {
      if (!vit->second.count(port.name)) continue;
      ViewItem item;
      item.value = vit->second.at(port.name);
      item.label = id + "." + port.name;
      item.mesh = context_of<TriMesh>(g, run, id);
      if (item.value->type_name() == Partition::kTypeName)
        item.partition = std::static_pointer_cast<const Partition>(item.value);
      else
        item.partition = context_of<Partition>(g, run, id);
      if (is_viewable(item)) items.push_back(std::move(item));
    }
  }
  return items;
}

void register_context_vtp(Registry& reg) {
  for (const char* type : {"Partition", "FaceField", "Constraints"}) {
    reg.add_context_exporter(type, ".vtp", "VTK PolyData of the producer's mesh with the field",
                             [](const Value& v, const NodeInputs& in, const fs::path& p) {
                               ViewItem item;
                               item.value = std::shared_ptr<const Value>(&v, [](const Value*) {});
                               for (const auto& [port, x] : in.values())
                                 if (x && x->type_name() == TriMesh::kTypeName)
                                   item.mesh = std::static_pointer_cast<const TriMesh>(x);
                               if (!item.mesh)
                                 throw InvalidInput(p.string() + ": a " + std::string(v.type_name()) +
                                                    " needs its mesh; the producing node has no TriMesh input");
                               export_vtp(item, p);
                             });
  }
}

namespace {
struct ViewArgs {
  CommonOptions common;
  std::string node, color, screenshot, size = "1200x900", view = "iso";
  int level = -1;
};

void add_view_args(CLI::App* c, ViewArgs& a, bool with_node) {
  add_common(c, a.common);
  if (with_node) c->add_option("--node", a.node, "ID.PORT (or ID) to open first; default: the last intermediate");
  c->add_option("--color", a.color, "color mode (regions, normals, shape, valence, error, texture, shaded...)");
  c->add_option("--size", a.size, "WxH pixels for offscreen renders");
  c->add_option("--view", a.view, "front|back|left|right|top|bottom|iso");
  c->add_option("--level", a.level, "subdivision level to show, -1 = finest");
}

ViewOptions view_options(const ViewArgs& a) {
  ViewOptions o;
  o.color_mode = a.color;
  o.view = a.view;
  o.level = a.level;
  auto x = a.size.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    o.width = std::stoi(a.size.substr(0, x));
    o.height = std::stoi(a.size.substr(x + 1));
  } catch (...) {
    throw ConfigError("--size " + a.size + ": expected WIDTHxHEIGHT, e.g. 1200x900");
  }
  return o;
}

RunReport run_all(const Graph& g, const Registry& reg, const CommonOptions& c) {
  Cache cache(cache_dir_for(c));
  auto eo = exec_options(c);
  eo.summary = false;
  for (const auto& n : g.nodes) eo.targets.push_back(n.id);
  return Executor(reg, cache).run(g, eo);
}
}  // namespace

void add_viewer_commands(CLI::App& app, const Registry& registry_const) {
  auto& registry = const_cast<Registry&>(registry_const);
  register_viewer_exporters(registry);
  register_context_vtp(registry);

  render_run = [&registry](const Graph& g, const RunReport& run, const fs::path& dir) {
    ViewOptions o;
    o.interactive = false;
    o.width = 640;
    o.height = 480;
    return render_all(view_items(g, run, registry), dir, o);
  };

  static ViewArgs view_a, render_a;
  static std::string render_dir;
  auto* view = app.add_subcommand("view", "open intermediates in the VTK viewer (runs what is not cached)");
  add_view_args(view, view_a, true);
  view->add_option("--screenshot", view_a.screenshot, "render offscreen to this PNG instead of opening a window");
  view->callback([&registry] {
    Graph g = load(view_a.common, registry);
    RunReport run = run_all(g, registry, view_a.common);
    auto items = view_items(g, run, registry);
    if (items.empty()) throw InvalidInput("nothing in " + g.file.filename().string() + " can be viewed");
    std::size_t start = items.size() - 1;
    if (!view_a.node.empty()) {
      auto [id, port] = resolve_node_port(g, registry, view_a.node);
      bool found = false;
      for (std::size_t i = 0; i < items.size(); ++i)
        if (items[i].label == id + "." + port) start = i, found = true;
      if (!found) throw InvalidInput("--node " + view_a.node + ": the viewer cannot draw this value");
    }
    auto o = view_options(view_a);
    if (!view_a.screenshot.empty()) {
      screenshot(items[start], o, view_a.screenshot);
      std::printf("wrote %s\n", view_a.screenshot.c_str());
    } else {
      show(items, start, o);
    }
  });

  auto* render = app.add_subcommand("render", "render every intermediate of a run to PNGs in DIR");
  add_view_args(render, render_a, false);
  render->add_option("dir", render_dir, "output folder")->required();
  render->callback([&registry] {
    Graph g = load(render_a.common, registry);
    RunReport run = run_all(g, registry, render_a.common);
    auto o = view_options(render_a);
    o.interactive = false;
    auto files = render_all(view_items(g, run, registry), render_dir, o);
    for (const auto& f : files) std::printf("wrote %s\n", f.string().c_str());
  });
}

}  // namespace patina::app

#endif  // PATINA_HAVE_VIEWER
