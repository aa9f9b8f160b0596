// shaders/shared/contract.h: the C++ structs have the offsets the GLSL compiler gives the same
// structs under std430, read back from the embedded SPIR-V (OpMemberDecorate Offset).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/gpu/context.h"
#include "engine/gpu/pipeline.h"
#include "engine/gpu/stream.h"
#include "tests/support/gpu_test.h"

using namespace vksph::gpu;

namespace {

// Member offsets (OpMemberDecorate Offset) of the struct types in a SPIR-V module that have
// `members` members (the optimiser strips names, so structs are told apart by their size).
std::vector<std::vector<uint32_t>> spirv_structs(std::span<const uint32_t> code, size_t members) {
  std::map<uint32_t, std::map<uint32_t, uint32_t>> offsets;
  for (size_t i = 5; i < code.size();) {
    uint32_t words = code[i] >> 16, op = code[i] & 0xffff;
    if (words == 0) break;
    if (op == 72 && code[i + 3] == 35) offsets[code[i + 1]][code[i + 2]] = code[i + 4];
    i += words;
  }
  std::vector<std::vector<uint32_t>> out;
  for (const auto& [id, m] : offsets)
    if (m.size() == members) {
      std::vector<uint32_t> v;
      for (const auto& [k, off] : m) v.push_back(off);
      out.push_back(v);
    }
  return out;
}

std::vector<uint32_t> spirv_member_offsets(std::span<const uint32_t> code, size_t members) {
  auto all = spirv_structs(code, members);
  EXPECT_EQ(all.size(), 1u) << "one struct with " << members << " members";
  return all.empty() ? std::vector<uint32_t>{} : all[0];
}

template <class P>
std::vector<uint32_t> params_offsets() {
  return {offsetof(P, domain_min), offsetof(P, domain_max), offsetof(P, grid_min), offsetof(P, cell_size),
          offsetof(P, gravity), offsetof(P, support), offsetof(P, kernel_norm), offsetof(P, kernel_grad_norm),
          offsetof(P, kernel_lap_norm), offsetof(P, mass), offsetof(P, rest_density), offsetof(P, eos_stiffness),
          offsetof(P, speed_of_sound), offsetof(P, viscosity), offsetof(P, artificial_alpha),
          offsetof(P, restitution), offsetof(P, boundary_volume), offsetof(P, wall_thickness),
          offsetof(P, surface_tension), offsetof(P, pcisph_delta), offsetof(P, pcisph_eta),
          offsetof(P, dfsph_density_eta), offsetof(P, dfsph_divergence_eta), offsetof(P, dfsph_alpha_max), offsetof(P, shift_coefficient),
          offsetof(P, shift_max), offsetof(P, shift_surface_threshold), offsetof(P, shift_spacing), offsetof(P, density_diffusion), offsetof(P, transport_background_pressure), offsetof(P, grid_dim_x), offsetof(P, grid_dim_y), offsetof(P, grid_dim_z),
          offsetof(P, cell_count), offsetof(P, fluid_count), offsetof(P, boundary_count),
          offsetof(P, pcisph_min_iterations), offsetof(P, pcisph_max_iterations), offsetof(P, pcisph_error_mean),
          offsetof(P, dfsph_min_iterations), offsetof(P, dfsph_max_iterations), offsetof(P, density_diffusion_mode),
          offsetof(P, neighbour_capacity)};
}

}  // namespace

TEST(Contract, SimParamsMatchStd430InBothPrecisions) {
  auto want32 = params_offsets<SimParamsF>(), want64 = params_offsets<SimParamsD>();
  EXPECT_EQ(spirv_member_offsets(shader_spirv("compute_density", false), want32.size()), want32);
  EXPECT_EQ(spirv_member_offsets(shader_spirv("compute_density", true), want64.size()), want64);
}

TEST(Contract, StatsMatchStd430) {
  auto stats = spirv_member_offsets(shader_spirv("finish_stats", false), 14);
  std::vector<uint32_t> want = {offsetof(Stats, max_speed2_bits), offsetof(Stats, max_accel2_bits),
                                offsetof(Stats, max_compression_bits), offsetof(Stats, max_compression_id),
                                offsetof(Stats, sum_compression), offsetof(Stats, kinetic_energy),
                                offsetof(Stats, potential_energy), offsetof(Stats, active_count),
                                offsetof(Stats, lost_count), offsetof(Stats, bad_pass), offsetof(Stats, bad_id),
                                offsetof(Stats, outside_low), offsetof(Stats, outside_high), offsetof(Stats, outflow_count)};
  EXPECT_EQ(stats, want);
  for (const auto& partial : spirv_structs(shader_spirv("finish_stats", false), 8))
    EXPECT_EQ(partial.back(), offsetof(StatsPartial, active_count));
}

namespace {

// The push-constant struct of a SPIR-V module, read independently of engine/gpu/pipeline.cpp: the
// PushConstant variable's pointee is the block `PushBlock { Family pc; }`; the family's member
// offsets (OpMemberDecorate Offset) and its size (the end of its last 4-byte scalar member).
struct PushLayout {
  std::vector<uint32_t> offsets;
  uint32_t bytes = 0;
  bool found = false;
};

PushLayout spirv_push_layout(std::span<const uint32_t> code) {
  std::map<uint32_t, uint32_t> pointer_to, scalar_bytes;
  std::map<uint32_t, std::vector<uint32_t>> struct_members;
  std::map<uint32_t, std::map<uint32_t, uint32_t>> offsets;
  uint32_t variable_type = 0;
  for (size_t i = 5; i < code.size();) {
    uint32_t words = code[i] >> 16, op = code[i] & 0xffff;
    if (words == 0) break;
    const uint32_t* w = &code[i];
    if (op == 21 || op == 22) scalar_bytes[w[1]] = w[2] / 8;                     // OpTypeInt / OpTypeFloat
    if (op == 30) struct_members[w[1]].assign(w + 2, w + words);                 // OpTypeStruct
    if (op == 32 && w[2] == 9) pointer_to[w[1]] = w[3];                          // OpTypePointer PushConstant
    if (op == 59 && w[3] == 9) variable_type = w[1];                             // OpVariable PushConstant
    if (op == 72 && w[3] == 35) offsets[w[1]][w[2]] = w[4];                      // OpMemberDecorate Offset
    i += words;
  }
  PushLayout out;
  if (variable_type == 0) return out;
  const auto& block = struct_members[pointer_to[variable_type]];
  if (block.size() != 1 || !struct_members.count(block[0])) return out;
  uint32_t family = block[0];
  out.found = true;
  for (uint32_t m = 0; m < struct_members[family].size(); ++m) {
    out.offsets.push_back(offsets[family][m]);
    out.bytes = std::max(out.bytes, offsets[family][m] + scalar_bytes[struct_members[family][m]]);
  }
  return out;
}

struct PushFamily {
  const char* name;
  std::vector<uint32_t> offsets;  // offsetof of each member, in order
  uint32_t bytes;                 // sizeof
  std::set<std::string> passes;   // the shaders that declare it (StepPush: every other one)
};

std::vector<PushFamily> push_families() {
  using St = StepPush;
  using Ha = HashPush;
  using Bi = BitonicPush;
  using Co = CountingSortPush;
  using Ra = RadixDigitPush;
  using Ne = NeighbourListPush;
  using Pr = ProbeRingPush;
  using Su = SurfaceSourcesPush;
  using Be = BenchFmaPush;
  return {
      {"StepPush",
       {offsetof(St, n), offsetof(St, dt_lo), offsetof(St, dt_hi), offsetof(St, dt), offsetof(St, flags)},
       sizeof(St),
       {}},
      {"HashPush", {offsetof(Ha, n), offsetof(Ha, pair_count)}, sizeof(Ha), {"hash_particles"}},
      {"BitonicPush",
       {offsetof(Bi, n), offsetof(Bi, block), offsetof(Bi, stride), offsetof(Bi, stages)},
       sizeof(Bi),
       {"bitonic_sort"}},
      {"CountingSortPush",
       {offsetof(Co, n), offsetof(Co, outside_bin)},
       sizeof(Co),
       {"count_cells", "scatter_cells", "rank_cells"}},
      {"RadixDigitPush",
       {offsetof(Ra, n), offsetof(Ra, outside_bin), offsetof(Ra, digit_shift), offsetof(Ra, digit_bits)},
       sizeof(Ra),
       {"radix_count_digits", "radix_scatter_digits"}},
      {"NeighbourListPush", {offsetof(Ne, n), offsetof(Ne, max_neighbours)}, sizeof(Ne), {"list_neighbours"}},
      {"ProbeRingPush", {offsetof(Pr, n), offsetof(Pr, ring_slot)}, sizeof(Pr), {"finish_probes"}},
      {"SurfaceSourcesPush",
       {offsetof(Su, n), offsetof(Su, vertex_total), offsetof(Su, triangle_end)},
       sizeof(Su),
       {"surface_list_sources"}},
      {"BenchFmaPush", {offsetof(Be, n), offsetof(Be, rounds)}, sizeof(Be), {"bench_fma_rate"}},
  };
}

}  // namespace

// Every pass's push-constant block, as the GLSL compiler laid it out under std430 in both precisions,
// has the member offsets and size of its family's C++ struct; a pass not listed with a family is StepPush.
TEST(Contract, EachPassPushConstantsMatchItsFamilyStruct) {
  auto families = push_families();
  std::set<std::string> listed;
  for (const auto& f : families) {
    EXPECT_LE(f.bytes, 128u) << f.name << ": Vulkan guarantees 128 bytes of push constants";
    EXPECT_EQ(f.bytes, 4u * f.offsets.size()) << f.name << ": 4-byte scalars, no padding";
    listed.insert(f.passes.begin(), f.passes.end());
  }
  auto names = shader_names();
  for (const auto& f : families)
    for (const auto& pass : f.passes)
      EXPECT_NE(std::find(names.begin(), names.end(), pass), names.end()) << f.name << " lists " << pass;
  int checked = 0;
  for (const auto& name : names)
    for (bool fp64 : {false, true}) {
      const PushFamily& f = *std::find_if(families.begin(), families.end(), [&](const PushFamily& x) {
        return x.passes.count(name) || (x.passes.empty() && !listed.count(name));
      });
      PushLayout got = spirv_push_layout(shader_spirv(name, fp64));
      ASSERT_TRUE(got.found) << name << " declares no push-constant block";
      EXPECT_EQ(got.offsets, f.offsets) << name << (fp64 ? " (f64)" : "") << " vs " << f.name;
      EXPECT_EQ(got.bytes, f.bytes) << name << (fp64 ? " (f64)" : "") << " vs " << f.name;
      // what the dispatcher compares the host's struct with
      EXPECT_EQ(push_constant_bytes(shader_spirv(name, fp64)), f.bytes) << name;
      ++checked;
    }
  EXPECT_GT(checked, 80);
}

// A dispatch with another family's struct than the pass's is refused before anything is recorded.
TEST(Contract, ADispatchWithTheWrongPushStructIsRefused) {
  Context ctx(ContextOptions{.plan_only = true});
  Stream s(ctx);
  Bindings set(ctx);
  s.begin();
  EXPECT_THROW(s.dispatch(ctx.pipeline("bitonic_sort"), set, StepPush{}, 64), std::logic_error);
  EXPECT_THROW(s.dispatch(ctx.pipeline("integrate"), set, BitonicPush{}, 64), std::logic_error);
  EXPECT_NO_THROW(s.dispatch(ctx.pipeline("bitonic_sort"), set, BitonicPush{}, 64));
  EXPECT_NO_THROW(s.dispatch(ctx.pipeline("integrate"), set, StepPush{}, 64));
  EXPECT_EQ(s.take_log(), (std::vector<std::string>{"bitonic_sort", "integrate"}));
}

TEST(Contract, EveryPassIsEmbeddedInBothPrecisions) {
  auto names = shader_names();
  EXPECT_GE(names.size(), 15u);
  for (const auto& n : names) {
    EXPECT_FALSE(shader_spirv(n, false).empty()) << n;
    EXPECT_FALSE(shader_spirv(n, true).empty()) << n;
    EXPECT_EQ(shader_spirv(n, false)[0], 0x07230203u) << n << " is SPIR-V";
  }
}

TEST(Contract, SurfaceParamsMatchStd430) {
  using S = SurfaceParams;
  std::vector<uint32_t> want = {offsetof(S, origin), offsetof(S, cell_size), offsetof(S, support), offsetof(S, iso),
                                offsetof(S, kernel_norm), offsetof(S, kernel_grad_norm), offsetof(S, volume),
                                offsetof(S, brick_count), offsetof(S, particle_count), offsetof(S, hash_size),
                                offsetof(S, flags), offsetof(S, hash_dim_x), offsetof(S, hash_dim_y),
                                offsetof(S, aniso_radius), offsetof(S, aniso_lambda), offsetof(S, aniso_kr),
                                offsetof(S, aniso_ks), offsetof(S, aniso_kn), offsetof(S, aniso_max_axis),
                                offsetof(S, aniso_min_neighbours), offsetof(S, reach),
                                offsetof(S, hash_cell), offsetof(S, hash_dim_z)};
  for (const char* pass : {"surface_compute_field", "surface_emit_vertices", "surface_compute_anisotropy"})
    EXPECT_EQ(spirv_member_offsets(shader_spirv(pass, false), want.size()), want) << pass;
}

// No pipeline declares two buffers at one binding (OpDecorate Binding on two variables), and every
// binding is inside the shared set layout.
TEST(Contract, NoTwoBuffersOfAPipelineShareABinding) {
  int checked = 0, bindings = 0;
  for (const auto& name : shader_names())
    for (bool fp64 : {false, true}) {
      auto code = shader_spirv(name, fp64);
      std::map<uint32_t, uint32_t> variable_of_binding;
      for (size_t i = 5; i < code.size();) {
        uint32_t words = code[i] >> 16, op = code[i] & 0xffff;
        if (words == 0) break;
        if (op == 71 && code[i + 2] == 33) {  // OpDecorate <variable> Binding <n>
          uint32_t variable = code[i + 1], binding = code[i + 3];
          ++bindings;
          EXPECT_LT(binding, BINDING_COUNT) << name;
          auto [it, fresh] = variable_of_binding.emplace(binding, variable);
          EXPECT_TRUE(fresh || it->second == variable) << name << (fp64 ? " (f64)" : "") << ": two buffers at binding "
                                                        << binding;
        }
        i += words;
      }
      ++checked;
    }
  EXPECT_GT(checked, 40);
  EXPECT_GT(bindings, 4 * checked) << "the parser found the bindings";
}

// A pass's layout is the bindings its SPIR-V declares (pushed per dispatch): the list the pipeline
// reads must be what the module declares, and within what the device pushes per pass.
TEST(Contract, EachPipelineLayoutHoldsTheBindingsItsShaderDeclares) {
  Context& ctx = vksph::test::gpu_context();
  uint64_t messages_before = ctx.validation_message_count();
  for (const auto& name : shader_names())
    for (bool fp64 : {false, true}) {
      if (fp64 && !ctx.info().float64) continue;
      auto code = shader_spirv(name, fp64);
      std::set<uint32_t> declared;
      for (size_t i = 5; i < code.size();) {
        uint32_t words = code[i] >> 16, op = code[i] & 0xffff;
        if (words == 0) break;
        if (op == 71 && code[i + 2] == 33) declared.insert(code[i + 3]);
        i += words;
      }
      const Pipeline& p = ctx.pipeline(name, fp64);
      EXPECT_EQ(std::vector<uint32_t>(declared.begin(), declared.end()), p.bindings()) << name;
      EXPECT_LE(p.bindings().size(), ctx.max_push_descriptors()) << name;
    }
  EXPECT_EQ(ctx.validation_message_count(), messages_before);
}

TEST(Contract, ABindingOutsideTheContractIsRefused) {
  Context ctx(ContextOptions{.plan_only = true});
  Buffer b(ctx, 16, "b");
  Bindings set(ctx);
  EXPECT_NO_THROW(set.bind(BINDING_COUNT - 1, b));
  EXPECT_TRUE(set.bound(BINDING_COUNT - 1));
  EXPECT_FALSE(set.bound(0));
  EXPECT_THROW(set.bind(BINDING_COUNT, b), std::logic_error);
}
