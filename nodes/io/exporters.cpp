// The exporters of the shared value types (TriMesh, Image, Partition, FaceField, Generators,
// Constraints): what `--out` and `patina export` write for them. They live with the file
// writers, so the value types beneath them know nothing of file formats.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "framework/errors.h"
#include "framework/node.h"
#include "framework/registry.h"
#include "nodes/geometry/types.h"
#include "nodes/io/image_io.h"
#include "nodes/io/mesh_io.h"
#include "nodes/register.h"

namespace patina {

namespace {

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

std::ofstream open_out(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw IoError("cannot write '" + path.string() + "'");
  return out;
}

void write_json(const nlohmann::json& j, const std::filesystem::path& path) {
  auto out = open_out(path);
  out << j.dump(1) << "\n";
  if (!out) throw IoError("cannot write '" + path.string() + "'");
}

const char* tag_name(Constraints::Tag t) {
  switch (t) {
    case Constraints::Tag::Feature: return "feature";
    case Constraints::Tag::Boundary: return "boundary";
    case Constraints::Tag::User: return "user";
  }
  return "?";
}

nlohmann::json partition_json(const Partition& p) {
  nlohmann::json regions = nlohmann::json::array();
  for (auto& g : p.regions)
    regions.push_back({{"normal", vec_json(g.normal)},
                       {"center", vec_json(g.center)},
                       {"area", g.area},
                       {"faces", g.faces},
                       {"parent", g.parent}});
  return {{"num_regions", p.num_regions}, {"labels", p.labels}, {"regions", regions}};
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

void register_value_exporters(Registry& registry) {
  for (const char* ext : {".ply", ".obj", ".off", ".stl"}) {
    std::string doc = std::string("mesh as ") + (ext + 1) +
                      (std::string(ext) == ".ply" ? " (binary, vertex colors)"
                       : std::string(ext) == ".obj" ? " (UVs; with a texture also <stem>.mat and <stem>_texture.png)"
                                                    : "");
    registry.add_exporter(TriMesh::kTypeName, ext, doc, [](const Value& v, const std::filesystem::path& p) {
      write_mesh(value_as<TriMesh>(v), p.string());
    });
  }
  registry.add_exporter(Image::kTypeName, ".png", "8-bit PNG", [](const Value& v, const std::filesystem::path& p) {
    write_image(value_as<Image>(v), p.string());
  });
  registry.add_exporter(
      Partition::kTypeName, ".json", "labels per face and the region table (a PLY needs the mesh: patina export)",
      [](const Value& v, const std::filesystem::path& p) { write_json(partition_json(value_as<Partition>(v)), p); });
  registry.add_context_exporter(
      Partition::kTypeName, ".ply",
      "mesh PLY with an int per-face `region` property and per-face colors (mesh = the producer's TriMesh input)",
      [](const Value& v, const NodeInputs& producer, const std::filesystem::path& p) {
        const TriMesh* mesh = producer.get_opt<TriMesh>("mesh");
        for (auto& [port, value] : producer.values())
          if (!mesh && value && value->type_name() == TriMesh::kTypeName) mesh = &value_as<TriMesh>(*value);
        if (!mesh)
          throw InvalidInput("cannot export a Partition as .ply: the node that made it has no TriMesh input; "
                             "export .json or .csv instead");
        write_partition_ply(*mesh, value_as<Partition>(v), p.string());
      });
  registry.add_exporter(Partition::kTypeName, ".csv", "face,region per line",
                        [](const Value& v, const std::filesystem::path& p) {
                          auto& part = value_as<Partition>(v);
                          auto out = open_out(p);
                          out << "face,region\n";
                          for (std::size_t f = 0; f < part.labels.size(); ++f) out << f << "," << part.labels[f] << "\n";
                        });
  registry.add_exporter(FaceField::kTypeName, ".json", "{\"values\": [[x, y, z] per face]}",
                        [](const Value& v, const std::filesystem::path& p) {
                          nlohmann::json vals = nlohmann::json::array();
                          for (auto& x : value_as<FaceField>(v).values) vals.push_back(vec_json(x));
                          write_json({{"values", vals}}, p);
                        });
  registry.add_exporter(FaceField::kTypeName, ".csv", "face,x,y,z per line",
                        [](const Value& v, const std::filesystem::path& p) {
                          auto& vals = value_as<FaceField>(v).values;
                          auto out = open_out(p);
                          out.precision(17);
                          out << "face,x,y,z\n";
                          for (std::size_t f = 0; f < vals.size(); ++f)
                            out << f << "," << vals[f][0] << "," << vals[f][1] << "," << vals[f][2] << "\n";
                        });
  registry.add_exporter(Generators::kTypeName, ".json", "{\"seeds\": [{face, region, point}]}",
                        [](const Value& v, const std::filesystem::path& p) {
                          nlohmann::json seeds = nlohmann::json::array();
                          for (auto& s : value_as<Generators>(v).seeds)
                            seeds.push_back({{"face", s.face}, {"region", s.region}, {"point", vec_json(s.point)}});
                          write_json({{"seeds", seeds}}, p);
                        });
  registry.add_exporter(Generators::kTypeName, ".ply", "seed points (ASCII PLY point cloud, int region per vertex)",
                        [](const Value& v, const std::filesystem::path& p) {
                          auto& seeds = value_as<Generators>(v).seeds;
                          auto out = open_out(p);
                          out.precision(17);
                          out << "ply\nformat ascii 1.0\nelement vertex " << seeds.size()
                              << "\nproperty double x\nproperty double y\nproperty double z\n"
                                 "property int face\nproperty int region\nend_header\n";
                          for (auto& s : seeds)
                            out << s.point[0] << " " << s.point[1] << " " << s.point[2] << " " << s.face << " "
                                << s.region << "\n";
                        });
  registry.add_exporter(Constraints::kTypeName, ".json",
                        "{\"edges\": [[v0, v1, tag]], \"curves\": [[vertex ids]]} (vertex ids of the mesh)",
                        [](const Value& v, const std::filesystem::path& p) {
                          auto& c = value_as<Constraints>(v);
                          nlohmann::json edges = nlohmann::json::array();
                          for (auto& e : c.edges) edges.push_back({e.v0, e.v1, tag_name(e.tag)});
                          write_json({{"edges", edges}, {"curves", c.curves}}, p);
                        });
  registry.add_exporter(Constraints::kTypeName, ".obj", "feature curves as OBJ polylines (v + l records)",
                        [](const Value& v, const std::filesystem::path& p) {
                          export_constraints_obj(value_as<Constraints>(v), p);
                        });
  registry.add_exporter(Constraints::kTypeName, ".ply", "feature curves as a PLY of vertices and edges",
                        [](const Value& v, const std::filesystem::path& p) {
                          export_constraints_ply(value_as<Constraints>(v), p);
                        });
}

}  // namespace patina
