#include "io/mesh.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkZLibDataCompressor.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "io/atomic_file.h"

namespace vksph::io {
namespace {

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

vtkSmartPointer<vtkFloatArray> float_array(const char* name, const std::vector<float>& v) {
  auto a = vtkSmartPointer<vtkFloatArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(vtkIdType(v.size() / 3));
  if (!v.empty()) std::memcpy(a->GetPointer(0), v.data(), v.size() * sizeof(float));
  return a;
}

std::string vtp(const surface::Mesh& m, double time) {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPoints> pts;
  pts->SetData(float_array("Points", m.points));
  poly->SetPoints(pts);
  vtkNew<vtkTypeInt64Array> offsets, conn;
  offsets->SetNumberOfTuples(vtkIdType(m.triangle_count() + 1));
  conn->SetNumberOfTuples(vtkIdType(m.triangles.size()));
  for (size_t t = 0; t <= m.triangle_count(); ++t) offsets->SetValue(vtkIdType(t), vtkTypeInt64(3 * t));
  for (size_t i = 0; i < m.triangles.size(); ++i) conn->SetValue(vtkIdType(i), m.triangles[i]);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, conn);
  poly->SetPolys(polys);
  if (!m.normals.empty()) poly->GetPointData()->SetNormals(float_array("Normals", m.normals));
  if (!m.velocity.empty()) poly->GetPointData()->AddArray(float_array("velocity", m.velocity));
  vtkNew<vtkDoubleArray> tv;
  tv->SetName("TimeValue");
  tv->InsertNextValue(time);
  poly->GetFieldData()->AddArray(tv);
  vtkNew<vtkXMLPolyDataWriter> w;
  w->SetInputData(poly);
  w->SetDataModeToBinary();
  w->SetHeaderTypeToUInt64();
  w->SetByteOrderToLittleEndian();
  w->SetWriteToOutputString(1);
  vtkNew<vtkZLibDataCompressor> z;
  z->SetCompressionLevel(1);
  w->SetCompressor(z);
  w->SetCompressionLevel(1);
  if (w->Write() != 1) throw std::runtime_error("VTP writer failed");
  return w->GetOutputString();
}

std::string ply(const surface::Mesh& m) {
  const bool vel = !m.velocity.empty(), nrm = !m.normals.empty();
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment vksph surface\nelement vertex " +
                  std::to_string(m.vertex_count()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (nrm) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (vel) s += "property float vx\nproperty float vy\nproperty float vz\n";
  s += "element face " + std::to_string(m.triangle_count()) + "\nproperty list uchar uint vertex_indices\nend_header\n";
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    for (int a = 0; a < 3; ++a) put(s, m.points[3 * v + a]);
    if (nrm) for (int a = 0; a < 3; ++a) put(s, m.normals[3 * v + a]);
    if (vel) for (int a = 0; a < 3; ++a) put(s, m.velocity[3 * v + a]);
  }
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    put(s, uint8_t(3));
    for (int k = 0; k < 3; ++k) put(s, m.triangles[3 * t + k]);
  }
  return s;
}

std::string obj(const surface::Mesh& m) {
  std::string s = "# vksph surface\n";
  char buf[128];
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", m.points[3 * v], m.points[3 * v + 1], m.points[3 * v + 2]);
    s += buf;
  }
  const bool nrm = !m.normals.empty();
  for (size_t v = 0; nrm && v < m.vertex_count(); ++v) {
    std::snprintf(buf, sizeof buf, "vn %.7g %.7g %.7g\n", m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]);
    s += buf;
  }
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    unsigned a = m.triangles[3 * t] + 1, b = m.triangles[3 * t + 1] + 1, c = m.triangles[3 * t + 2] + 1;
    if (nrm) std::snprintf(buf, sizeof buf, "f %u//%u %u//%u %u//%u\n", a, a, b, b, c, c);
    else std::snprintf(buf, sizeof buf, "f %u %u %u\n", a, b, c);
    s += buf;
  }
  return s;
}

std::string stl(const surface::Mesh& m) {
  std::string s(80, '\0');
  std::memcpy(s.data(), "vksph surface (binary STL)", 26);
  put(s, uint32_t(m.triangle_count()));
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const float* p[3];
    for (int k = 0; k < 3; ++k) p[k] = &m.points[3 * size_t(m.triangles[3 * t + k])];
    float e1[3], e2[3];
    for (int a = 0; a < 3; ++a) { e1[a] = p[1][a] - p[0][a]; e2[a] = p[2][a] - p[0][a]; }
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (float& c : n) put(s, len > 0 ? c / len : 0.f);
    for (int k = 0; k < 3; ++k) for (int a = 0; a < 3; ++a) put(s, p[k][a]);
    put(s, uint16_t(0));
  }
  return s;
}

}  // namespace

MeshFormat mesh_format(const std::string& name_or_path) {
  std::string e = name_or_path;
  if (auto dot = e.rfind('.'); dot != std::string::npos) e = e.substr(dot + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (e == "vtp") return MeshFormat::vtp;
  if (e == "ply") return MeshFormat::ply;
  if (e == "obj") return MeshFormat::obj;
  if (e == "stl") return MeshFormat::stl;
  throw std::invalid_argument("unknown mesh format '" + name_or_path + "' (vtp, ply, obj or stl)");
}

const char* mesh_extension(MeshFormat f) {
  switch (f) {
    case MeshFormat::vtp: return "vtp";
    case MeshFormat::ply: return "ply";
    case MeshFormat::obj: return "obj";
    case MeshFormat::stl: return "stl";
  }
  return "vtp";
}

std::string mesh_string(const surface::Mesh& m, MeshFormat f, double time) {
  switch (f) {
    case MeshFormat::vtp: return vtp(m, time);
    case MeshFormat::ply: return ply(m);
    case MeshFormat::obj: return obj(m);
    case MeshFormat::stl: return stl(m);
  }
  return {};
}

void write_mesh(const std::string& path, const surface::Mesh& m, MeshFormat f, double time) {
  std::string s;
  try {
    s = mesh_string(m, f, time);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  write_file_atomic(path, s);
}

}  // namespace vksph::io
