#include "nodes/io/load_constraints.h"

#include <fstream>
#include <limits>
#include <queue>
#include <sstream>

#include <nlohmann/json.hpp>

#include "framework/errors.h"
#include "nodes/geometry/constraints.h"

namespace patina {
namespace {

// shortest edge path a -> b (vertex ids, both ends included)
std::vector<int> edge_path(const OMesh& m, int a, int b, const std::string& where) {
  if (a == b) return {a};
  const int nv = int(m.n_vertices());
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  std::vector<int> prev(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[a] = 0;
  q.emplace(0.0, a);
  while (!q.empty()) {
    auto [d, v] = q.top();
    q.pop();
    if (d > dist[v]) continue;
    if (v == b) break;
    for (auto w : m.vv_range(OMesh::VertexHandle(v))) {
      const double nd = d + (m.point(w) - m.point(OMesh::VertexHandle(v))).norm();
      if (nd < dist[w.idx()]) {
        dist[w.idx()] = nd;
        prev[w.idx()] = v;
        q.emplace(nd, w.idx());
      }
    }
  }
  if (prev[b] < 0)
    throw InvalidInput(where + ": vertices " + std::to_string(a) + " and " + std::to_string(b) +
                       " are not connected by mesh edges (different components?)");
  std::vector<int> path = {b};
  for (int v = b; v != a;) path.push_back(v = prev[v]);
  return {path.rbegin(), path.rend()};
}

int nearest_vertex(const OMesh& m, const Vec3& p) {
  int best = -1;
  double bd = std::numeric_limits<double>::infinity();
  for (auto v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    const double d = (m.point(v) - p).sqrnorm();
    if (best < 0 || d < bd) bd = d, best = v.idx();  // best < 0: every distance may overflow to inf
  }
  return best;
}

}  // namespace

Constraints parse_constraints(const TriMesh& tm, const std::string& text, const std::string& where) {
  const OMesh& m = tm.mesh;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InvalidInput(where + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("curves") || !j["curves"].is_array())
    throw InvalidInput(where + ": expected an object {\"curves\": [...]} (see docs/segmentation.md)");
  Constraints c;
  int ci = 0;
  for (const auto& curve : j["curves"]) {
    const std::string at = where + ": curve " + std::to_string(ci++);
    if (!curve.is_object()) throw InvalidInput(at + ": expected an object with \"vertices\" or \"points\"");
    for (auto it = curve.begin(); it != curve.end(); ++it)
      if (it.key() != "vertices" && it.key() != "points" && it.key() != "closed")
        throw InvalidInput(at + ": unknown key '" + it.key() + "' (use vertices, points, closed)");
    std::vector<int> ids;
    if (curve.contains("vertices")) {
      if (!curve["vertices"].is_array()) throw InvalidInput(at + ": \"vertices\" must be a list of vertex ids");
      for (const auto& v : curve["vertices"]) {
        if (!v.is_number_integer()) throw InvalidInput(at + ": vertex ids must be integers");
        const long long id = v.get<long long>();
        if (id < 0 || id >= (long long)m.n_vertices())
          throw InvalidInput(at + ": vertex id " + std::to_string(id) + " outside [0, " +
                             std::to_string(m.n_vertices()) + ")");
        ids.push_back(int(id));
      }
    } else if (curve.contains("points")) {
      if (!curve["points"].is_array()) throw InvalidInput(at + ": \"points\" must be a list of [x, y, z]");
      for (const auto& p : curve["points"]) {
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
          throw InvalidInput(at + ": each point must be [x, y, z]");
        ids.push_back(nearest_vertex(m, Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>())));
      }
    } else {
      throw InvalidInput(at + ": needs \"vertices\" or \"points\"");
    }
    if (ids.size() < 2) throw InvalidInput(at + ": needs at least 2 vertices");
    if (curve.contains("closed") && !curve["closed"].is_boolean())
      throw InvalidInput(at + ": \"closed\" must be true or false, got " + curve["closed"].dump());
    if (curve.value("closed", false)) ids.push_back(ids.front());
    for (std::size_t i = 0; i + 1 < ids.size(); ++i) {
      const auto path = edge_path(m, ids[i], ids[i + 1], at);
      for (std::size_t k = 0; k + 1 < path.size(); ++k) c.edges.push_back({path[k], path[k + 1], Constraints::Tag::User});
    }
  }
  finalize_constraints(c, m);
  return c;
}

Constraints load_constraints(const TriMesh& tm, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open the constraints file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_constraints(tm, s.str(), path);
}

NodeSpec make_load_constraints_spec() {
  NodeSpec s;
  s.type = "load-constraints";
  s.doc = "user feature curves from a JSON file (vertex-id polylines or snapped 3D points)";
  s.inputs = {{"mesh", "TriMesh", "mesh the curves lie on"}, {"file", "File", "JSON curves file (docs/segmentation.md)"}};
  s.outputs = {{"constraints", "Constraints", "edges tagged User"}};
  s.run = [](const NodeInputs& i, const ParamSet&, Context&) {
    const auto& f = i.get<FileValue>("file");
    return NodeOutputs{{"constraints", share_value(load_constraints(i.get<TriMesh>("mesh"), f.path.string()))}};
  };
  return s;
}

}  // namespace patina
