// The layering of the sources (docs/architecture.md): framework <- nodes/geometry <- the stage
// folders of nodes/ <- viewer <- app, with no include pointing back down the list and no cycle
// between stages. Read from the `#include "..."` lines of the tree itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

struct Include {
  std::string file;  // relative to the source root
  int line;
  std::string target;  // as written: "nodes/io/mesh_io.h" or "vtkActor.h"
  bool angled;
};

std::vector<Include> includes_under(const std::string& dir) {
  const fs::path root(PATINA_SOURCE_DIR);
  std::vector<Include> out;
  static const std::regex re(R"(^\s*#\s*include\s*([<"])([^">]+)[">])");
  for (auto& e : fs::recursive_directory_iterator(root / dir)) {
    const auto ext = e.path().extension();
    if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp")) continue;
    std::ifstream in(e.path());
    std::string s;
    int n = 0;
    while (std::getline(in, s)) {
      ++n;
      std::smatch m;
      if (std::regex_search(s, m, re))
        out.push_back({fs::relative(e.path(), root).string(), n, m[2].str(), m[1].str() == "<"});
    }
  }
  return out;
}

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

// "nodes/segmentation/cleanup.cpp" -> "segmentation"; "nodes/register.h" -> "" (the list)
std::string stage_of(const std::string& path) {
  if (!starts_with(path, "nodes/")) return "";
  const auto rest = path.substr(6);
  const auto slash = rest.find('/');
  return slash == std::string::npos ? "" : rest.substr(0, slash);
}

TEST(Layering, FrameworkIncludesNoGeometryAndNoVtk) {
  const auto incs = includes_under("framework");
  ASSERT_FALSE(incs.empty());
  for (auto& i : incs) {
    EXPECT_FALSE(!i.angled && !starts_with(i.target, "framework/")) << i.file << ":" << i.line << " includes " << i.target;
    EXPECT_FALSE(starts_with(i.target, "OpenMesh") || starts_with(i.target, "Eigen") || starts_with(i.target, "vtk"))
        << i.file << ":" << i.line << " includes " << i.target << " (framework/ is domain-agnostic)";
  }
}

TEST(Layering, GeometryDependsOnNothingAboveIt) {
  const auto incs = includes_under("nodes/geometry");
  ASSERT_FALSE(incs.empty());
  for (auto& i : incs) {
    if (i.angled) continue;
    EXPECT_TRUE(starts_with(i.target, "framework/") || starts_with(i.target, "nodes/geometry/"))
        << i.file << ":" << i.line << " includes " << i.target;
  }
}

TEST(Layering, NodesIncludeNoViewerAppTestsOrVtk) {
  const auto incs = includes_under("nodes");
  ASSERT_GT(incs.size(), 100u);
  for (auto& i : incs) {
    EXPECT_FALSE(starts_with(i.target, "viewer/") || starts_with(i.target, "app/") || starts_with(i.target, "tests/"))
        << i.file << ":" << i.line << " includes " << i.target;
    EXPECT_FALSE(starts_with(i.target, "vtk")) << i.file << ":" << i.line << " includes " << i.target;
  }
}

TEST(Layering, EveryNodeSourceSitsInAStageFolder) {
  const std::set<std::string> stages = {"geometry", "io", "segmentation", "domain", "multires", "paint", "metrics"};
  const fs::path nodes = fs::path(PATINA_SOURCE_DIR) / "nodes";
  int seen = 0;
  for (auto& e : fs::recursive_directory_iterator(nodes)) {
    if (!e.is_regular_file()) continue;
    const auto rel = fs::relative(e.path(), PATINA_SOURCE_DIR).string();
    const auto st = stage_of(rel);
    ++seen;
    if (st.empty()) {
      // only the one registration list sits at the top
      EXPECT_TRUE(rel == "nodes/register.h" || rel == "nodes/register.cpp") << rel << " belongs in a stage folder";
    } else {
      EXPECT_TRUE(stages.count(st)) << rel << ": unknown stage folder '" << st << "'";
    }
  }
  EXPECT_GT(seen, 60);
}

TEST(Layering, StagesFormNoCycle) {
  std::map<std::string, std::set<std::string>> deps;  // stage -> stages it includes
  std::map<std::pair<std::string, std::string>, std::string> witness;
  for (auto& i : includes_under("nodes")) {
    const auto from = stage_of(i.file), to = stage_of(i.target);
    if (i.angled || from.empty() || to.empty() || from == to) continue;
    deps[from].insert(to);
    witness.emplace(std::make_pair(from, to), i.file + ":" + std::to_string(i.line) + " includes " + i.target);
  }
  ASSERT_FALSE(deps.empty());
  // depth-first search for a back edge; the message names one include of each edge on the cycle
  std::map<std::string, int> state;  // 0 new, 1 on the stack, 2 done
  std::vector<std::string> stack;
  std::function<void(const std::string&)> visit = [&](const std::string& s) {
    state[s] = 1;
    stack.push_back(s);
    for (auto& t : deps[s]) {
      if (state[t] == 1) {
        std::string msg;
        auto it = std::find(stack.begin(), stack.end(), t);
        for (auto a = it; a != stack.end(); ++a) {
          auto b = std::next(a) == stack.end() ? t : *std::next(a);
          msg += "\n  " + witness[{*a, b}];
        }
        ADD_FAILURE() << "stages include each other in a cycle:" << msg;
      } else if (state[t] == 0) {
        visit(t);
      }
    }
    stack.pop_back();
    state[s] = 2;
  };
  for (auto& [s, _] : deps)
    if (state[s] == 0) visit(s);
  EXPECT_TRUE(deps.count("geometry") == 0 || deps["geometry"].empty());
}

TEST(Layering, VtkOnlyInViewer) {
  for (const char* dir : {"framework", "nodes", "app"})
    for (auto& i : includes_under(dir))
      EXPECT_FALSE(starts_with(i.target, "vtk")) << i.file << ":" << i.line << " includes " << i.target;
  bool viewer_uses_vtk = false;
  for (auto& i : includes_under("viewer")) viewer_uses_vtk |= starts_with(i.target, "vtk");
  EXPECT_TRUE(viewer_uses_vtk) << "the include scan finds no VTK header in viewer/: the test reads nothing";
}

}  // namespace
