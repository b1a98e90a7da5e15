// .vtp exports read back with VTK's own reader give the same fields and values.
#include <gtest/gtest.h>

#include <filesystem>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include "framework/errors.h"
#include "tests/viewer/test_meshes.h"
#include "viewer/palette.h"
#include "viewer/viewer.h"
#include "viewer/vtk_data.h"

namespace patina {
namespace {

namespace fs = std::filesystem;

vtkSmartPointer<vtkPolyData> round_trip(const ViewItem& item, const std::string& name, VtpOptions o = {}) {
  auto dir = fs::temp_directory_path() / "patina_viewer_vtp";
  fs::create_directories(dir);
  auto path = dir / (name + ".vtp");
  export_vtp(item, path, o);
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName(path.string().c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> pd = reader->GetOutput();
  // every array of the in-memory export comes back with the same name, shape and values
  auto mem = viewer::export_polydata(item, o);
  EXPECT_EQ(pd->GetNumberOfPoints(), mem->GetNumberOfPoints());
  EXPECT_EQ(pd->GetNumberOfCells(), mem->GetNumberOfCells());
  for (vtkIdType i = 0; i < mem->GetNumberOfPoints(); ++i) {
    double a[3], b[3];
    mem->GetPoint(i, a);
    pd->GetPoint(i, b);
    EXPECT_TRUE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) << name << " point " << i;
  }
  for (auto [m, r] : {std::pair<vtkFieldData*, vtkFieldData*>{mem->GetPointData(), pd->GetPointData()},
                      {mem->GetCellData(), pd->GetCellData()},
                      {mem->GetFieldData(), pd->GetFieldData()}}) {
    EXPECT_EQ(m->GetNumberOfArrays(), r->GetNumberOfArrays()) << name;
    for (int i = 0; i < m->GetNumberOfArrays(); ++i) {
      auto* ma = m->GetAbstractArray(i);
      auto* ra = r->GetAbstractArray(ma->GetName());
      EXPECT_NE(ra, nullptr) << name << ": array " << ma->GetName() << " missing";
      if (!ra) continue;
      EXPECT_EQ(ma->GetDataType(), ra->GetDataType()) << ma->GetName();
      EXPECT_EQ(ma->GetNumberOfComponents(), ra->GetNumberOfComponents()) << ma->GetName();
      EXPECT_EQ(ma->GetNumberOfTuples(), ra->GetNumberOfTuples()) << ma->GetName();
      if (ma->GetNumberOfValues() != ra->GetNumberOfValues()) continue;
      for (vtkIdType k = 0; k < ma->GetNumberOfValues(); ++k) {
        EXPECT_EQ(ma->GetVariantValue(k).ToString(), ra->GetVariantValue(k).ToString())
            << name << ": " << ma->GetName() << "[" << k << "]";
      }
    }
  }
  return pd;
}

std::vector<vtkIdType> cell_points(vtkPolyData* pd, vtkIdType c) {
  auto ids = vtkSmartPointer<vtkIdList>::New();
  pd->GetCellPoints(c, ids);
  std::vector<vtkIdType> v;
  for (vtkIdType i = 0; i < ids->GetNumberOfIds(); ++i) v.push_back(ids->GetId(i));
  return v;
}

TEST(Vtp, TriMeshKeepsGeometryNormalsColorsAndUvs) {
  auto m = fixtures::grid_mesh(5, 0.7);
  for (auto vh : m->mesh.vertices()) m->vertex_colors.push_back(Vec3(0.1 * vh.idx() / 36.0, 0.25, 0.125));
  for (auto fh : m->mesh.faces()) {
    for (auto vh : m->mesh.fv_range(fh)) m->corner_uvs.push_back(Vec2(m->point(vh.idx())[0] / 5, m->point(vh.idx())[1] / 5));
  }
  m->texture_name = "bunny.png";
  auto pd = round_trip({m, nullptr, nullptr, nullptr, "m"}, "trimesh");
  ASSERT_EQ(pd->GetNumberOfPolys(), 50);
  int f = 0;
  for (auto fh : m->mesh.faces()) {
    auto ids = cell_points(pd, f);
    int k = 0;
    for (auto vh : m->mesh.fv_range(fh)) EXPECT_EQ(ids[k++], vh.idx());
    double n[3];
    pd->GetCellData()->GetArray("face_normal")->GetTuple(f, n);
    auto want = m->mesh.normal(fh);
    EXPECT_EQ(n[0], want[0]);
    EXPECT_EQ(n[2], want[2]);
    double uv[6];
    pd->GetCellData()->GetArray("corner_uv")->GetTuple(f, uv);
    EXPECT_EQ(uv[2], m->corner_uvs[3 * f + 1][0]);
    EXPECT_EQ(uv[5], m->corner_uvs[3 * f + 2][1]);
    ++f;
  }
  double c[3];
  pd->GetPointData()->GetArray("color")->GetTuple(7, c);
  EXPECT_EQ(c[0], m->vertex_colors[7][0]);
  ASSERT_NE(pd->GetPointData()->GetTCoords(), nullptr);  // seamless uvs become point texture coords
  auto* tex = vtkStringArray::SafeDownCast(pd->GetFieldData()->GetAbstractArray("texture_name"));
  ASSERT_NE(tex, nullptr);
  EXPECT_EQ(tex->GetValue(0), "bunny.png");
}

TEST(Vtp, PartitionKeepsLabelsAndRegionTable) {
  auto m = fixtures::grid_mesh(6);
  auto p = fixtures::block_partition(6, 3);
  auto pd = round_trip({p, m, nullptr, nullptr, "p"}, "partition");
  auto* region = pd->GetCellData()->GetArray("region");
  ASSERT_NE(region, nullptr);
  for (std::size_t f = 0; f < p->labels.size(); ++f) EXPECT_EQ(region->GetTuple1(f), p->labels[f]);
  auto* fd = pd->GetFieldData();
  for (int r = 0; r < p->num_regions; ++r) {
    EXPECT_EQ(fd->GetArray("region_area")->GetTuple1(r), p->regions[r].area);
    EXPECT_EQ(fd->GetArray("region_faces")->GetTuple1(r), p->regions[r].faces);
    EXPECT_EQ(fd->GetArray("region_parent")->GetTuple1(r), p->regions[r].parent);
    EXPECT_EQ(fd->GetArray("region_center")->GetComponent(r, 0), p->regions[r].center[0]);
    EXPECT_EQ(fd->GetArray("region_normal")->GetComponent(r, 2), p->regions[r].normal[2]);
  }
  // the region_color array is the viewer's palette, neighbours differ
  auto colors = viewer::region_colors(viewer::region_adjacency(m->mesh, p->labels, p->num_regions));
  EXPECT_EQ(pd->GetCellData()->GetArray("region_color")->GetComponent(0, 0), colors[p->labels[0]][0]);
}

TEST(Vtp, FaceFieldGeneratorsConstraints) {
  auto m = fixtures::grid_mesh(4);
  auto field = std::make_shared<FaceField>();
  for (int f = 0; f < 32; ++f) field->values.push_back(Vec3(f * 0.5, -f, 1.0 / (f + 1)));
  auto pd = round_trip({field, m, nullptr, nullptr, "n"}, "field");
  EXPECT_EQ(pd->GetCellData()->GetArray("field")->GetComponent(9, 2), 1.0 / 10);

  auto g = std::make_shared<Generators>();
  g->seeds = {{3, 0, Vec3(0.25, 0.5, 0)}, {17, 1, Vec3(2.5, 1.5, 0.125)}};
  pd = round_trip({g, nullptr, nullptr, nullptr, "g"}, "generators");
  EXPECT_EQ(pd->GetNumberOfVerts(), 2);
  EXPECT_EQ(pd->GetPoint(1)[2], 0.125);
  EXPECT_EQ(pd->GetPointData()->GetArray("face")->GetTuple1(1), 17);
  EXPECT_EQ(pd->GetPointData()->GetArray("region")->GetTuple1(1), 1);

  auto c = std::make_shared<Constraints>();
  c->edges = {{0, 1, Constraints::Tag::Boundary}, {1, 2, Constraints::Tag::Boundary}, {6, 7, Constraints::Tag::User}};
  c->curves = {{0, 1, 2}};
  pd = round_trip({c, m, nullptr, nullptr, "c"}, "constraints");
  ASSERT_EQ(pd->GetNumberOfLines(), 3);
  EXPECT_EQ(cell_points(pd, 2), (std::vector<vtkIdType>{6, 7}));
  EXPECT_EQ(pd->GetCellData()->GetArray("tag")->GetTuple1(2), 2);
  EXPECT_EQ(pd->GetCellData()->GetArray("curve")->GetTuple1(1), 0);
  EXPECT_EQ(pd->GetCellData()->GetArray("curve")->GetTuple1(2), -1);
}

TEST(Vtp, QuadMeshKeepsShapeNumbersValencesAndCreases) {
  auto q = fixtures::square_and_skewed();
  q->shape_numbers = {1.0, 2.25};
  auto pd = round_trip({q, nullptr, nullptr, nullptr, "q"}, "quads");
  ASSERT_EQ(pd->GetNumberOfPolys(), 2);
  EXPECT_EQ(cell_points(pd, 1), (std::vector<vtkIdType>{4, 5, 6, 7}));
  EXPECT_EQ(pd->GetCellData()->GetArray("shape_number")->GetTuple1(1), 2.25);
  EXPECT_EQ(pd->GetCellData()->GetArray("coarse_face")->GetTuple1(1), 1);
  EXPECT_EQ(pd->GetPointData()->GetArray("valence")->GetTuple1(3), 2);
  EXPECT_EQ(pd->GetFieldData()->GetArray("creases")->GetComponent(0, 1), 1);
  // without stored shape numbers the export computes them: square = 1
  q->shape_numbers.clear();
  pd = round_trip({q, nullptr, nullptr, nullptr, "q"}, "quads2");
  EXPECT_NEAR(pd->GetCellData()->GetArray("shape_number")->GetTuple1(0), 1.0, 1e-12);
  EXPECT_GT(pd->GetCellData()->GetArray("shape_number")->GetTuple1(1), 2.0);
}

TEST(Vtp, MultiresFinestAndChosenLevel) {
  auto s = fixtures::multires(3);
  auto pd = round_trip({s, nullptr, nullptr, nullptr, "s"}, "multires");
  EXPECT_EQ(pd->GetNumberOfPolys(), static_cast<vtkIdType>(s->levels[2].faces.size()));
  EXPECT_EQ(pd->GetFieldData()->GetArray("level")->GetTuple1(0), 2);
  EXPECT_EQ(pd->GetFieldData()->GetArray("num_levels")->GetTuple1(0), 3);
  EXPECT_EQ(pd->GetPointData()->GetArray("detail")->GetComponent(5, 0), s->details[2][5][0]);
  EXPECT_EQ(pd->GetPointData()->GetArray("color")->GetComponent(5, 0), s->finest_colors[5][0]);
  pd = round_trip({s, nullptr, nullptr, nullptr, "s"}, "multires0", VtpOptions{0});
  EXPECT_EQ(pd->GetNumberOfPolys(), 4);
  EXPECT_EQ(pd->GetPointData()->GetArray("detail"), nullptr);
  EXPECT_EQ(pd->GetFieldData()->GetArray("creases")->GetNumberOfTuples(), 1);
}

TEST(Vtp, PolyMeshChainsFollowTheInput) {
  auto grid = fixtures::grid_mesh(4, 0.5);
  auto pm = fixtures::block_polymesh(*grid, 4, 2);
  auto pd = round_trip({pm, grid, nullptr, nullptr, "coarse"}, "polymesh");
  const auto ne = static_cast<vtkIdType>(pm->edges.size());
  ASSERT_EQ(pd->GetNumberOfLines(), ne);
  ASSERT_EQ(pd->GetNumberOfPolys(), static_cast<vtkIdType>(pm->faces.size()));
  auto* input_vertex = pd->GetPointData()->GetArray("input_vertex");
  for (vtkIdType e = 0; e < ne; ++e) {
    auto ids = cell_points(pd, e);
    ASSERT_EQ(ids.size(), pm->edges[e].chain.size());
    for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(input_vertex->GetTuple1(ids[i]), pm->edges[e].chain[i]);
    EXPECT_EQ(pd->GetCellData()->GetArray("kind")->GetTuple1(e), 0);
    EXPECT_EQ(pd->GetCellData()->GetArray("sharp")->GetTuple1(e), pm->edges[e].sharp);
  }
  EXPECT_EQ(pd->GetCellData()->GetArray("kind")->GetTuple1(ne), 1);
  EXPECT_EQ(pd->GetCellData()->GetArray("region")->GetTuple1(ne + 3), pm->face_region[3]);
  // without the input mesh the edges are straight
  pd = round_trip({pm, nullptr, nullptr, nullptr, "coarse"}, "polymesh-straight");
  EXPECT_EQ(cell_points(pd, 0).size(), 2u);
}

TEST(Vtp, RejectsValuesWithoutGeometry) {
  auto p = fixtures::block_partition(4, 2);
  try {
    export_vtp({p, nullptr, nullptr, nullptr, "pn.partition"}, fs::temp_directory_path() / "x.vtp");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'pn.partition' is a Partition, which has no geometry of its own"),
              std::string::npos) << e.what();
  }
  EXPECT_THROW(export_vtp({fixtures::grid_mesh(2), nullptr, nullptr, nullptr, "m"}, "/nonexistent/dir/m.vtp"), IoError);
  EXPECT_THROW(export_vtp({std::make_shared<Image>(), nullptr, nullptr, nullptr, "img"}, fs::temp_directory_path() / "i.vtp"),
               InvalidInput);
}

}  // namespace
}  // namespace patina
