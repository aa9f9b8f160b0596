// io/checkpoint: round trip, newest two kept, corrupt or truncated newest falls back to the older.
#include "io/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/atomic_file.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

namespace fs = std::filesystem;

Checkpoint make(uint64_t step) {
  Checkpoint c;
  c.scene_hash = "9f86d081884c7d65";
  c.step = step;
  c.time = step * 1e-4 + 1.0 / 3.0;
  c.dt = 1e-4;
  c.frame_index = step / 10;
  c.rng_state = 0x9E3779B97F4A7C15ull ^ step;
  std::vector<uint8_t> pos(1000 + step);
  for (size_t i = 0; i < pos.size(); ++i) pos[i] = static_cast<uint8_t>(i * 31 + step);
  c.blobs["position"] = pos;
  c.blobs["velocity"] = std::vector<uint8_t>(64, 7);
  c.blobs["empty"] = {};
  return c;
}

void expect_same(const Checkpoint& a, const Checkpoint& b) {
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.frame_index, b.frame_index);
  EXPECT_EQ(a.rng_state, b.rng_state);
  EXPECT_EQ(a.blobs, b.blobs);
}

std::vector<std::string> names(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Checkpoint, WriteLoadRoundTrip) {
  const std::string dir = test::temp_dir("ckpt_roundtrip") + "/checkpoint";
  EXPECT_FALSE(load_newest_checkpoint(dir).has_value());  // no directory yet
  const Checkpoint c = make(1234);
  write_checkpoint(dir, c);
  EXPECT_EQ(names(dir), (std::vector<std::string>{"ckpt_000000001234.bin"}));
  auto l = load_newest_checkpoint(dir);
  ASSERT_TRUE(l.has_value());
  expect_same(c, *l);
}

TEST(Checkpoint, KeepsNewestTwo) {
  const std::string dir = test::temp_dir("ckpt_two") + "/checkpoint";
  for (uint64_t s : {10, 20, 30, 40}) write_checkpoint(dir, make(s));
  EXPECT_EQ(names(dir), (std::vector<std::string>{"ckpt_000000000030.bin", "ckpt_000000000040.bin"}));
  EXPECT_EQ(load_newest_checkpoint(dir)->step, 40u);
  // Resumed from 30 and wrote 35: the abandoned 40 goes.
  write_checkpoint(dir, make(35));
  EXPECT_EQ(names(dir), (std::vector<std::string>{"ckpt_000000000030.bin", "ckpt_000000000035.bin"}));
}

TEST(Checkpoint, CorruptNewestFallsBackToOlder) {
  const std::string dir = test::temp_dir("ckpt_corrupt") + "/checkpoint";
  write_checkpoint(dir, make(100));
  write_checkpoint(dir, make(200));
  const std::string newest = dir + "/" + checkpoint_file_name(200);
  std::string b = read_file(newest);
  b[b.size() / 2] ^= 0x40;  // one flipped bit inside a blob
  { std::ofstream(newest, std::ios::binary | std::ios::trunc) << b; }
  auto l = load_newest_checkpoint(dir);
  ASSERT_TRUE(l.has_value());
  EXPECT_EQ(l->step, 100u);
  expect_same(make(100), *l);
  // The next write drops the corrupt file and keeps the valid older one.
  write_checkpoint(dir, make(300));
  EXPECT_EQ(names(dir), (std::vector<std::string>{"ckpt_000000000100.bin", "ckpt_000000000300.bin"}));
}

TEST(Checkpoint, TruncatedFileIsRejected) {
  const std::string dir = test::temp_dir("ckpt_truncated") + "/checkpoint";
  write_checkpoint(dir, make(1));
  write_checkpoint(dir, make(2));
  const std::string newest = dir + "/" + checkpoint_file_name(2);
  const std::string b = read_file(newest);
  for (size_t keep : {size_t{0}, size_t{5}, size_t{40}, b.size() / 2, b.size() - 1}) {
    EXPECT_THROW(parse_checkpoint(b.substr(0, keep), "x"), std::runtime_error) << keep;
  }
  { std::ofstream(newest, std::ios::binary | std::ios::trunc) << b.substr(0, b.size() - 9); }
  EXPECT_EQ(load_newest_checkpoint(dir)->step, 1u);
  // Both broken: nothing to resume from.
  { std::ofstream(dir + "/" + checkpoint_file_name(1), std::ios::binary | std::ios::trunc) << "VKSPHCKP"; }
  EXPECT_FALSE(load_newest_checkpoint(dir).has_value());
}

TEST(Checkpoint, FormatHeader) {
  const std::string b = serialize_checkpoint(make(7));
  EXPECT_EQ(b.substr(0, 8), "VKSPHCKP");
  EXPECT_EQ(static_cast<uint8_t>(b[8]), kCheckpointVersion);
  std::string bad = b;
  bad[8] = 9;  // another version, CRC fixed up below is not possible without zlib here: CRC fails first
  EXPECT_THROW(parse_checkpoint(bad, "x"), std::runtime_error);
  EXPECT_THROW(parse_checkpoint("garbage", "file.bin"), std::runtime_error);
  try {
    parse_checkpoint("garbage", "file.bin");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file.bin"), std::string::npos);
  }
}

}  // namespace
}  // namespace vksph::io
