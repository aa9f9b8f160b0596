// io/vtu: write -> read round trips, file format (binary base64, UInt64 headers), malformed input.
#include "io/vtu.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/atomic_file.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

Frame make_frame(size_t n, bool float64, double time = 0.125) {
  Frame f;
  f.index = 42;
  f.time = time;
  f.float64 = float64;
  for (size_t i = 0; i < n; ++i) {
    f.points.push_back(0.001 * i + 1.0 / 3.0);
    f.points.push_back(-0.5 * i);
    f.points.push_back(i % 2 ? 0.0 : 1e-7 * i);
  }
  PointArray id{"id", 1, PointArray::Type::int64, {}, {}};
  PointArray vel{"velocity", 3, PointArray::Type::real, {}, {}};
  PointArray rho{"density", 1, PointArray::Type::real, {}, {}};
  PointArray act{"active", 1, PointArray::Type::uint8, {}, {}};
  PointArray nb{"neighbours", 1, PointArray::Type::int32, {}, {}};
  for (size_t i = 0; i < n; ++i) {
    id.integer.push_back(static_cast<int64_t>(i) * 1'000'000'007LL + (int64_t{1} << 40));  // beyond 2^32
    for (int c = 0; c < 3; ++c) vel.real.push_back(0.1 * c - 0.01 * i + 1.0 / 7.0);
    rho.real.push_back(1000.0 + i * 0.123456789);
    act.integer.push_back(i % 3 ? 1 : 0);
    nb.integer.push_back(static_cast<int64_t>(i * 7) - 20);
  }
  f.arrays = {id, vel, rho, act, nb};
  return f;
}

void expect_same(const Frame& a, const Frame& b) {
  ASSERT_EQ(a.count(), b.count());
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.float64, b.float64);
  for (size_t i = 0; i < a.points.size(); ++i) {
    if (a.float64)
      EXPECT_EQ(a.points[i], b.points[i]);
    else
      EXPECT_EQ(static_cast<float>(a.points[i]), b.points[i]);
  }
  ASSERT_EQ(a.arrays.size(), b.arrays.size());
  for (size_t k = 0; k < a.arrays.size(); ++k) {
    const auto& x = a.arrays[k];
    const auto& y = b.arrays[k];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.components, y.components) << x.name;
    EXPECT_EQ(x.type, y.type) << x.name;
    if (x.type == PointArray::Type::real) {
      ASSERT_EQ(x.real.size(), y.real.size()) << x.name;
      for (size_t i = 0; i < x.real.size(); ++i) {
        if (a.float64)
          EXPECT_EQ(x.real[i], y.real[i]) << x.name;
        else
          EXPECT_EQ(static_cast<float>(x.real[i]), y.real[i]) << x.name;
      }
    } else {
      EXPECT_EQ(x.integer, y.integer) << x.name;
    }
  }
}

struct Case {
  bool float64;
  Compression c;
  size_t n;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << (c.float64 ? "float64" : "float32") << ", compression " << static_cast<int>(c.c) << ", " << c.n << " points";
}

class VtuRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(VtuRoundTrip, EveryArrayTypeSurvives) {
  const auto p = GetParam();
  // one directory per case: ctest -j runs the cases side by side
  const std::string dir = test::temp_dir(std::string("vtu_roundtrip_") +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->value_param());
  const std::string path = dir + "/frame_000042.vtu";
  const Frame f = make_frame(p.n, p.float64);
  write_vtu(path, f, p.c);
  const Frame g = read_vtu(path);
  expect_same(f, g);

  const std::string xml = read_file(path);
  EXPECT_NE(xml.find("format=\"binary\""), std::string::npos);
  EXPECT_NE(xml.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_EQ(xml.find("appended"), std::string::npos);
  EXPECT_EQ(xml.find("AppendedData"), std::string::npos);
  EXPECT_NE(xml.find("Name=\"id\""), std::string::npos);
  EXPECT_NE(xml.find("type=\"Int64\" Name=\"id\""), std::string::npos);
  EXPECT_NE(xml.find("Name=\"TimeValue\""), std::string::npos);
  const char* real = p.float64 ? "Float64" : "Float32";
  EXPECT_NE(xml.find(std::string("type=\"") + real + "\" Name=\"velocity\""), std::string::npos);
  EXPECT_NE(xml.find("type=\"UInt8\" Name=\"active\""), std::string::npos);
  EXPECT_NE(xml.find("type=\"Int32\" Name=\"neighbours\""), std::string::npos);
  switch (p.c) {
    case Compression::zlib: EXPECT_NE(xml.find("vtkZLibDataCompressor"), std::string::npos); break;
    case Compression::lz4: EXPECT_NE(xml.find("vtkLZ4DataCompressor"), std::string::npos); break;
    case Compression::none: EXPECT_EQ(xml.find("compressor="), std::string::npos); break;
  }
  // Written atomically: nothing but the file itself.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
}

INSTANTIATE_TEST_SUITE_P(
    AllTypes, VtuRoundTrip,
    ::testing::Values(Case{false, Compression::zlib, 100}, Case{true, Compression::zlib, 100},
                      Case{false, Compression::lz4, 100}, Case{true, Compression::lz4, 100},
                      Case{false, Compression::none, 100}, Case{true, Compression::none, 100},
                      Case{false, Compression::zlib, 0}, Case{true, Compression::none, 0},
                      Case{false, Compression::lz4, 0}, Case{false, Compression::zlib, 20000}),
    [](const ::testing::TestParamInfo<Case>& i) {
      const char* c = i.param.c == Compression::zlib ? "zlib" : i.param.c == Compression::lz4 ? "lz4" : "none";
      return std::string(i.param.float64 ? "Float64_" : "Float32_") + c + "_" + std::to_string(i.param.n) + "points";
    });

TEST(Vtu, ZeroPointsIsValidVtu) {
  const std::string dir = test::temp_dir("vtu_zero");
  Frame f = make_frame(0, false, 0.0);
  write_vtu(dir + "/empty.vtu", f);
  Frame g = read_vtu(dir + "/empty.vtu");
  EXPECT_EQ(g.count(), 0u);
  ASSERT_EQ(g.arrays.size(), 5u);
  EXPECT_EQ(g.arrays[0].name, "id");
  const std::string xml = read_file(dir + "/empty.vtu");
  EXPECT_NE(xml.find("NumberOfPoints=\"0\""), std::string::npos);
}

TEST(Vtu, OneVertexCellPerPoint) {
  const std::string dir = test::temp_dir("vtu_cells");
  write_vtu(dir + "/f.vtu", make_frame(5, false), Compression::none);
  const std::string xml = read_file(dir + "/f.vtu");
  EXPECT_NE(xml.find("NumberOfPoints=\"5\""), std::string::npos);
  EXPECT_NE(xml.find("NumberOfCells=\"5\""), std::string::npos);
}

TEST(Vtu, TimeFromTimeValue) {
  const std::string dir = test::temp_dir("vtu_time");
  write_vtu(dir + "/a.vtu", make_frame(3, true, 0.1 + 0.2));
  EXPECT_EQ(read_vtu(dir + "/a.vtu").time, 0.1 + 0.2);
  EXPECT_EQ(read_vtu(dir + "/a.vtu").index, 0u);  // not a frame_NNNNNN name
}

TEST(Vtu, ReadsAnotherToolsAsciiVtu) {
  const std::string dir = test::temp_dir("vtu_foreign");
  const std::string path = dir + "/other.vtu";
  std::ofstream(path) << R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
  <UnstructuredGrid>
    <Piece NumberOfPoints="2" NumberOfCells="0">
      <PointData>
        <DataArray type="Float64" Name="p" format="ascii">1.5 2.5</DataArray>
        <DataArray type="Int16" Name="tag" format="ascii">-3 4</DataArray>
        <DataArray type="UInt64" Name="big" format="ascii">9007199254740993 1</DataArray>
      </PointData>
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="ascii">0 1 2 3 4 5</DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii"></DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii"></DataArray>
        <DataArray type="UInt8" Name="types" format="ascii"></DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)";
  const Frame f = read_vtu(path);
  ASSERT_EQ(f.count(), 2u);
  EXPECT_FALSE(f.float64);
  EXPECT_EQ(f.points[4], 4.0);
  EXPECT_EQ(f.time, 0.0);
  ASSERT_EQ(f.arrays.size(), 3u);
  EXPECT_EQ(f.arrays[0].type, PointArray::Type::real);
  EXPECT_EQ(f.arrays[0].real[1], 2.5);
  EXPECT_EQ(f.arrays[1].type, PointArray::Type::int32);
  EXPECT_EQ(f.arrays[1].integer[0], -3);
  EXPECT_EQ(f.arrays[2].type, PointArray::Type::int64);
  EXPECT_EQ(f.arrays[2].integer[0], 9007199254740993LL);  // exact, not through double
}

TEST(Vtu, MalformedInputThrowsWithPath) {
  const std::string dir = test::temp_dir("vtu_bad");
  const std::string missing = dir + "/missing.vtu";
  try {
    read_vtu(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
  const std::string junk = dir + "/junk.vtu";
  std::ofstream(junk) << "this is not xml <<<";
  EXPECT_THROW(read_vtu(junk), std::runtime_error);
  try {
    read_vtu(junk);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(junk), std::string::npos);
  }
  // A real frame cut in half.
  write_vtu(dir + "/whole.vtu", make_frame(2000, false));
  std::string s = read_file(dir + "/whole.vtu");
  const std::string cut = dir + "/cut.vtu";
  std::ofstream(cut, std::ios::binary) << s.substr(0, s.size() / 2);
  EXPECT_THROW(read_vtu(cut), std::runtime_error);
}

TEST(Vtu, InconsistentFrameIsRefused) {
  const std::string dir = test::temp_dir("vtu_inconsistent");
  Frame f = make_frame(4, false);
  f.arrays[1].real.pop_back();
  EXPECT_THROW(write_vtu(dir + "/x.vtu", f), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.vtu"));
}

}  // namespace
}  // namespace vksph::io
