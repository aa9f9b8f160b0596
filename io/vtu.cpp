#include "io/vtu.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkType.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkZLibDataCompressor.h>

#include <filesystem>
#include <regex>
#include <stdexcept>

#include "io/atomic_file.h"

namespace vksph::io {

namespace {

// Collects VTK error (and warning) messages of one algorithm instead of printing them.
struct VtkMessages {
  std::string errors;
  vtkNew<vtkCallbackCommand> cb;
  VtkMessages() {
    cb->SetClientData(this);
    cb->SetCallback([](vtkObject*, unsigned long event, void* client, void* data) {
      auto* self = static_cast<VtkMessages*>(client);
      if (event == vtkCommand::ErrorEvent && data) {
        std::string m = static_cast<const char*>(data);
        while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
        if (!self->errors.empty()) self->errors += "; ";
        self->errors += m;
      }
    });
  }
  void watch(vtkObject* o) {
    o->AddObserver(vtkCommand::ErrorEvent, cb);
    o->AddObserver(vtkCommand::WarningEvent, cb);
  }
};

template <class VtkArray, class T>
vtkSmartPointer<vtkDataArray> make_array(const PointArray& a, size_t count, const std::vector<T>& values) {
  auto arr = vtkSmartPointer<VtkArray>::New();
  arr->SetName(a.name.c_str());
  arr->SetNumberOfComponents(a.components);
  arr->SetNumberOfTuples(static_cast<vtkIdType>(count));
  auto* dst = arr->GetPointer(0);
  for (size_t i = 0; i < values.size(); ++i) dst[i] = static_cast<typename VtkArray::ValueType>(values[i]);
  return arr;
}

vtkSmartPointer<vtkUnstructuredGrid> make_grid(const Frame& f) {
  if (f.points.size() % 3 != 0)
    throw std::invalid_argument("frame " + std::to_string(f.index) + ": points size is not a multiple of 3");
  const size_t n = f.count();

  vtkNew<vtkPoints> pts;
  pts->SetDataType(f.float64 ? VTK_DOUBLE : VTK_FLOAT);
  pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
  if (f.float64) {
    auto* d = static_cast<double*>(pts->GetVoidPointer(0));
    std::copy(f.points.begin(), f.points.end(), d);
  } else {
    auto* d = static_cast<float*>(pts->GetVoidPointer(0));
    for (size_t i = 0; i < f.points.size(); ++i) d[i] = static_cast<float>(f.points[i]);
  }

  // One VTK_VERTEX per point: offsets 0..n, connectivity 0..n-1.
  vtkNew<vtkIdTypeArray> offsets, conn;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  conn->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (size_t i = 0; i <= n; ++i) offsets->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(i));
  for (size_t i = 0; i < n; ++i) conn->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(i));
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, conn);

  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(pts);
  grid->SetCells(VTK_VERTEX, cells);

  for (const auto& a : f.arrays) {
    if (a.components < 1)
      throw std::invalid_argument("array '" + a.name + "': components must be >= 1");
    const size_t want = n * static_cast<size_t>(a.components);
    const size_t have = a.type == PointArray::Type::real ? a.real.size() : a.integer.size();
    if (have != want)
      throw std::invalid_argument("array '" + a.name + "': " + std::to_string(have) + " values, expected " +
                                  std::to_string(want) + " (" + std::to_string(n) + " points x " +
                                  std::to_string(a.components) + ")");
    vtkSmartPointer<vtkDataArray> arr;
    switch (a.type) {
      case PointArray::Type::real:
        arr = f.float64 ? make_array<vtkDoubleArray>(a, n, a.real) : make_array<vtkFloatArray>(a, n, a.real);
        break;
      case PointArray::Type::int64: arr = make_array<vtkTypeInt64Array>(a, n, a.integer); break;
      case PointArray::Type::uint8: arr = make_array<vtkUnsignedCharArray>(a, n, a.integer); break;
      case PointArray::Type::int32: arr = make_array<vtkTypeInt32Array>(a, n, a.integer); break;
    }
    grid->GetPointData()->AddArray(arr);
  }

  vtkNew<vtkDoubleArray> time;
  time->SetName("TimeValue");
  time->SetNumberOfTuples(1);
  time->SetValue(0, f.time);
  grid->GetFieldData()->AddArray(time);
  return grid;
}

template <class Src, class Dst>
void copy_values(const Src* src, std::vector<Dst>& dst) {
  for (size_t i = 0; i < dst.size(); ++i) dst[i] = static_cast<Dst>(src[i]);
}

}  // namespace

std::string vtu_string(const Frame& frame, Compression c) {
  auto grid = make_grid(frame);
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  VtkMessages msgs;
  msgs.watch(w);
  w->SetInputData(grid);
  w->SetDataModeToBinary();  // base64 inline: splashsurf cannot read raw appended data
  w->SetHeaderTypeToUInt64();
  w->SetByteOrderToLittleEndian();
  w->SetWriteToOutputString(1);
  switch (c) {
    case Compression::zlib: {
      vtkNew<vtkZLibDataCompressor> z;
      z->SetCompressionLevel(1);
      w->SetCompressor(z);
      w->SetCompressionLevel(1);  // keep the writer's own level in step with the compressor
      break;
    }
    case Compression::lz4: {
      vtkNew<vtkLZ4DataCompressor> z;
      w->SetCompressor(z);
      break;
    }
    case Compression::none: w->SetCompressor(nullptr); break;
  }
  if (w->Write() != 1 || !msgs.errors.empty())
    throw std::runtime_error("frame " + std::to_string(frame.index) + ": VTU writer failed: " + msgs.errors);
  return w->GetOutputString();
}

void write_vtu(const std::string& path, const Frame& frame, Compression c) {
  std::string s;
  try {
    s = vtu_string(frame, c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  write_file_atomic(path, s);
}

Frame read_vtu(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");

  vtkNew<vtkXMLUnstructuredGridReader> r;
  VtkMessages msgs;
  msgs.watch(r);
  msgs.watch(r->GetExecutive());
  r->SetReaderErrorObserver(msgs.cb);
  r->SetParserErrorObserver(msgs.cb);
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  if (!msgs.errors.empty() || r->GetErrorCode() != 0 || !g)
    throw std::runtime_error(path + ": not a readable VTU file" + (msgs.errors.empty() ? "" : ": " + msgs.errors));

  Frame f;
  std::smatch m;
  const std::string stem = fs::path(path).stem().string();
  static const std::regex index_re("frame_([0-9]+)$");
  if (std::regex_search(stem, m, index_re)) f.index = std::stoull(m[1].str());

  const vtkIdType n = g->GetNumberOfPoints();
  vtkPoints* pts = g->GetPoints();
  if (n > 0 && !pts) throw std::runtime_error(path + ": VTU has no points");
  if (pts) {
    f.float64 = pts->GetDataType() == VTK_DOUBLE;
    f.points.resize(static_cast<size_t>(n) * 3);
    for (vtkIdType i = 0; i < n; ++i) pts->GetPoint(i, &f.points[static_cast<size_t>(i) * 3]);
  }

  vtkPointData* pd = g->GetPointData();
  for (int k = 0; pd && k < pd->GetNumberOfArrays(); ++k) {
    vtkDataArray* a = pd->GetArray(k);
    if (!a) continue;  // string or other non-numeric arrays
    if (a->GetNumberOfTuples() != n)
      throw std::runtime_error(path + ": point array '" + std::string(a->GetName() ? a->GetName() : "") +
                               "' has " + std::to_string(a->GetNumberOfTuples()) + " tuples for " +
                               std::to_string(n) + " points");
    PointArray pa;
    pa.name = a->GetName() ? a->GetName() : ("array" + std::to_string(k));
    pa.components = a->GetNumberOfComponents();
    const int t = a->GetDataType();
    const size_t values = static_cast<size_t>(n) * static_cast<size_t>(pa.components);
    if (t == VTK_FLOAT || t == VTK_DOUBLE) {
      pa.type = PointArray::Type::real;
      pa.real.resize(values);
      switch (t) { vtkTemplateMacro(copy_values(static_cast<const VTK_TT*>(a->GetVoidPointer(0)), pa.real)); }
    } else {
      const int size = a->GetDataTypeSize();
      pa.type = size >= 8 ? PointArray::Type::int64 : size == 1 ? PointArray::Type::uint8 : PointArray::Type::int32;
      pa.integer.resize(values);
      // Typed copy keeps 64-bit integers exact (GetComponent goes through double).
      switch (t) {
        vtkTemplateMacro(copy_values(static_cast<const VTK_TT*>(a->GetVoidPointer(0)), pa.integer));
        default: throw std::runtime_error(path + ": point array '" + pa.name + "' has an unsupported type");
      }
    }
    f.arrays.push_back(std::move(pa));
  }

  if (vtkFieldData* fd = g->GetFieldData()) {
    if (vtkDataArray* tv = fd->GetArray("TimeValue"); tv && tv->GetNumberOfTuples() > 0)
      f.time = tv->GetComponent(0, 0);
  }
  return f;
}

}  // namespace vksph::io
