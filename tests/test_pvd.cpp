// io/pvd: collection order and times, truncate_after (resume), atomic rewrite, parsing.
#include "io/pvd.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/atomic_file.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

size_t files_in(const std::string& dir) {
  return static_cast<size_t>(
      std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()));
}

TEST(Pvd, OrderTimesAndFormat) {
  const std::string dir = test::temp_dir("pvd_order");
  const std::string path = dir + "/particles.pvd";
  PvdSeries s(path);
  EXPECT_TRUE(s.entries().empty());
  EXPECT_FALSE(std::filesystem::exists(path));  // nothing written before the first change
  const double times[] = {0.0, 0.1, 0.2 + 0.1, 1.0 / 3.0};
  for (int i = 0; i < 4; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "particles/frame_%06d.vtu", i);
    s.add(times[i], name);
    EXPECT_EQ(files_in(dir), 1u);  // rewritten atomically: no temporary left behind
  }
  const std::string xml = read_file(path);
  EXPECT_NE(xml.find("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"), std::string::npos);
  EXPECT_NE(xml.find("<DataSet timestep=\"0.30000000000000004\" group=\"\" part=\"0\" "
                     "file=\"particles/frame_000002.vtu\"/>"),
            std::string::npos);

  const auto e = PvdSeries::read_pvd(path);
  ASSERT_EQ(e.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(e[i].time, times[i]);  // %.17g round-trips exactly
    EXPECT_EQ(e[i].part, 0);
  }
  EXPECT_EQ(e[3].file, "particles/frame_000003.vtu");
}

TEST(Pvd, SameFileReplacesEntry) {
  const std::string dir = test::temp_dir("pvd_replace");
  PvdSeries s(dir + "/a.pvd");
  s.add(0.0, "particles/frame_000000.vtu");
  s.add(0.5, "particles/frame_000001.vtu");
  s.add(0.25, "particles/frame_000001.vtu");
  ASSERT_EQ(s.entries().size(), 2u);
  EXPECT_EQ(s.entries()[1].time, 0.25);
}

TEST(Pvd, TruncateAfterAndReopen) {
  const std::string dir = test::temp_dir("pvd_truncate");
  const std::string path = dir + "/particles.pvd";
  {
    PvdSeries s(path);
    for (int i = 0; i < 6; ++i) s.add(0.1 * i, "particles/frame_00000" + std::to_string(i) + ".vtu");
  }
  PvdSeries s(path);  // resume: loads the existing collection
  ASSERT_EQ(s.entries().size(), 6u);
  const auto dropped = s.truncate_after(0.25);
  EXPECT_EQ(dropped.size(), 3u);
  ASSERT_EQ(s.entries().size(), 3u);
  EXPECT_EQ(PvdSeries::read_pvd(path).size(), 3u);
  EXPECT_EQ(PvdSeries::read_pvd(path).back().file, "particles/frame_000002.vtu");
  s.add(0.3, "particles/frame_000003.vtu");
  EXPECT_EQ(PvdSeries::read_pvd(path).size(), 4u);
  EXPECT_EQ(files_in(dir), 1u);
}

TEST(Pvd, ReadsParaViewStyleFile) {
  const std::string dir = test::temp_dir("pvd_paraview");
  const std::string path = dir + "/pv.pvd";
  std::ofstream(path) << "<?xml version=\"1.0\"?>\n"
                         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
                         "header_type=\"UInt64\">\n"
                         "  <!-- written by something else -->\n"
                         "  <Collection>\n"
                         "    <DataSet timestep=\"1e-3\" part=\"0\" file=\"a&amp;b/x.vtu\" />\n"
                         "    <DataSet timestep=\"2\" part=\"1\" group=\"g\" file=\"y.vtu\"></DataSet>\n"
                         "    <DataSet file=\"z.vtu\"/>\n"
                         "  </Collection>\n"
                         "</VTKFile>\n";
  const auto e = PvdSeries::read_pvd(path);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].time, 1e-3);
  EXPECT_EQ(e[0].file, "a&b/x.vtu");
  EXPECT_EQ(e[1].part, 1);
  EXPECT_EQ(e[1].group, "g");
  EXPECT_EQ(e[2].time, 0.0);
}

TEST(Pvd, MalformedThrowsWithPath) {
  const std::string dir = test::temp_dir("pvd_bad");
  auto expect_throw = [](const std::string& path) {
    try {
      PvdSeries::read_pvd(path);
      ADD_FAILURE() << "no exception for " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_throw(dir + "/missing.pvd");
  std::ofstream(dir + "/junk.pvd") << "<VTKFile type=\"Collection\"><Collection><DataSet";
  expect_throw(dir + "/junk.pvd");
  std::ofstream(dir + "/grid.pvd") << "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>";
  expect_throw(dir + "/grid.pvd");
  std::ofstream(dir + "/nofile.pvd") << "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1\"/>"
                                        "</Collection></VTKFile>";
  expect_throw(dir + "/nofile.pvd");
  std::ofstream(dir + "/badtime.pvd") << "<VTKFile type=\"Collection\"><Collection>"
                                         "<DataSet timestep=\"soon\" file=\"a.vtu\"/></Collection></VTKFile>";
  expect_throw(dir + "/badtime.pvd");
  EXPECT_THROW(PvdSeries(dir + "/junk.pvd"), std::runtime_error);
}

}  // namespace
}  // namespace vksph::io
