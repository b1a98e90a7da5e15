#pragma once
//! Mesh file IO behind `read_mesh` / `write_mesh` (nodes/geometry/types.h): OpenMesh's parsers feed a
//! raw polygon soup (nothing dropped), which is validated — or repaired — before the OpenMesh
//! mesh is built. See docs/io.md for the checks, their order and what `repair` does.
//! \throw IoError (unreadable / unparsable file), InvalidInput (bad mesh content).
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "nodes/geometry/types.h"

namespace patina {

//! What a file holds, as read: polygons (not yet triangulated), per-corner UVs (OBJ `vt`),
//! per-vertex UVs (PLY u,v), vertex colors in [0, 1], texture names (OBJ map_Kd).
struct RawMesh {
  std::string name;  //!< file name, for messages
  std::vector<Vec3> points;
  std::vector<std::vector<int>> polygons;
  std::vector<std::vector<Vec2>> polygon_uvs;  //!< empty, or one list per polygon
  std::vector<Vec3> vertex_colors;             //!< empty or #V
  std::vector<Vec2> vertex_uvs;                //!< empty or #V
  std::vector<std::string> textures;           //!< map_Kd file names, as written
  std::string material_dir;                    //!< folder of the first mtllib (OBJ)
  int dropped_degenerate = 0;                  //!< faces OpenMesh's OBJ reader skipped (repair)
  std::vector<std::string> warnings;           //!< non-fatal findings, for the node's log
};

//! Reads a PLY (ASCII/binary), OBJ, OFF or STL file into a RawMesh through OpenMesh's
//! readers, plus the cross-checks for what those readers skip silently (see docs/io.md).
RawMesh read_raw_mesh(const std::string& path, bool repair);

//! What `repair` changed.
struct RepairLog {
  int vertices_welded = 0;  //!< vertices joined to a lower-id vertex at the same position
  int degenerate_faces_dropped = 0;
  int faces_flipped = 0;
  int components_reversed = 0;  //!< components of which more than half the faces were flipped (stored inside out)
  int non_manifold_edges_cut = 0;  //!< edge glues cut: extra faces of non-manifold edges, non-orientable seams
  int vertices_split = 0;        //!< new vertex copies made to separate fans
  int faces_isolated = 0;        //!< last resort: a face given its own vertex copies
  int unreferenced_removed = 0;
  bool empty() const;
  std::string summary() const;  //!< "dropped 2 degenerate faces, flipped 10 faces, ..."
  nlohmann::json to_json() const;  //!< every count by name, plus `summary`
};

//! Validates (or, with opts.repair, repairs) the soup and builds the TriMesh: fan
//! triangulation in file order, face normals, colors, corner UVs. Does not load textures.
TriMesh build_trimesh(const RawMesh& raw, const LoadMeshOptions& opts, RepairLog* log = nullptr);

//! read_mesh with what it found on the way: repairs made and warnings (missing material
//! library or texture, unreferenced vertices kept).
struct LoadedMesh {
  TriMesh mesh;
  RepairLog repairs;
  std::vector<std::string> warnings;
};
LoadedMesh load_mesh_file(const std::string& path, const LoadMeshOptions& opts = {});

//! The files an OBJ depends on: its mtllib material files and their map_Kd textures (missing
//! ones included), for the input's content hash. Reads only `mtllib` / `map_Kd` lines.
std::vector<std::filesystem::path> obj_sidecars(const std::filesystem::path& obj);

//! Loads an image through OpenImageIO (any format it reads), values in [0, 1]; same as
//! load_image in nodes/io/image_io.h.
Image read_image(const std::string& path);
//! Writes an image by extension; same as save_image in nodes/io/image_io.h.
void write_image(const Image& image, const std::string& path);

//! A categorical color for region `r` (deterministic), 8-bit RGB.
std::array<unsigned char, 3> region_color(int r);

}  // namespace patina
