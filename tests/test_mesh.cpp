// io/mesh: the VTP, PLY, OBJ and STL writers, read back with VTK where VTK reads the format;
// engine/surface/mesh: the topology report on known meshes.
#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cstring>
#include <filesystem>

#include "engine/surface/mesh.h"
#include "io/atomic_file.h"
#include "io/mesh.h"
#include "tests/support/gpu_test.h"

using namespace vksph;

namespace {

// A closed tetrahedron, counter-clockwise seen from outside.
surface::Mesh tetrahedron() {
  surface::Mesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  surface::recompute_normals(m);
  m.velocity = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  return m;
}

}  // namespace

TEST(MeshReport, TetrahedronIsClosedWithEulerTwo) {
  auto r = surface::analyse(tetrahedron());
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_NEAR(r.volume, 1.0 / 6.0, 1e-12);
}

TEST(MeshReport, OpenFlippedAndNonManifoldMeshesAreFound) {
  auto m = tetrahedron();
  m.triangles.resize(9);  // one face removed
  auto r = surface::analyse(m);
  EXPECT_EQ(r.boundary_edges, 3u);
  EXPECT_FALSE(r.closed());
  m = tetrahedron();
  std::swap(m.triangles[0], m.triangles[1]);  // one face flipped
  EXPECT_EQ(surface::analyse(m).misoriented_edges, 3u);
  m = tetrahedron();
  m.triangles.insert(m.triangles.end(), {0, 1, 2});
  EXPECT_GT(surface::analyse(m).nonmanifold_edges, 0u);
}

TEST(MeshFiles, VtpReadsBackInVtkWithNormalsVelocityAndTime) {
  auto dir = test::temp_dir("mesh_vtp");
  auto m = tetrahedron();
  io::write_mesh(dir + "/t.vtp", m, io::MeshFormat::vtp, 0.25);
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName((dir + "/t.vtp").c_str());
  r->Update();
  vtkPolyData* p = r->GetOutput();
  ASSERT_EQ(p->GetNumberOfPoints(), 4);
  ASSERT_EQ(p->GetNumberOfPolys(), 4);
  ASSERT_NE(p->GetPointData()->GetNormals(), nullptr);
  ASSERT_NE(p->GetPointData()->GetArray("velocity"), nullptr);
  EXPECT_EQ(p->GetPointData()->GetArray("velocity")->GetComponent(3, 2), 12.0);
  EXPECT_EQ(p->GetFieldData()->GetArray("TimeValue")->GetComponent(0, 0), 0.25);
  double x[3];
  p->GetPoint(3, x);
  EXPECT_EQ(x[2], 1.0);
  // the second triangle's vertices
  vtkNew<vtkIdList> ids;
  p->GetCellPoints(1, ids);
  EXPECT_EQ(ids->GetId(0), 0);
  EXPECT_EQ(ids->GetId(1), 1);
  EXPECT_EQ(ids->GetId(2), 3);
}

TEST(MeshFiles, PlyObjStlHaveTheirLayouts) {
  auto m = tetrahedron();
  std::string ply = io::mesh_string(m, io::MeshFormat::ply);
  ASSERT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  size_t header = ply.find("end_header\n") + 11;
  EXPECT_EQ(ply.size() - header, 4 * 9 * 4 + 4 * (1 + 12)) << "xyz, normals, velocity; uchar count + 3 uint";
  std::string obj = io::mesh_string(m, io::MeshFormat::obj);
  EXPECT_NE(obj.find("\nf 1//1 3//3 2//2\n"), std::string::npos);
  EXPECT_EQ(std::count(obj.begin(), obj.end(), '\n'), 1 + 4 + 4 + 4);
  std::string stl = io::mesh_string(m, io::MeshFormat::stl);
  ASSERT_EQ(stl.size(), 84u + 50u * 4);
  uint32_t n;
  std::memcpy(&n, stl.data() + 80, 4);
  EXPECT_EQ(n, 4u);
  float normal[3];
  std::memcpy(normal, stl.data() + 84, 12);  // first face (0, 2, 1): normal -z
  EXPECT_FLOAT_EQ(normal[2], -1.f);
  EXPECT_THROW(io::mesh_format("mesh.off"), std::invalid_argument);
  EXPECT_EQ(io::mesh_format("a/b.PLY"), io::MeshFormat::ply);
}

TEST(MeshFiles, EmptyMeshWritesValidFiles) {
  surface::Mesh m;
  auto dir = test::temp_dir("mesh_empty");
  for (auto f : {io::MeshFormat::vtp, io::MeshFormat::ply, io::MeshFormat::obj, io::MeshFormat::stl})
    EXPECT_NO_THROW(io::write_mesh(dir + "/e." + io::mesh_extension(f), m, f));
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName((dir + "/e.vtp").c_str());
  r->Update();
  EXPECT_EQ(r->GetOutput()->GetNumberOfPoints(), 0);
}
