#pragma once
//! Internal to viewer/: Patina values as VTK data sets. Every builder checks indices and throws
//! InvalidInput rather than reading out of range.
#include <string>
#include <vector>

#include <vtkImageData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "nodes/geometry/domain.h"
#include "nodes/geometry/multires.h"
#include "nodes/geometry/types.h"
#include "viewer/viewer.h"

namespace patina::viewer {

std::string type_of(const ViewItem& item);
//! item.mesh, or InvalidInput saying which value needed it
const TriMesh& require_mesh(const ViewItem& item);

//! points (double) and triangles in face order: cell i = face i
vtkSmartPointer<vtkPolyData> mesh_polydata(const OMesh& mesh);
//! points and quads: cell i = quad i
vtkSmartPointer<vtkPolyData> quads_polydata(const std::vector<Vec3>& points,
                                            const std::vector<std::array<int, 4>>& quads,
                                            const std::string& what);
//! points and triangles: cell i = triangle i
vtkSmartPointer<vtkPolyData> triangles_polydata(const std::vector<Vec3>& points,
                                                const std::vector<std::array<int, 3>>& triangles,
                                                const std::string& what);
//! the level the options select (-1 = finest), InvalidInput when out of range or empty
const MultiresSurface::Level& select_level(const MultiresSurface& s, int level, int* index = nullptr);
//! shape number of every quad (docs/architecture.md, "The method")
std::vector<double> shape_numbers(const std::vector<Vec3>& points,
                                  const std::vector<std::array<int, 4>>& quads);
//! shape number of one quad: mean of the corner condition numbers, / 2 (square = 1)
double shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);
//! unit normal of each face from its points (zero when degenerate)
std::vector<Vec3> geometric_face_normals(const OMesh& mesh);
//! RGB(A) image as vtkImageData (origin at the bottom-left, as VTK wants), unsigned char
vtkSmartPointer<vtkImageData> image_data(const Image& image);

//! the full export of an item, every field as point / cell / field data (docs/viewer.md)
vtkSmartPointer<vtkPolyData> export_polydata(const ViewItem& item, const VtpOptions& options);

}  // namespace patina::viewer
