// io/frame_writer: frames in order under back-pressure, PVD after each frame, error propagation.
#include "io/frame_writer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "io/pvd.h"
#include "io/vtu.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

namespace fs = std::filesystem;

Frame small_frame(uint64_t index, double time, size_t n = 10) {
  Frame f;
  f.index = index;
  f.time = time;
  PointArray id{"id", 1, PointArray::Type::int64, {}, {}};
  PointArray rho{"density", 1, PointArray::Type::real, {}, {}};
  for (size_t i = 0; i < n; ++i) {
    f.points.insert(f.points.end(), {double(i), double(index), 0.0});
    id.integer.push_back(static_cast<int64_t>(i));
    rho.real.push_back(1000.0 + index);
  }
  f.arrays = {id, rho};
  return f;
}

TEST(FrameWriter, WritesFramesInOrderUnderBackPressure) {
  const std::string dir = test::temp_dir("fw_order");
  std::mutex m;
  std::vector<uint64_t> seen;
  std::vector<size_t> pvd_sizes;
  {
    FrameWriter w(dir, Compression::zlib, 1, [&](const Frame& f) {
      // Slow consumer; the PVD already lists this frame when after_write runs.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::lock_guard lk(m);
      seen.push_back(f.index);
      pvd_sizes.push_back(PvdSeries::read_pvd(dir + "/particles.pvd").size());
      EXPECT_TRUE(fs::exists(dir + "/" + frame_file_name(f.index)));
    });
    for (uint64_t k = 0; k < 8; ++k) {
      Frame f = small_frame(k, 0.01 * k);
      w.push(std::move(f));
      // capacity 1: push(k) waits until frames 0..k-1 are written (nothing dropped, nothing piled up)
      EXPECT_GE(w.frames_written(), k) << "push did not block";
    }
    w.flush();
    EXPECT_EQ(w.frames_written(), 8u);
  }
  ASSERT_EQ(seen.size(), 8u);
  for (uint64_t k = 0; k < 8; ++k) {
    EXPECT_EQ(seen[k], k);
    EXPECT_EQ(pvd_sizes[k], k + 1);
  }
  const auto e = PvdSeries::read_pvd(dir + "/particles.pvd");
  ASSERT_EQ(e.size(), 8u);
  for (uint64_t k = 0; k < 8; ++k) {
    EXPECT_EQ(e[k].file, frame_file_name(k));
    EXPECT_EQ(e[k].time, 0.01 * k);
    const Frame g = read_vtu(dir + "/" + e[k].file);
    EXPECT_EQ(g.index, k);
    EXPECT_EQ(g.time, 0.01 * k);
    EXPECT_EQ(g.arrays[1].real[0], 1000.0 + k);
  }
  EXPECT_EQ(frame_file_name(42), "particles/frame_000042.vtu");
}

TEST(FrameWriter, DestructorFlushes) {
  const std::string dir = test::temp_dir("fw_dtor");
  {
    FrameWriter w(dir, Compression::none, 4);
    for (uint64_t k = 0; k < 5; ++k) w.push(small_frame(k, k * 0.5));
  }
  EXPECT_EQ(PvdSeries::read_pvd(dir + "/particles.pvd").size(), 5u);
  for (uint64_t k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(dir + "/" + frame_file_name(k)));
}

TEST(FrameWriter, ErrorInWriterThreadIsRethrown) {
  const std::string dir = test::temp_dir("fw_error");
  FrameWriter w(dir, Compression::zlib, 2);
  w.push(small_frame(0, 0.0));
  w.flush();
  // Make the frames directory unusable: a plain file where it was.
  fs::remove_all(dir + "/particles");
  { std::ofstream(dir + "/particles") << "x"; }
  w.push(small_frame(1, 0.1));
  EXPECT_THROW(
      {
        for (int i = 0; i < 3; ++i) w.push(small_frame(2 + i, 0.2 + i));
        w.flush();
      },
      std::runtime_error);
  EXPECT_THROW(w.flush(), std::runtime_error);  // stays failed
  EXPECT_EQ(w.frames_written(), 1u);
}

TEST(FrameWriter, AfterWriteErrorIsRethrown) {
  const std::string dir = test::temp_dir("fw_after_error");
  FrameWriter w(dir, Compression::zlib, 1, [](const Frame& f) {
    if (f.index == 1) throw std::runtime_error("log.csv: disk full");
  });
  w.push(small_frame(0, 0.0));
  w.push(small_frame(1, 0.1));
  try {
    w.flush();
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "log.csv: disk full");
  }
}

TEST(FrameWriter, UnwritableRunDirFailsAtConstruction) {
  const std::string dir = test::temp_dir("fw_unwritable");
  { std::ofstream(dir + "/file") << "x"; }
  EXPECT_THROW(FrameWriter(dir + "/file/run", Compression::zlib), std::runtime_error);
}

TEST(FrameWriter, BoundaryAndTruncate) {
  const std::string dir = test::temp_dir("fw_boundary");
  {
    FrameWriter w(dir, Compression::zlib);
    w.write_boundary(small_frame(0, 0.0, 7));
    for (uint64_t k = 0; k < 4; ++k) w.push(small_frame(k, 0.1 * k));
  }
  EXPECT_EQ(read_vtu(dir + "/boundary.vtu").count(), 7u);
  {
    FrameWriter w(dir, Compression::zlib);  // resume
    w.truncate_after(0.15);
    EXPECT_FALSE(fs::exists(dir + "/" + frame_file_name(2)));
    EXPECT_FALSE(fs::exists(dir + "/" + frame_file_name(3)));
    EXPECT_TRUE(fs::exists(dir + "/" + frame_file_name(1)));
    w.push(small_frame(2, 0.2));
  }
  const auto e = PvdSeries::read_pvd(dir + "/particles.pvd");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[2].time, 0.2);
}

}  // namespace
}  // namespace vksph::io
