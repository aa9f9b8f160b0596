// The field table: one row per device array beside the particle sets (positions, velocities and
// ids live in ParticleBuffers). A row says what the array holds, when it exists, where the fluid
// set binds it, and whether and under which name a VTU frame exports it. The rows drive
// allocation, binding, the plan's buffer list (through the allocations) and the export.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "engine/gpu/context.h"
#include "engine/model.h"

namespace vksph {

enum class Elem : uint8_t { real, real2, real4, u32 };
enum class Per : uint8_t { fluid, boundary, fixed };  // one element per fluid / boundary particle, or one block
enum class Export : uint8_t { never, always, requested };  // requested: named in output.fields

inline constexpr uint32_t kNoBinding = 0xFFFFFFFFu;

// What decides whether a row exists.
struct FieldScope {
  const Model& model;
  uint32_t fluid = 0, boundary = 0;
};

struct FieldRow {
  const char* name;           // buffer name (plan, debug labels) and the VTU array name when exported
  Elem elem = Elem::real;
  Per per = Per::fluid;
  uint32_t binding = kNoBinding;  // fluid-set binding (shaders/shared/contract.h)
  Export exported = Export::never;
  uint64_t fixed_bytes = 0;   // Per::fixed: the block's size
  bool (*exists)(const FieldScope&) = nullptr;  // nullptr: always
  // Evolved state that positions and velocities do not determine (continuity density, DFSPH's warm
  // start): a checkpoint keeps it and a resume puts it back (nullptr: never, it is recomputed).
  bool (*checkpointed)(const FieldScope&) = nullptr;
  uint32_t repeat = 1;        // Per::fluid / Per::boundary: elements per particle
};

// The shared rows (engine/fields.cpp); solvers add theirs (Solver::fields).
std::vector<FieldRow> shared_fields();

// The device arrays of the rows that exist for a run, by name.
class FieldStore {
 public:
  FieldStore(gpu::Context& ctx, const Model& m, std::vector<FieldRow> rows, uint32_t fluid, uint32_t boundary);

  bool has(std::string_view name) const { return buffers_.count(std::string(name)) > 0; }
  gpu::Buffer& operator[](std::string_view name);
  const gpu::Buffer& operator[](std::string_view name) const;
  // Binds every array that has a binding.
  void bind(gpu::Bindings& set) const;
  // The existing rows, in table order.
  const std::vector<FieldRow>& rows() const { return rows_; }
  const FieldRow* row(std::string_view name) const;
  // The rows a checkpoint keeps for this run (FieldRow::checkpointed), in table order.
  const std::vector<std::string>& checkpointed() const { return checkpointed_; }
  // The array's bytes as the row asks for them (the buffer may be larger: allocations have a minimum).
  uint64_t bytes(std::string_view name) const;

 private:
  std::vector<FieldRow> rows_;
  std::vector<std::string> checkpointed_;
  std::map<std::string, uint64_t, std::less<>> bytes_;
  std::map<std::string, gpu::Buffer, std::less<>> buffers_;
};

uint32_t components_of(Elem e);

// Reals packed as the run's precision (float64 or float32) for an upload; (x, y, z, w) as real4.
std::vector<uint8_t> pack_reals(const std::vector<double>& v, bool fp64);
std::vector<uint8_t> pack4(const std::vector<Vec3>& v, const std::vector<double>& w, bool fp64);

}  // namespace vksph
