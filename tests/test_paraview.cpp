// ParaView itself reads what io writes: pvbatch lists the PVD's times, point counts and arrays
// (tests/paraview_check.py) and renders a frame to PNG (tools/paraview/render_frame.py).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/frame_writer.h"
#include "io/run_dir.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

namespace fs = std::filesystem;

struct Cmd {
  int status = -1;
  std::string output;
};

Cmd shell(const std::string& cmd) {
  Cmd r;
  FILE* f = popen((cmd + " 2>&1").c_str(), "r");
  if (!f) return r;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), f)) > 0) r.output.append(buf.data(), got);
  const int st = pclose(f);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

bool on_path(const std::string& program) { return shell("command -v " + program + " >/dev/null").status == 0; }

std::string pv_python_path() {
  return VKSPH_BUILD_DIR "/python3-paraview/usr/lib/python3/dist-packages";
}

// A block of n^3 particles falling, three frames.
Frame block_frame(uint64_t index, double t, int n) {
  Frame f;
  f.index = index;
  f.time = t;
  PointArray id{"id", 1, PointArray::Type::int64, {}, {}};
  PointArray vel{"velocity", 3, PointArray::Type::real, {}, {}};
  PointArray rho{"density", 1, PointArray::Type::real, {}, {}};
  PointArray p{"pressure", 1, PointArray::Type::real, {}, {}};
  PointArray act{"active", 1, PointArray::Type::uint8, {}, {}};
  const double dx = 0.01;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double y = (j + 0.5) * dx - 0.5 * 9.81 * t * t * (1.0 + 0.1 * i);
        f.points.insert(f.points.end(), {(i + 0.5) * dx, y, (k + 0.5) * dx});
        id.integer.push_back(static_cast<int64_t>(id.integer.size()));
        vel.real.insert(vel.real.end(), {0.1 * k, -9.81 * t * (1.0 + 0.1 * i), 0.0});
        rho.real.push_back(1000.0);
        p.real.push_back(9.81 * 1000.0 * (n - j) * dx);
        act.integer.push_back(1);
      }
  f.arrays = {id, vel, rho, p, act};
  return f;
}

TEST(ParaView, ReadsAndRendersARun) {
  if (!on_path("pvbatch")) GTEST_SKIP() << "pvbatch is not installed (apt-get install paraview; tools/setup.sh test does)";
  if (!fs::is_directory(pv_python_path()))
    GTEST_SKIP() << "ParaView's Python modules are not unpacked at " << pv_python_path()
                 << " (tools/setup.sh deps does it)";

  const std::string dir = test::temp_dir("paraview_run");
  prepare_run_dir(dir);
  write_run_json(dir, {{"status", "completed"}});
  const int n = 6;
  {
    FrameWriter w(dir, Compression::zlib, 2);
    for (uint64_t k = 0; k < 3; ++k) w.push(block_frame(k, 0.05 * k, n));
    w.flush();
  }

  const std::string env = "PYTHONPATH='" + pv_python_path() + "' ";
  const Cmd check = shell(env + "timeout 300 pvbatch '" + test::source_path("tests/paraview_check.py") + "' '" +
                          dir + "/particles.pvd'");
  ASSERT_EQ(check.status, 0) << check.output;
  nlohmann::json j;
  {
    std::istringstream lines(check.output);
    std::string line;
    while (std::getline(lines, line))
      if (!line.empty() && line[0] == '{') j = nlohmann::json::parse(line);
  }
  ASSERT_FALSE(j.is_null()) << "no JSON line in:\n" << check.output;
  ASSERT_EQ(j["times"].size(), 3u) << j.dump();
  EXPECT_DOUBLE_EQ(j["times"][0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["times"][1].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["times"][2].get<double>(), 0.1);
  EXPECT_EQ(j["first_points"].get<int>(), n * n * n);
  EXPECT_EQ(j["last_points"].get<int>(), n * n * n);
  // ParaView lists arrays by name, not in file order.
  auto arrays = j["arrays"].get<std::vector<std::string>>();
  std::sort(arrays.begin(), arrays.end());
  EXPECT_EQ(arrays, (std::vector<std::string>{"active", "density", "id", "pressure", "velocity"})) << j.dump();

  if (!on_path("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed: the render check needs it (apt-get install xvfb xauth)";
  const std::string png = dir + "/frame1.png";
  Cmd render;
  // The first X server start after installing can fail once: retry.
  for (int attempt = 0; attempt < 2; ++attempt) {
    fs::remove(png);
    render = shell(env + "timeout 300 xvfb-run -a pvbatch '" + test::source_path("tools/paraview/render_frame.py") +
                   "' '" + dir + "' '" + png + "' 1 --size 640x360");
    if (render.status == 0 && fs::exists(png) && fs::file_size(png) > 1024) break;
  }
  ASSERT_EQ(render.status, 0) << render.output;
  ASSERT_TRUE(fs::exists(png)) << render.output;
  EXPECT_GT(fs::file_size(png), 1024u) << render.output;
}

}  // namespace
}  // namespace vksph::io
