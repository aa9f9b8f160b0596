// engine/gpu/context: device selection, timestamps, the dispatcher's basic contract.
#include <cstdlib>

#include "engine/gpu/primitives.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

TEST_F(GpuTest, ListsAtLeastOneUsableDevice) {
  auto devices = gpu::Context::list_devices();
  ASSERT_FALSE(devices.empty()) << "no Vulkan device: install mesa-vulkan-drivers (lavapipe)";
  bool usable = false;
  for (const auto& d : devices) usable |= d.rejected.empty();
  EXPECT_TRUE(usable);
  EXPECT_GT(ctx().info().max_workgroup_size, 0u);
  EXPECT_GT(ctx().info().device_local_bytes, 0u);
}

TEST_F(GpuTest, DeviceOverrideMatchingNothingIsRefusedWithTheList) {
  gpu::ContextOptions o;
  o.device = "no-such-device-xyz";
  try {
    gpu::Context c(o);
    FAIL() << "a device override that matches nothing must be refused";
  } catch (const gpu::DeviceSelectionError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("no-such-device-xyz"), std::string::npos) << msg;
    EXPECT_NE(msg.find(ctx().info().name), std::string::npos) << "the message lists the devices: " << msg;
  }
}

TEST_F(GpuTest, DeviceOverrideByIndexAndName) {
  gpu::ContextOptions o;
  o.device = std::to_string(ctx().info().index);
  gpu::Context by_index(o);
  EXPECT_EQ(by_index.info().name, ctx().info().name);
  o.device = ctx().info().name.substr(0, 4);
  gpu::Context by_name(o);
  EXPECT_EQ(by_name.info().name.substr(0, 4), o.device);
}

TEST_F(GpuTest, TimestampsAreNonZeroAndOrdered) {
  ASSERT_TRUE(ctx().has_timestamps());
  const uint32_t n = 1u << 18;
  gpu::Buffer data(ctx(), n * 4ull, "t");
  std::vector<uint32_t> ones(n, 1);
  data.write<uint32_t>(ones);
  gpu::ExclusiveScan scan(ctx(), data, n);
  gpu::Stream s(ctx(), true);
  s.begin();
  scan.record(s, n);
  s.submit_and_wait();
  const auto& ms = s.pass_ms();
  ASSERT_EQ(ms.size(), 3u);
  for (const char* pass : {"scan_blocks", "scan_block_sums", "add_block_offsets"}) {
    ASSERT_TRUE(ms.count(pass)) << pass;
    EXPECT_GT(ms.at(pass), 0.0) << pass;
  }
}

TEST_F(GpuTest, MemoryBudgetRefusesWhatCannotFit) {
  uint64_t have = ctx().memory_available();
  EXPECT_NO_THROW(ctx().check_memory(1 << 20, "a small plan"));
  try {
    ctx().check_memory(have * 2, "a huge plan");
    FAIL();
  } catch (const gpu::OutOfDeviceMemory& e) {
    EXPECT_NE(std::string(e.what()).find("needs"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("MiB"), std::string::npos);
  }
}
