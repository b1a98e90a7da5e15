// Node specs of the segmentation module. The specs live here rather than next to
// each kernel so that tests can link the kernels without the framework runtime.
#include <cstdio>
#include <fstream>
#include <memory>

#include "framework/errors.h"
#include "nodes/segmentation/cleanup.h"
#include "nodes/segmentation/detect_features.h"
#include "nodes/io/load_constraints.h"
#include "nodes/segmentation/normal_cvt.h"
#include "nodes/register.h"
#include "nodes/segmentation/sample_regions.h"
#include "nodes/segmentation/spatial_cvt.h"

namespace patina {
namespace {

template <class T>
ValuePtr share(T v) {
  return std::make_shared<const T>(std::move(v));
}

PortSpec in(std::string name, std::string type, std::string doc, bool optional = false) {
  return PortSpec{std::move(name), std::move(type), std::move(doc), optional};
}

NodeSpec detect_features_spec() {
  const DetectFeaturesParams d;
  NodeSpec s;
  s.type = "detect-features";
  s.doc = "feature edges by dihedral angle plus mesh boundaries, merged with optional extra curves";
  s.inputs = {in("mesh", "TriMesh", "input mesh"), in("extra", "Constraints", "curves to add (load-constraints)", true)};
  s.outputs = {{"constraints", "Constraints", "tagged constraint edges and their curves"}};
  s.params = {ParamSpec::real("angle_deg", d.angle_deg, 0, 180, "deg; an edge is a feature when its face normals differ by more"),
              ParamSpec::boolean("include_boundary", d.include_boundary, "add the mesh boundary edges")};
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    DetectFeaturesParams p;
    p.angle_deg = ps.get_real("angle_deg");
    p.include_boundary = ps.get_bool("include_boundary");
    return NodeOutputs{{"constraints", share(detect_features(i.get<TriMesh>("mesh"), i.get_opt<Constraints>("extra"), p))}};
  };
  return s;
}

NodeSpec load_constraints_spec() {
  NodeSpec s;
  s.type = "load-constraints";
  s.doc = "user feature curves from a JSON file (vertex-id polylines or snapped 3D points)";
  s.inputs = {in("mesh", "TriMesh", "mesh the curves lie on"), in("file", "File", "JSON curves file (docs/segmentation.md)")};
  s.outputs = {{"constraints", "Constraints", "edges tagged User"}};
  s.run = [](const NodeInputs& i, const ParamSet&, Context&) {
    const auto& f = i.get<FileValue>("file");
    return NodeOutputs{{"constraints", share(load_constraints(i.get<TriMesh>("mesh"), f.path.string()))}};
  };
  return s;
}

NodeSpec normal_cvt_spec() {
  const NormalCvtParams d;
  NodeSpec s;
  s.type = "normal-cvt";
  s.doc = "normal partition P_N: online k-means of smoothed normals from 26 cube directions (Algorithm 1)";
  s.inputs = {in("mesh", "TriMesh", "input mesh"), in("normals", "FaceField", "smoothed unit face normals"),
              in("constraints", "Constraints", "clip boundaries", true)};
  s.outputs = {{"partition", "Partition", "P_N with its region table"}};
  s.params = {ParamSpec::integer("max_iterations", d.max_iterations, 1, 10000, "sweeps over all faces"),
              ParamSpec::integer("min_region_faces", d.min_region_faces, 1, 1e9, "faces; smaller components are merged"),
              ParamSpec::real("min_region_fraction", d.min_region_fraction, 0, 0.5, "of all faces; smaller components are merged"),
              ParamSpec::integer("threads", d.threads, 0, 1024, "0 = all cores").no_effect()};
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    NormalCvtParams p;
    p.max_iterations = int(ps.get_int("max_iterations"));
    p.min_region_faces = int(ps.get_int("min_region_faces"));
    p.min_region_fraction = ps.get_real("min_region_fraction");
    p.threads = int(ps.get_int("threads"));
    return NodeOutputs{{"partition", share(normal_cvt(i.get<TriMesh>("mesh"), i.get<FaceField>("normals"),
                                                       i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

NodeSpec sample_regions_spec() {
  const SampleRegionsParams d;
  NodeSpec s;
  s.type = "sample-regions";
  s.doc = "spatial-CVT generators per region: farthest-first samples cut at the largest jump (Algorithm 2)";
  s.inputs = {in("mesh", "TriMesh", "input mesh"), in("partition", "Partition", "P_N"),
              in("constraints", "Constraints", "distances do not cross these edges", true)};
  s.outputs = {{"generators", "Generators", "N_0 seeds per region"}};
  s.params = {ParamSpec::integer("seed", d.seed, std::nullopt, std::nullopt, "random seed"),
              ParamSpec::real("sample_fraction", d.sample_fraction, 1e-6, 4, "candidate samples per region face (F_R/2)"),
              ParamSpec::real("max_fraction", d.max_fraction, 1e-6, 1, "farthest-first samples per region face (F_R/4)"),
              ParamSpec::integer("threads", d.threads, 0, 1024, "0 = all cores").no_effect()};
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    SampleRegionsParams p;
    p.seed = ps.get_int("seed");
    p.sample_fraction = ps.get_real("sample_fraction");
    p.max_fraction = ps.get_real("max_fraction");
    p.threads = int(ps.get_int("threads"));
    return NodeOutputs{{"generators", share(sample_regions(i.get<TriMesh>("mesh"), i.get<Partition>("partition"),
                                                            i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

NodeSpec spatial_cvt_spec() {
  const SpatialCvtParams d;
  NodeSpec s;
  s.type = "spatial-cvt";
  s.doc = "refined partition P_S: online k-means of barycenters within each P_N region (Algorithm 1)";
  s.inputs = {in("mesh", "TriMesh", "input mesh"), in("generators", "Generators", "from sample-regions"),
              in("partition", "Partition", "P_N"), in("constraints", "Constraints", "clip boundaries", true)};
  s.outputs = {{"partition", "Partition", "P_S (parents: P_N regions)"}};
  s.params = {ParamSpec::integer("max_iterations", d.max_iterations, 1, 10000, "sweeps over all faces"),
              ParamSpec::integer("min_region_faces", d.min_region_faces, 1, 1e9, "faces; smaller components are merged"),
              ParamSpec::integer("threads", d.threads, 0, 1024, "0 = all cores").no_effect()};
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context&) {
    SpatialCvtParams p;
    p.max_iterations = int(ps.get_int("max_iterations"));
    p.min_region_faces = int(ps.get_int("min_region_faces"));
    p.threads = int(ps.get_int("threads"));
    return NodeOutputs{{"partition", share(spatial_cvt(i.get<TriMesh>("mesh"), i.get<Generators>("generators"),
                                                        i.get<Partition>("partition"),
                                                        i.get_opt<Constraints>("constraints"), p))}};
  };
  return s;
}

NodeSpec cleanup_spec() {
  const CleanupParams d;
  NodeSpec s;
  s.type = "cleanup";
  s.version = 4;  // CHANGELOG.md
  s.doc = "split regions until each is a height field (R1), a disk (R2) with a convex coarse polygon (R3)";
  s.inputs = {in("mesh", "TriMesh", "input mesh"), in("partition", "Partition", "P_S"),
              in("constraints", "Constraints", "clip boundaries", true)};
  s.outputs = {{"partition", "Partition", "cleaned partition"},
               {"report", "Metrics", "region table with R1/R2/R3 status; regions still failing, with reasons"}};
  s.params = {ParamSpec::real("normal_tol_deg", d.normal_tol_deg, 1e-3, 180, "deg; R1 cone of face normals around h"),
              ParamSpec::real("plane_tol_rel", d.plane_tol_rel, 1e-6, 1, "R1 plane distance / region bbox diagonal"),
              ParamSpec::real("boundary_c", d.boundary_c, 1e-6, 1e6, "R3 boundary distance to its polygon / mean edge length"),
              ParamSpec::real("convex_tol_deg", d.convex_tol_deg, 0, 90, "deg; R3 allowed excess over 180 of an interior angle"),
              ParamSpec::real("plane_tol_edges", d.plane_tol_edges, 0, 1e6, "R1 plane distance always allowed / mean edge length (scan noise)"),
              ParamSpec::real("convex_tol_edges", d.convex_tol_edges, 0, 1e6, "R3 reflex corners within this x mean edge of their neighbours' chord are staircase"),
              ParamSpec::boolean("merge_back", d.merge_back, "merge neighbours (same parent) whose union passes R1-R3"),
              ParamSpec::boolean("merge_across_parents", d.merge_across_parents, "merge-back may join regions of different P_N regions"),
              ParamSpec::integer("max_rounds", d.max_rounds, 0, 1000, "split rounds"),
              ParamSpec::integer("stall_rounds", d.stall_rounds, 1, 1000, "stop after this many cycling rounds"),
              ParamSpec::integer("min_region_faces", d.min_region_faces, 1, 1e6, "faces; smaller split pieces rejoin a sibling"),
              ParamSpec::real("max_quad_area_ratio", d.max_quad_area_ratio, 0, 1e6,
                              "R4: split a region whose area per M_H0 quad exceeds this x the input regions' median (0 = off)"),
              ParamSpec::integer("smooth_borders", d.smooth_borders, 0, 1000,
                                 "passes moving border teeth (a face with two border edges to one region around its apex) across (0 = off)"),
              ParamSpec::real("tooth_deg", d.tooth_deg, 0, 180,
                              "after the rounds, teeth whose third edge is bent by at least this many degrees move across, "
                              "unless a region would fail (0 = off)"),
              ParamSpec::integer("threads", d.threads, 0, 1024, "0 = all cores").no_effect()};
  s.run = [](const NodeInputs& i, const ParamSet& ps, Context& ctx) {
    CleanupParams p;
    p.smooth_borders = int(ps.get_int("smooth_borders"));
    p.tooth_deg = ps.get_real("tooth_deg");
    p.normal_tol_deg = ps.get_real("normal_tol_deg");
    p.plane_tol_rel = ps.get_real("plane_tol_rel");
    p.boundary_c = ps.get_real("boundary_c");
    p.convex_tol_deg = ps.get_real("convex_tol_deg");
    p.plane_tol_edges = ps.get_real("plane_tol_edges");
    p.convex_tol_edges = ps.get_real("convex_tol_edges");
    p.merge_back = ps.get_bool("merge_back");
    p.merge_across_parents = ps.get_bool("merge_across_parents");
    p.max_rounds = int(ps.get_int("max_rounds"));
    p.stall_rounds = int(ps.get_int("stall_rounds"));
    p.min_region_faces = int(ps.get_int("min_region_faces"));
    p.max_quad_area_ratio = ps.get_real("max_quad_area_ratio");
    p.threads = int(ps.get_int("threads"));
    CleanupResult r = cleanup(i.get<TriMesh>("mesh"), i.get<Partition>("partition"),
                              i.get_opt<Constraints>("constraints"), p);
    for (int k = 0; k < r.partition.num_regions; ++k)
      if (!r.status[k].ok()) ctx.log("region " + std::to_string(k) + " still fails: " + r.status[k].reason);
    Metrics report = r.report();
    return NodeOutputs{{"partition", share(std::move(r.partition))}, {"report", share(std::move(report))}};
  };
  return s;
}

// Constraint curves as OBJ polylines: one "v" per curve vertex, one "l" per curve.
void export_constraints_obj(const Constraints& c, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw IoError(path.string() + ": cannot write the constraints");
  out << "# patina constraints: " << c.edges.size() << " edges, " << c.curves.size() << " curves\n";
  out.precision(17);
  for (const auto& pts : c.curve_points)
    for (const auto& q : pts) out << "v " << q[0] << ' ' << q[1] << ' ' << q[2] << '\n';
  std::size_t base = 1;
  for (const auto& pts : c.curve_points) {
    out << 'l';
    for (std::size_t k = 0; k < pts.size(); ++k) out << ' ' << base + k;
    out << '\n';
    base += pts.size();
  }
}

// Constraint curves as a PLY with vertices and edges (vertex property `mesh_vertex`).
void export_constraints_ply(const Constraints& c, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw IoError(path.string() + ": cannot write the constraints");
  std::size_t nv = 0, ne = 0;
  for (const auto& pts : c.curve_points) nv += pts.size(), ne += pts.empty() ? 0 : pts.size() - 1;
  out << "ply\nformat ascii 1.0\nelement vertex " << nv
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty int mesh_vertex\nelement edge " << ne
      << "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  out.precision(17);
  for (std::size_t i = 0; i < c.curve_points.size(); ++i)
    for (std::size_t k = 0; k < c.curve_points[i].size(); ++k) {
      const auto& q = c.curve_points[i][k];
      out << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << (i < c.curves.size() ? c.curves[i][k] : -1) << '\n';
    }
  std::size_t base = 0;
  for (const auto& pts : c.curve_points) {
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) out << base + k << ' ' << base + k + 1 << '\n';
    base += pts.size();
  }
}

}  // namespace

void register_segmentation_nodes(Registry& registry) {
  registry.add_node(detect_features_spec());
  registry.add_node(load_constraints_spec());
  registry.add_node(normal_cvt_spec());
  registry.add_node(sample_regions_spec());
  registry.add_node(spatial_cvt_spec());
  registry.add_node(cleanup_spec());
  registry.add_exporter("Constraints", ".obj", "feature curves as OBJ polylines (v + l records)",
                        [](const Value& v, const std::filesystem::path& p) {
                          export_constraints_obj(value_as<Constraints>(v), p);
                        });
  registry.add_exporter("Constraints", ".ply", "feature curves as a PLY of vertices and edges",
                        [](const Value& v, const std::filesystem::path& p) {
                          export_constraints_ply(value_as<Constraints>(v), p);
                        });
}

}  // namespace patina
