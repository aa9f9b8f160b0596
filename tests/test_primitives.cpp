// engine/gpu/primitives: GPU exclusive prefix sum and max-reduction against the CPU.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "engine/gpu/primitives.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

class Primitives : public GpuTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(Primitives, ExclusiveScanMatchesCpu) {
  uint32_t n = GetParam();
  std::mt19937 rng(n);
  std::vector<uint32_t> in(n);
  for (auto& v : in) v = rng() % 17;
  gpu::Buffer data(ctx(), uint64_t(n) * 4, "scan_data");
  data.write<uint32_t>(in);
  gpu::ExclusiveScan scan(ctx(), data, n);
  gpu::Stream s(ctx());
  s.begin();
  scan.record(s, n);
  s.submit_and_wait();
  auto out = data.read<uint32_t>(n);
  uint32_t sum = 0;
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(out[i], sum) << "at " << i << " of " << n;
    sum += in[i];
  }
  auto total = scan.blocks().read<uint32_t>(1, uint64_t(scan.block_count(n)) * 4);
  EXPECT_EQ(total[0], sum);
}

TEST_P(Primitives, MaxReductionMatchesCpu) {
  uint32_t n = GetParam();
  std::mt19937 rng(n + 1);
  std::uniform_real_distribution<float> d(-1e3f, 1e3f);
  std::vector<float> in(n);
  for (auto& v : in) v = d(rng);
  gpu::Buffer data(ctx(), uint64_t(n) * 4, "reduce_data");
  data.write<float>(in);
  gpu::ReduceMax reduce(ctx(), data, n);
  gpu::Stream s(ctx());
  s.begin();
  reduce.record(s, n);
  s.submit_and_wait();
  float got = reduce.result().read<float>(1)[0];
  float want = n ? *std::max_element(in.begin(), in.end()) : -std::numeric_limits<float>::infinity();
  EXPECT_EQ(got, want);
}

// 65535 x 256 + 1 needs more workgroups than one dispatch dimension allows (at 256 wide).
INSTANTIATE_TEST_SUITE_P(Sizes, Primitives,
                         ::testing::Values(0u, 1u, 7u, 1023u, 1024u, 1025u, 65535u * 256u + 1u, (1u << 20) + 3u));
