// Damaged scans through the shape path with default parameters. Each damage class of the scan
// zoo (bench/make_zoo.py) is applied, in the test, to data/bunny_small.obj and written as an
// OBJ; load-mesh with `repair: true` (as every shipped graph loads) must list the repair, and
// the nodes up to M_H0 (graphs/shape.yaml's chain, node defaults) must give regions that pass
// R1-R3 by the test-side checkers and an all-quad M_H0. One CLI run of graphs/shape.yaml as
// shipped, on a mesh with every damage, checks the exit status and the repairs in the run
// summary and the report.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/domain/extract.h"
#include "nodes/io/mesh_io.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/domain/quadrangulate.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/smooth_normals.h"
#include "nodes/segmentation/spatial_cvt.h"
#include "tests/fixtures/cli.h"
#include "tests/fixtures/partition_checks.h"

using namespace patina;
namespace fs = std::filesystem;

namespace {

struct Soup {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> faces;
};

Soup bunny() {
  const TriMesh m = fixtures::load_with_openmesh(fixtures::data_path("bunny_small.obj"));
  Soup s;
  for (auto vh : m.mesh.vertices()) s.points.push_back(m.mesh.point(vh));
  for (auto fh : m.mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto vh : m.mesh.fv_range(fh)) t[k++] = vh.idx();
    s.faces.push_back(t);
  }
  return s;
}

double diagonal(const Soup& s) {
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (auto& p : s.points) lo.minimize(p), hi.maximize(p);
  return (hi - lo).norm();
}

double mean_edge(const Soup& s) {
  double sum = 0;
  for (auto& t : s.faces)
    for (int k = 0; k < 3; ++k) sum += (s.points[t[k]] - s.points[t[(k + 1) % 3]]).norm();
  return sum / (3.0 * double(s.faces.size()));
}

Vec3 normal_of(const Soup& s, const std::array<int, 3>& t) {
  return OpenMesh::cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]).normalized();
}

// the zoo's damage classes, with the zoo's settings scaled to a small mesh where a count is fixed
struct Damage {
  const char* name;
  void (*apply)(Soup&, std::mt19937_64&);
};

void noise(Soup& s, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 0.0005 * diagonal(s));
  for (auto& p : s.points) p += Vec3(g(rng), g(rng), g(rng));
}

void holes(Soup& s, std::mt19937_64& rng) {
  const double r = 0.01 * diagonal(s) * 3;  // three zoo radii: a hole of a few faces on 3.7K faces
  std::vector<Vec3> centers;
  for (int i = 0; i < 5; ++i) centers.push_back(s.points[rng() % s.points.size()]);
  std::vector<std::array<int, 3>> kept;
  for (auto& t : s.faces) {
    bool gone = false;
    for (int v : t)
      for (auto& c : centers) gone = gone || (s.points[v] - c).norm() < r;
    if (!gone) kept.push_back(t);
  }
  s.faces = kept;
}

void flipped(Soup& s, std::mt19937_64&) {
  for (auto& t : s.faces) std::swap(t[1], t[2]);  // one component: the whole mesh inside out
}

void dupes(Soup& s, std::mt19937_64& rng) {
  const std::size_t nv = s.points.size();
  std::set<int> pick;
  while (pick.size() < nv / 100) pick.insert(int(rng() % nv));
  for (int v : pick) {
    const int copy = int(s.points.size());
    s.points.push_back(s.points[v]);
    int seen = 0;
    for (auto& t : s.faces)
      for (int& x : t)
        if (x == v && (seen++ % 2)) x = copy;  // every other face of the fan moves to the copy
  }
}

void reversed(Soup& s, std::mt19937_64& rng) {
  std::set<std::size_t> pick;
  while (pick.size() < s.faces.size() / 100) pick.insert(rng() % s.faces.size());
  for (auto f : pick) std::swap(s.faces[f][1], s.faces[f][2]);
}

void non_manifold(Soup& s, std::mt19937_64& rng) {
  const double h = mean_edge(s);
  for (int i = 0; i < 3; ++i) {  // a third face on an edge
    auto t = s.faces[rng() % s.faces.size()];
    s.points.push_back(0.5 * (s.points[t[0]] + s.points[t[1]]) + h * normal_of(s, t));
    s.faces.push_back({t[0], t[1], int(s.points.size()) - 1});
  }
  for (int i = 0; i < 3; ++i) {  // a bow tie: a triangle touching the surface at one vertex
    auto t = s.faces[rng() % s.faces.size()];
    const Vec3 n = normal_of(s, t), e = (s.points[t[1]] - s.points[t[0]]).normalized();
    s.points.push_back(s.points[t[0]] + h * n);
    s.points.push_back(s.points[t[0]] + h * n + h * e);
    s.faces.push_back({t[0], int(s.points.size()) - 2, int(s.points.size()) - 1});
  }
}

void degenerate(Soup& s, std::mt19937_64& rng) {
  for (int i = 0; i < 2; ++i) {  // a face repeating a vertex
    auto t = s.faces[rng() % s.faces.size()];
    s.faces.push_back({t[0], t[1], t[0]});
  }
  // a zero-area face: its third vertex is a copy of its first (welded, then repeated)
  auto t = s.faces[rng() % s.faces.size()];
  s.points.push_back(s.points[t[0]]);
  s.faces.push_back({t[0], t[1], int(s.points.size()) - 1});
}

const Damage kDamages[] = {{"noise", noise},       {"holes", holes},       {"flipped", flipped},
                           {"dupes", dupes},       {"reversed", reversed}, {"nonmanifold", non_manifold},
                           {"degenerate", degenerate}};

std::string write_obj(const Soup& s, const fs::path& file) {
  std::ofstream o(file);
  o.precision(9);
  for (auto& p : s.points) o << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (auto& t : s.faces) o << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  return file.string();
}

Soup damaged(const Damage& d) {
  Soup s = bunny();
  std::mt19937_64 rng(17);
  d.apply(s, rng);
  return s;
}

// what load-mesh must report for each class
void expect_repairs(const std::string& name, const Soup& clean, const Soup& s, const RepairLog& r) {
  if (name == "noise") {
    EXPECT_TRUE(r.empty()) << r.summary();
  } else if (name == "holes") {
    // nothing to weld, drop or flip; a rim vertex left with two fans may be split
    EXPECT_EQ(r.vertices_welded + r.degenerate_faces_dropped + r.faces_flipped + r.non_manifold_edges_cut, 0)
        << r.summary();
  } else if (name == "flipped") {
    EXPECT_EQ(r.components_reversed, 1);
    EXPECT_EQ(r.faces_flipped, int(s.faces.size()));
  } else if (name == "dupes") {
    EXPECT_EQ(r.vertices_welded, int(s.points.size() - clean.points.size()));
    EXPECT_EQ(r.vertices_split, 0);
  } else if (name == "reversed") {
    EXPECT_EQ(r.faces_flipped, int(clean.faces.size() / 100));
    EXPECT_EQ(r.components_reversed, 0);
  } else if (name == "nonmanifold") {
    EXPECT_EQ(r.non_manifold_edges_cut, 3);
    EXPECT_GE(r.vertices_split, 3 + 2 * 3);  // each bow tie's vertex, each cut fin's two vertices
  } else if (name == "degenerate") {
    EXPECT_EQ(r.degenerate_faces_dropped, 3);
    EXPECT_EQ(r.vertices_welded, 1);
    EXPECT_EQ(r.non_manifold_edges_cut + r.vertices_split, 0) << r.summary();
  }
  EXPECT_NE(r.summary(), "") << name;
}

class DamagedScan : public ::testing::TestWithParam<Damage> {};

TEST_P(DamagedScan, RepairsAreListedAndEveryRegionPassesUpToQuads) {
  const Damage d = GetParam();
  const fs::path tmp = patina::fixtures::temp_dir(std::string("damaged_") + d.name);
  const Soup clean = bunny(), s = damaged(d);
  LoadMeshOptions o;
  o.repair = true;
  const LoadedMesh l = load_mesh_file(write_obj(s, tmp / "scan.obj"), o);
  expect_repairs(d.name, clean, s, l.repairs);
  const TriMesh& m = l.mesh;
  // graphs/shape.yaml's chain with its parameters (smooth-normals 10 passes, features at 45
  // degrees with the mesh boundary as constraints), node defaults otherwise
  SmoothNormalsParams sn;
  sn.iterations = 10;
  const FaceField n = smooth_normals(m, sn);
  DetectFeaturesParams fp;
  fp.angle_deg = 45;
  const Constraints c = detect_features(m, nullptr, fp);
  const Partition pn = normal_cvt(m, n, &c);
  const Generators g = sample_regions(m, pn, &c);
  const Partition ps = spatial_cvt(m, g, pn, &c);
  const CleanupParams cp;
  const CleanupResult r = cleanup(m, ps, &c, cp);
  EXPECT_EQ(r.failing, 0) << r.report().data["failures"].dump();
  const Partition& q = r.partition;
  const auto rules = fixtures::rules_of(cp);
  for (const auto& f : {fixtures::check_labels(m, q), fixtures::check_connected(m, q, &c),
                        fixtures::check_no_constraint_crossing(m, q, &c), fixtures::check_R1(m, q, rules),
                        fixtures::check_R2(m, q), fixtures::check_R3(m, q, &c, rules)})
    EXPECT_TRUE(f.empty()) << d.name << ": " << f.size() << " failures, first: " << f.front();
  const PolyMesh coarse = extract_coarse_mesh(m, q, &c);
  EXPECT_EQ(check_polymesh(coarse), "");
  const QuadMesh quads = quadrangulate(coarse);
  ASSERT_GT(quads.faces.size(), 0u);
  for (const auto& f : quads.faces) {  // M_H0: every face a quad of four distinct vertices
    std::set<int> v(f.begin(), f.end());
    EXPECT_EQ(v.size(), 4u);
    for (int x : f) EXPECT_TRUE(x >= 0 && x < int(quads.points.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(ZooClasses, DamagedScan, ::testing::ValuesIn(kDamages),
                         [](const auto& info) { return std::string(info.param.name); });

// a scan with holes stored inside out still encloses a volume: it is turned outward; a flat
// sheet has none, so its majority winding stays (here: all its faces, reversed or not)
TEST(DamagedScan, AnOpenScanStoredInsideOutIsTurnedOutwardASheetKeepsItsWinding) {
  const fs::path tmp = patina::fixtures::temp_dir("damaged_open_flipped");
  Soup s = bunny();
  std::mt19937_64 rng(17);
  holes(s, rng);
  flipped(s, rng);
  LoadMeshOptions o;
  o.repair = true;
  const RepairLog r = load_mesh_file(write_obj(s, tmp / "open.obj"), o).repairs;
  EXPECT_EQ(r.components_reversed, 1) << r.summary();
  EXPECT_EQ(r.faces_flipped, int(s.faces.size()));
  Soup sheet;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) sheet.points.push_back(Vec3(i, j, 0.1 * ((i * j) % 3)));
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      const int v = 6 * j + i;
      sheet.faces.push_back({v, v + 7, v + 1});  // facing -z
      sheet.faces.push_back({v, v + 6, v + 7});
    }
  const RepairLog q = load_mesh_file(write_obj(sheet, tmp / "sheet.obj"), o).repairs;
  EXPECT_TRUE(q.empty()) << q.summary();
}

TEST(DamagedScan, NonFiniteCoordinatesAreRefusedWithThePlaceAndTheFix) {
  const fs::path tmp = patina::fixtures::temp_dir("damaged_nan");
  Soup s = bunny();
  s.points[7][1] = std::nan("");
  LoadMeshOptions o;
  o.repair = true;
  try {
    load_mesh_file(write_obj(s, tmp / "nan.obj"), o);
    FAIL() << "a NaN coordinate was accepted";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("nan.obj"), std::string::npos) << msg;
    EXPECT_NE(msg.find("vertex 7"), std::string::npos) << msg;
    EXPECT_NE(msg.find("repair cannot"), std::string::npos) << msg;
  }
}

TEST(DamagedScan, ShapeGraphAsShippedTakesEveryDamageAndListsTheRepairs) {
  const fs::path tmp = patina::fixtures::temp_dir("damaged_graph");
  Soup s = bunny();
  std::mt19937_64 rng(17);
  for (const auto& d : kDamages) d.apply(s, rng);
  const std::string mesh = write_obj(s, tmp / "all.obj");
  auto r = patina::fixtures::run_patina("run '" + (patina::fixtures::source_dir() / "graphs/shape.yaml").string() + "' --input mesh='" +
                               mesh + "' --set metrics.samples=20000 --cache-dir '" + (tmp / "cache").string() +
                               "' --out '" + (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("all.obj: repair: welded"), std::string::npos) << r.err;  // the run summary
  const auto j = patina::fixtures::read_json(tmp / "out/report.json");
  const auto& rep = j["metrics"]["load.repairs"];
  ASSERT_TRUE(rep.is_object()) << j["metrics"].dump().substr(0, 400);
  EXPECT_TRUE(rep["repair"].get<bool>());
  for (const char* k : {"vertices_welded", "degenerate_faces_dropped", "faces_flipped", "non_manifold_edges_cut",
                        "vertices_split"})
    EXPECT_GT(rep[k].get<int>(), 0) << k << ": " << rep.dump();
  EXPECT_NE(patina::fixtures::read_text(tmp / "out/report.md").find("load.repairs"), std::string::npos);
  EXPECT_EQ(j["metrics"]["clean.report"]["failing"].get<int>(), 0);
}

}  // namespace
