#include "engine/fields.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace vksph {

uint32_t components_of(Elem e) {
  switch (e) {
    case Elem::real2: return 2;
    case Elem::real4: return 4;
    default: return 1;
  }
}

std::vector<FieldRow> shared_fields() {
  return {
      // compute_forces: gravity + pressure (if the solver leaves it there) + viscosity + surface tension
      {.name = "acceleration", .elem = Elem::real4, .binding = gpu::B_ACCELERATION, .exported = Export::requested},
      // with fluid.density = "continuity" it is evolved, not summed from positions
      {.name = "density", .elem = Elem::real, .binding = gpu::B_DENSITY, .exported = Export::always,
       .checkpointed = [](const FieldScope& s) { return s.model.scene.fluid.density == DensityMode::continuity; }},
      {.name = "pressure", .elem = Elem::real, .binding = gpu::B_PRESSURE, .exported = Export::always},
      // count_neighbours writes it before a frame that asks for "neighbours"
      {.name = "neighbour_count", .elem = Elem::u32, .binding = gpu::B_NEIGHBOUR_COUNT,
       .exists = [](const FieldScope& s) { return s.model.scene.wants_field("neighbours"); }},
      // the wall's (rho_b, p_b / rho_b^2) in boundary-sorted order: (rho0, 0) unless the solver
      // gives the walls a field of their own (compute_wall_pressure)
      {.name = "boundary_pressure", .elem = Elem::real2, .per = Per::boundary, .binding = gpu::B_BOUNDARY_PRESSURE},
  };
}

FieldStore::FieldStore(gpu::Context& ctx, const Model& m, std::vector<FieldRow> rows, uint32_t fluid,
                       uint32_t boundary) {
  const uint64_t real = m.scene.simulation.precision == Precision::float64 ? 8 : 4;
  for (auto& r : rows) {
    if (r.exists && !r.exists({m, fluid, boundary})) continue;
    if (r.checkpointed && r.checkpointed({m, fluid, boundary})) checkpointed_.push_back(r.name);
    const uint64_t element = r.elem == Elem::u32 ? 4 : real * components_of(r.elem);
    const uint64_t per = element * r.repeat;
    uint64_t bytes = r.per == Per::fluid ? per * fluid : r.per == Per::boundary ? per * boundary : r.fixed_bytes;
    bytes_[r.name] = bytes;
    auto sizing = r.per == Per::fluid ? gpu::Sizing::per_particle : gpu::Sizing::fixed;
    if (!buffers_.try_emplace(r.name, ctx, bytes, r.name, sizing).second)
      throw std::logic_error(std::string("field table: two rows named ") + r.name);
    rows_.push_back(r);
  }
}

uint64_t FieldStore::bytes(std::string_view name) const {
  auto it = bytes_.find(name);
  if (it == bytes_.end()) throw std::logic_error("field table: no array " + std::string(name) + " in this run");
  return it->second;
}

const FieldRow* FieldStore::row(std::string_view name) const {
  for (const auto& r : rows_)
    if (name == r.name) return &r;
  return nullptr;
}

gpu::Buffer& FieldStore::operator[](std::string_view name) {
  auto it = buffers_.find(name);
  if (it == buffers_.end()) throw std::logic_error("field table: no array " + std::string(name) + " in this run");
  return it->second;
}

const gpu::Buffer& FieldStore::operator[](std::string_view name) const {
  return const_cast<FieldStore&>(*this)[name];
}

void FieldStore::bind(gpu::Bindings& set) const {
  for (const auto& r : rows_)
    if (r.binding != kNoBinding) set.bind(r.binding, buffers_.find(r.name)->second);
}

std::vector<uint8_t> pack_reals(const std::vector<double>& v, bool fp64) {
  std::vector<uint8_t> out(v.size() * (fp64 ? 8 : 4));
  for (size_t i = 0; i < v.size(); ++i) {
    if (fp64) {
      std::memcpy(&out[i * 8], &v[i], 8);
    } else {
      float f = float(v[i]);
      std::memcpy(&out[i * 4], &f, 4);
    }
  }
  return out;
}

std::vector<uint8_t> pack4(const std::vector<Vec3>& v, const std::vector<double>& w, bool fp64) {
  std::vector<double> q(4 * v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    for (int c = 0; c < 3; ++c) q[4 * i + c] = v[i][c];
    q[4 * i + 3] = w.empty() ? 0.0 : w[i];
  }
  return pack_reals(q, fp64);
}

}  // namespace vksph
