#include "engine/surface_tension.h"

#include <cmath>

#include "engine/kernels.h"

namespace vksph {

namespace {
bool csf_on(const FieldScope& s) { return surface_tension_mode(s.model) == gpu::SURFACE_TENSION_CSF; }
}  // namespace

uint32_t surface_tension_mode(const Model& m) {
  const auto& f = m.scene.fluid;
  if (!(f.surface_tension > 0)) return gpu::SURFACE_TENSION_NONE;
  return f.surface_tension_model == SurfaceTensionModel::csf ? gpu::SURFACE_TENSION_CSF : gpu::SURFACE_TENSION_BECKER2007;
}

std::vector<FieldRow> surface_tension_fields() {
  return {{.name = "colour_gradient", .elem = Elem::real4, .binding = gpu::B_COLOUR_GRADIENT, .exists = csf_on}};
}

void record_surface_tension(const StepEnv& e, const gpu::StepPush& p) {
  const bool csf = surface_tension_mode(e.model) == gpu::SURFACE_TENSION_CSF;
  const bool adhesion = e.model.scene.fluid.adhesion > 0 && e.model.boundary_particles;
  if (csf) e.dispatch("compute_colour_gradient", p, e.fluid_count);  // grad c = sum_j V grad W: the normals
  // a += sigma kappa grad c / (rho C) (CSF), and the walls' adhesion -beta sum_b Psi_b A r / |r|
  if (csf || adhesion) e.dispatch("add_surface_tension", p, e.fluid_count);
}

double csf_column_sum(const Model& m) {
  const int d = m.dimension, reach = static_cast<int>(std::ceil(m.support / m.spacing)) + 1;
  const double dx = m.spacing, v0 = m.mass / m.scene.fluid.rest_density;
  // the fluid fills z <= 0 (z the last axis); particle i at row k (z_i = -k dx), neighbour at offset o
  double column = 0;
  for (int k = 0; k <= reach; ++k) {
    double g[3] = {0, 0, 0};
    for (int oz = -reach; oz <= std::min(k, reach); ++oz)
      for (int oy = (d == 3 ? -reach : 0); oy <= (d == 3 ? reach : 0); ++oy)
        for (int ox = -reach; ox <= reach; ++ox) {
          const double o[3] = {double(ox), d == 3 ? double(oy) : double(oz), d == 3 ? double(oz) : 0.0};
          const double r = dx * std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
          if (r == 0 || r >= m.support) continue;
          const double s = kernel_dw(m.scene.simulation.kernel, m.kernel, r) / r;  // grad_i W = s (x_i - x_j)
          for (int a = 0; a < 3; ++a) g[a] += v0 * s * (-o[a] * dx);
        }
    const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (len * m.support >= gpu::CSF_NORMAL_MIN) column += v0 * len / std::pow(dx, d - 1);
  }
  return column;
}

double surface_tension_coefficient(const Model& m) {
  const auto& f = m.scene.fluid;
  switch (surface_tension_mode(m)) {
    case gpu::SURFACE_TENSION_CSF: return f.surface_tension;  // (the force divides by the local column sum)
    case gpu::SURFACE_TENSION_BECKER2007: return f.surface_tension / (f.rest_density * std::pow(m.smoothing_length, 3));
    default: return 0.0;
  }
}

}  // namespace vksph
