#include "engine/particles.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <random>

#include "engine/bodies.h"
#include "engine/solver_registry.h"

namespace vksph {
namespace {

// Every point of the domain's hexagonal lattice (Model::hexagonal) from `reach` outside the domain on:
// f(p, inside the domain).
template <class F> void for_hex_lattice(const Model& m, double reach, F&& f) {
  const Vec3& q = m.scene.domain.min;
  const int nc = static_cast<int>(std::ceil(reach / m.hex_b)) + 1, nk = static_cast<int>(std::ceil(reach / m.hex_a)) + 1;
  for (int c = -nc; c < m.hex_columns + nc; ++c)
    for (int k = -nk; k < m.hex_rows + nk; ++k) {
      Vec3 p{q[0] + (c + 0.5) * m.hex_b, q[1] + (k + 0.25 + 0.5 * (c & 1)) * m.hex_a, 0.0};
      f(p, c >= 0 && c < m.hex_columns && k >= 0 && k < m.hex_rows);
    }
}

// A point of a fluid box (closed, tolerant to round-off).
bool in_fluid_box(const Vec3& p, const FluidBox& b, double dx) {
  for (int a = 0; a < 2; ++a)
    if (p[a] < b.min[a] - 1e-6 * dx || p[a] > b.max[a] + 1e-6 * dx) return false;
  return true;
}

// Number of lattice points of spacing dx that fit in a length (tolerant to round-off).
long lattice_count(double len, double dx) { return static_cast<long>(std::floor(len / dx + 1e-6)); }

bool inside_box(const Vec3& p, const Vec3& lo, const Vec3& hi, int d) {
  for (int a = 0; a < d; ++a)
    if (p[a] < lo[a] || p[a] > hi[a]) return false;
  return true;
}

// The first obstacle holding p, or -1.
int obstacle_of(const Model& m, const Vec3& p) {
  for (size_t k = 0; k < m.scene.obstacles.size(); ++k) {
    const auto& o = m.scene.obstacles[k];
    if (inside_box(p, o.min, o.max, m.dimension)) return static_cast<int>(k);
  }
  return -1;
}

bool in_obstacle(const Model& m, const Vec3& p) { return obstacle_of(m, p) >= 0; }

// Obstacles and bodies: lattice points there hold no fluid.
bool in_solid(const Model& m, const Vec3& p) { return in_obstacle(m, p) || body_of(m, p) >= 0; }

// The points of the domain lattice x = dmin + (i + 1/2) dx that may lie in [lo, hi], in the order of
// a walk over the whole domain lattice (the index range is cut to the bounds with a margin, which
// skips only points outside them).
template <class F> void for_domain_lattice_in(const Model& m, const Vec3& lo, const Vec3& hi, F&& f) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  const Vec3& q = s.domain.min;
  long first[3] = {0, 0, 0}, last[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) {
    long n = lattice_count(s.domain.max[a] - q[a], dx);
    first[a] = std::clamp(static_cast<long>(std::floor((lo[a] - q[a]) / dx - 0.5)) - 1, 0L, n);
    last[a] = std::clamp(static_cast<long>(std::ceil((hi[a] - q[a]) / dx - 0.5)) + 2, 0L, n);
  }
  for (long k = first[2]; k < last[2]; ++k)
    for (long j = first[1]; j < last[1]; ++j)
      for (long i = first[0]; i < last[0]; ++i) {
        Vec3 p{q[0] + (i + 0.5) * dx, q[1] + (j + 0.5) * dx, d == 3 ? q[2] + (k + 0.5) * dx : 0.0};
        f(p);
      }
}

// Every point of the domain lattice with |x - c| < r, in make_fluid's order.
template <class F> void for_sphere_lattice(const Model& m, const Vec3& c, double r, F&& f) {
  const int d = m.dimension;
  Vec3 lo = c, hi = c;
  for (int a = 0; a < d; ++a) lo[a] -= r, hi[a] += r;
  for_domain_lattice_in(m, lo, hi, [&](const Vec3& p) {
    double r2 = 0;
    for (int a = 0; a < d; ++a) r2 += (p[a] - c[a]) * (p[a] - c[a]);
    if (r2 < r * r) f(p);
  });
}

bool boxes_overlap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi, int d) {
  for (int a = 0; a < d; ++a)
    if (ahi[a] < blo[a] || bhi[a] < alo[a]) return false;
  return true;
}

// A fluid lattice point inside a solid: counted for the first obstacle holding it, else the first body.
void count_solid(const Model& m, const Vec3& p, ShapeFill& f) {
  int k = obstacle_of(m, p);
  if (k >= 0) {
    ++f.in_obstacle[static_cast<size_t>(k)];
    return;
  }
  k = body_of(m, p);
  if (k >= 0) ++f.in_body[static_cast<size_t>(k)];
}

// Every point of the domain lattice inside a fluid mesh's surface, in make_fluid's order.
template <class F> void for_mesh_lattice(const Model& m, const FluidMesh& fm, F&& f) {
  if (!fm.surface) return;
  for_domain_lattice_in(m, fm.surface->lo, fm.surface->hi, [&](const Vec3& p) {
    if (inside_box(p, fm.surface->lo, fm.surface->hi, m.dimension) && fm.surface->signed_distance(p) < 0) f(p);
  });
}

// Every lattice point x = lo + (i + 1/2) dx inside [lo, hi].
template <class F> void for_lattice(const Vec3& lo, const Vec3& hi, int d, double dx, F&& f) {
  long n[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) n[a] = lattice_count(hi[a] - lo[a], dx);
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) {
        Vec3 p{lo[0] + (i + 0.5) * dx, lo[1] + (j + 0.5) * dx, d == 3 ? lo[2] + (k + 0.5) * dx : 0.0};
        f(p);
      }
}


// How far a compressed column (heights of idx, bottom near the floor) must move down so that the
// wall particle under it, at floor - dx/2, has rho_b = sum_f m W / phi equal to the hydrostatic
// density at the centre of its rest fluid (compute_wall_pressure; head_b covers the rest). The
// neighbouring columns are taken to be the same; bisection on the shift, rho_b grows with it.
template <class Compression>
double floor_settling(const Model& m, const std::vector<size_t>& idx, const ParticleSet& ps, int axis, double up,
                      double floor, double top, Compression compression) {
  const int d = m.dimension;
  const double dx = m.spacing, H = m.support, rho0 = m.scene.fluid.rest_density;
  const Kernel k = m.scene.simulation.kernel;
  const long reach = static_cast<long>(std::ceil(H / dx));
  std::vector<double> lateral2;  // squared transverse offsets of the columns within reach
  for (long a = -reach; a <= reach; ++a)
    for (long b = (d == 3 ? -reach : 0); b <= (d == 3 ? reach : 0); ++b) lateral2.push_back(double(a * a + b * b) * dx * dx);
  const double yb = floor - 0.5 * dx;
  double phi = 0, centre = 0;
  for (double o2 : lateral2)
    for (long j = 0; j <= reach; ++j) {
      double y = floor + (j + 0.5) * dx, r = std::sqrt(o2 + (y - yb) * (y - yb));
      if (r >= H) continue;
      double w = m.mass / rho0 * kernel_w(k, m.kernel, r);
      phi += w;
      centre += w * y;
    }
  if (phi < kWallMinRestShare) return 0.0;
  const double target = rho0 / compression(top - centre / phi);
  auto rho_b = [&](double shift) {
    double sum = 0;
    for (size_t i : idx) {
      double y = up * ps.position[i][axis] - shift;
      if (y - yb >= H) break;
      for (double o2 : lateral2) {
        double r = std::sqrt(o2 + (y - yb) * (y - yb));
        if (r < H) sum += m.mass * kernel_w(k, m.kernel, r);
      }
    }
    return sum / phi;
  };
  double lo = 0, hi = 0.25 * dx;
  if (rho_b(lo) >= target || rho_b(hi) <= target) return 0.0;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (rho_b(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Hydrostatic start: density at depth d is the EOS inverse of p = rho0 |g| d (Tait:
// rho/rho0 = (1 + p/B)^(1/7), Becker & Teschner 2007 eq. 6; linear: 1 + p/k), and each vertical
// lattice gap of a column shrinks by rho0/rho, so the column starts at rest instead of dropping
// and ringing (its lowest acoustic mode damps over tens of seconds). Only for gravity along one axis.
void compress_hydrostatically(const Model& m, ParticleSet& ps) {
  const Vec3& g = m.scene.simulation.gravity;
  int axis = -1, nonzero = 0;
  for (int a = 0; a < m.dimension; ++a)
    if (g[a] != 0.0) axis = a, ++nonzero;
  if (nonzero != 1 || ps.size() == 0) return;
  const double up = g[axis] < 0 ? 1.0 : -1.0, gabs = std::abs(g[axis]), dx = m.spacing;
  const double rho0 = m.scene.fluid.rest_density;
  auto compression = [&](double depth) {  // rho0 / rho at this depth
    double p = rho0 * gabs * std::max(depth, 0.0);
    double ratio = m.scene.fluid.eos == Eos::tait ? std::pow(1.0 + p / m.eos_stiffness, 1.0 / 7.0)
                                                  : 1.0 + p / (rho0 * m.eos_stiffness);
    return 1.0 / ratio;
  };
  // Columns: particles with the same transverse lattice coordinates.
  std::map<std::array<long long, 2>, std::vector<size_t>> columns;
  for (size_t i = 0; i < ps.size(); ++i) {
    std::array<long long, 2> key{0, 0};
    int k = 0;
    for (int a = 0; a < m.dimension; ++a)
      if (a != axis) key[k++] = std::llround(ps.position[i][a] / dx * 4.0);
    columns[key].push_back(i);
  }
  for (auto& [key, idx] : columns) {
    auto height = [&](size_t i) { return up * ps.position[i][axis]; };
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return height(a) < height(b); });
    const double top = height(idx.back()) + 0.5 * dx;
    double prev_old = height(idx[0]), prev_new = prev_old;
    size_t first_segment = idx.size();  // particles below the first body in the column
    std::vector<size_t> segment_starts;  // the first particle standing on each body
    for (size_t k = 1; k < idx.size(); ++k) {
      double h = height(idx[k]), gap = h - prev_old;
      // a gap wider than the lattice (an obstacle in the column) keeps its width; fluid standing on a
      // body starts again from its lattice position, on the body's face (not carried by the fluid below)
      bool on_body = false;
      if (gap >= 1.5 * dx && !m.scene.bodies.empty()) {
        Vec3 mid = ps.position[idx[k]];
        mid[axis] = up * 0.5 * (h + prev_old);
        on_body = body_of(m, mid) >= 0;
      }
      if (on_body) {
        if (first_segment == idx.size()) first_segment = k;
        segment_starts.push_back(k);
      }
      double scaled = gap < 1.5 * dx ? gap * compression(top - 0.5 * (h + prev_old)) : gap;
      prev_old = h;
      prev_new = on_body ? h : prev_new + scaled;
      ps.position[idx[k]][axis] = up * prev_new;
    }
    // A column standing on a wall floor moves down until the floor's first wall layer sees the
    // density of the depth it stands for (compute_wall_pressure), so the floor starts balanced.
    const double floor = up > 0 ? m.scene.domain.min[axis] : -m.scene.domain.max[axis];
    const double bottom = height(idx[0]);
    if (m.boundary_particles && !m.scene.domain.periodic[axis] && !m.scene.domain.is_open(axis, up < 0) &&
        bottom > floor && bottom - floor < 0.75 * dx) {
      // (not under a body: fluid between the floor and a body stays on the lattice, touching both)
      double s = first_segment < idx.size() ? 0.0 : floor_settling(m, idx, ps, axis, up, floor, top, compression);
      for (size_t i : idx) ps.position[i][axis] -= up * s;
    }
    // fluid standing on a body settles onto its face as a column onto the floor
    for (size_t k0 : segment_starts) {
      if (!m.boundary_particles) break;
      std::vector<size_t> seg(idx.begin() + long(k0), idx.end());
      const double face = height(seg[0]) - 0.5 * dx;
      double s = floor_settling(m, seg, ps, axis, up, face, top, compression);
      for (size_t i : seg) ps.position[i][axis] -= up * s;
    }
  }
}


// The Taylor-Green start's pressure (issue #16): p = -rho0 U^2/4 (cos 2kx + cos 2ky), k = 2 pi / L, the
// steady balance grad p = -rho (u . grad) u of the field u = -U cos kx sin ky, v = U sin kx cos ky.
// The summation density follows the positions, so the lattice is displaced along x and along y
// alone: with f(s) = EOS^-1(-rho0 U^2/4 cos 2ks) / rho0 the density is f(x) f(y) rho0, the target up to
// (rho0 U^2 / 4B)^2 (0.03 % of B, 1 % of the amplitude, at U = 1, c = 10). A lattice coordinate xi
// goes to the x with int_0^x f = xi (the mass coordinate), f's deviation from 1 divided by G, the
// factor by which the summation over the lattice smooths a density wave of wavenumber 2k (first order
// in the displacement: rho_i - rho0 = -rho0 sum_j V (u_i - u_j) . grad W_ij). The continuity density
// starts from the summation at frame 0, so it gets the same field. The velocity is the analytic one times
// rho0 / rho, so that the mass flux rho u is the solenoidal field and the density (the pressure) stays
// in place while the particles move through it (d rho / dt = -div(rho u) = 0); with the analytic velocity
// itself each particle would carry its density along and the field would drift by U t in a time t (L/25:
// 23 % of the amplitude at t = 0.02 s, 88 % at 0.1 s). Solvers that hold rho0 (PCISPH,
// DFSPH: no compressed start) keep the plain lattice: their pressure comes from the constraint.
class TaylorGreenLattice {
 public:
  TaylorGreenLattice(const Model& m, double L, double U) : L_(L) {
    const Scene& s = m.scene;
    const double rho0 = s.fluid.rest_density, q = 4.0 * std::numbers::pi / L, dx = m.spacing, H = m.support;
    const int d = m.dimension;
    // G = -(1/q) sum_j V dW/dr (x_j / r_j) sin(q x_j) over the lattice offsets within the support
    const long reach = static_cast<long>(std::ceil(H / dx));
    double G = 0;
    for (long i = -reach; i <= reach; ++i)
      for (long j = -reach; j <= reach; ++j)
        for (long k = (d == 3 ? -reach : 0); k <= (d == 3 ? reach : 0); ++k) {
          double x = i * dx, r = std::sqrt(double(i * i + j * j + k * k)) * dx;
          if (r <= 0 || r >= H) continue;
          G -= m.boundary_volume * kernel_dw(s.simulation.kernel, m.kernel, r) * x / r * std::sin(q * x) / q;
        }
    density_ratio_ = [q, rho0, U, B = m.eos_stiffness, tait = s.fluid.eos == Eos::tait](double x) {
      double p = -0.25 * rho0 * U * U * std::cos(q * x);
      return tait ? std::pow(1.0 + p / B, 1.0 / 7.0) : 1.0 + p / (B * rho0);
    };
    auto f = [&](double x) { return 1.0 + (density_ratio_(x) - 1.0) / G; };
    // xi(x) = int_0^x f, tabulated (trapezoid) and scaled so that xi(L) = L (the mean density stays rho0)
    xi_.assign(kTable + 1, 0.0);
    for (int n = 1; n <= kTable; ++n)
      xi_[n] = xi_[n - 1] + 0.5 * (f((n - 1) * L / kTable) + f(n * L / kTable)) * L / kTable;
    for (double& v : xi_) v *= L / xi_.back();
  }
  // rho / rho0 along one axis at a distance x from the box's corner: the density is the product over x and y
  double density_ratio(double x) const { return density_ratio_(x); }
  // the position of lattice coordinate xi (from the box's corner; periodic in L)
  double operator()(double xi) const {
    double wraps = std::floor(xi / L_), t = xi - wraps * L_;
    auto it = std::upper_bound(xi_.begin(), xi_.end(), t);
    size_t n = std::clamp<size_t>(size_t(it - xi_.begin()), 1, kTable);
    double a = xi_[n - 1], b = xi_[n], frac = b > a ? (t - a) / (b - a) : 0.0;
    return (wraps + (double(n - 1) + frac) / kTable) * L_;
  }

 private:
  static constexpr int kTable = 1 << 14;
  double L_;
  std::vector<double> xi_;
  std::function<double(double)> density_ratio_;
};

}  // namespace

uint64_t ShapeFill::particles() const {
  uint64_t out = lattice;
  for (uint64_t k : in_obstacle) out -= k;
  for (uint64_t k : in_body) out -= k;
  return out;
}

int body_layers(const Model& m, const Body& b) {
  return b.layers > 0 ? b.layers : static_cast<int>(std::ceil(m.scene.fluid.support - 1e-9));
}

int body_of(const Model& m, const Vec3& p) {
  const int d = m.dimension;
  for (size_t k = 0; k < m.scene.bodies.size(); ++k) {
    const Body& b = m.scene.bodies[k];
    Vec3 lo, hi;
    body_bounds(b, d, lo, hi);
    if (inside_box(p, lo, hi, d) && body_signed_distance(b, p, d) < 0) return static_cast<int>(k);
  }
  return -1;
}

std::vector<Vec3> sample_body(const Model& m, const Body& b) {
  const int d = m.dimension;
  const double depth = body_layers(m, b) * m.spacing;
  Vec3 lo, hi;
  body_bounds(b, d, lo, hi);
  std::vector<Vec3> out;
  for_domain_lattice_in(m, lo, hi, [&](const Vec3& p) {
    double sd = body_signed_distance(b, p, d);
    if (sd < 0 && -sd < depth) out.push_back(p);
  });
  return out;
}

std::vector<ShapeFill> fluid_fill(const Model& m) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  const size_t no = s.obstacles.size();
  std::vector<ShapeFill> out;
  for (size_t b = 0; b < s.fluid.boxes.size(); ++b) {
    const auto& box = s.fluid.boxes[b];
    ShapeFill f;
    f.name = "fluid.box[" + std::to_string(b) + "]";
    f.box = true;
    f.in_obstacle.assign(no, 0);
    f.in_body.assign(s.bodies.size(), 0);
    if (m.hexagonal) {  // the domain's hexagonal lattice points inside the box (no extent report: box = false)
      f.box = false;
      for_hex_lattice(m, 0.0, [&](const Vec3& p, bool inside) { f.lattice += inside && in_fluid_box(p, box, dx); });
      out.push_back(std::move(f));
      continue;
    }
    f.lattice = 1;
    for (int a = 0; a < d; ++a) {
      long n = lattice_count(box.max[a] - box.min[a], dx);
      f.asked_extent[a] = box.max[a] - box.min[a];
      f.filled_extent[a] = double(n) * dx;
      f.lattice *= static_cast<uint64_t>(std::max(n, 0L));
    }
    bool overlaps = false;
    for (const auto& o : s.obstacles) overlaps = overlaps || boxes_overlap(box.min, box.max, o.min, o.max, d);
    for (const auto& b : s.bodies) {
      Vec3 lo, hi;
      body_bounds(b, d, lo, hi);
      overlaps = overlaps || boxes_overlap(box.min, box.max, lo, hi, d);
    }
    if (overlaps)
      for_lattice(box.min, box.max, d, dx, [&](const Vec3& p) { count_solid(m, p, f); });
    out.push_back(std::move(f));
  }
  for (size_t i = 0; i < s.fluid.spheres.size(); ++i) {
    const auto& sp = s.fluid.spheres[i];
    ShapeFill f;
    f.name = "fluid.sphere[" + std::to_string(i) + "]";
    f.in_obstacle.assign(no, 0);
    f.in_body.assign(s.bodies.size(), 0);
    for_sphere_lattice(m, sp.center, sp.radius, [&](const Vec3& p) {
      ++f.lattice;
      count_solid(m, p, f);
    });
    out.push_back(std::move(f));
  }
  for (size_t i = 0; i < s.fluid.meshes.size(); ++i) {
    ShapeFill f;
    f.name = "fluid.mesh[" + std::to_string(i) + "]";
    f.in_obstacle.assign(no, 0);
    f.in_body.assign(s.bodies.size(), 0);
    for_mesh_lattice(m, s.fluid.meshes[i], [&](const Vec3& p) {
      ++f.lattice;
      count_solid(m, p, f);
    });
    out.push_back(std::move(f));
  }
  return out;
}

ParticleSet make_fluid(const Model& m) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  ParticleSet out;
  const bool compressed_start = solver_row(s.simulation.solver).traits.compressed_start;
  for (const auto& b : s.fluid.boxes) {
    if (m.hexagonal) {  // the domain's hexagonal lattice points inside the box (no solids: refused)
      for_hex_lattice(m, 0.0, [&](const Vec3& p, bool inside) {
        if (!inside || !in_fluid_box(p, b, dx)) return;
        out.position.push_back(p);
        out.velocity.push_back(b.velocity);
      });
      continue;
    }
    double L = b.max[0] - b.min[0];
    std::optional<TaylorGreenLattice> tg;
    if (b.taylor_green && compressed_start) tg.emplace(m, L, b.velocity_amplitude);
    for_lattice(b.min, b.max, d, dx, [&](const Vec3& lattice_point) {
      if (in_solid(m, lattice_point)) return;
      Vec3 p = lattice_point, v = b.velocity;
      if (b.taylor_green) {
        // the analytic pressure by the density (TaylorGreenLattice), then the velocity where the particle is:
        // u = -U cos(2 pi x / L) sin(2 pi y / L), v = U sin(2 pi x / L) cos(2 pi y / L)
        if (tg) p[0] = b.min[0] + (*tg)(p[0] - b.min[0]), p[1] = b.min[1] + (*tg)(p[1] - b.min[1]);
        const double k = 2.0 * std::numbers::pi / L;
        double x = p[0] - b.min[0], y = p[1] - b.min[1];
        double flux = tg ? 1.0 / (tg->density_ratio(x) * tg->density_ratio(y)) : 1.0;  // rho0 / rho
        v = {-flux * b.velocity_amplitude * std::cos(k * x) * std::sin(k * y),
             flux * b.velocity_amplitude * std::sin(k * x) * std::cos(k * y), 0.0};
      }
      out.position.push_back(p);
      out.velocity.push_back(v);
    });
  }
  for (const auto& sp : s.fluid.spheres) {
    for_sphere_lattice(m, sp.center, sp.radius, [&](const Vec3& p) {
      if (in_solid(m, p)) return;
      out.position.push_back(p);
      out.velocity.push_back(sp.velocity);
    });
  }
  for (const auto& fm : s.fluid.meshes) {
    for_mesh_lattice(m, fm, [&](const Vec3& p) {
      if (in_solid(m, p)) return;
      out.position.push_back(p);
      out.velocity.push_back(fm.velocity);
    });
  }
  // (PCISPH holds density at rho0: its fluid starts uncompressed)
  if (s.fluid.hydrostatic_start && solver_row(s.simulation.solver).traits.compressed_start) compress_hydrostatically(m, out);
  if (s.fluid.jitter > 0) {
    std::mt19937_64 rng(s.simulation.seed);
    std::uniform_real_distribution<double> u(-s.fluid.jitter * dx, s.fluid.jitter * dx);
    for (auto& p : out.position)
      for (int a = 0; a < d; ++a) p[a] += u(rng);
  }
  return out;
}

ParticleSet make_boundary(const Model& m) {
  ParticleSet out;
  if (!m.boundary_particles) return out;
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing;
  if (m.hexagonal) {
    // the domain's hexagonal lattice continued outside it, every point within the support of the domain
    // (a closed box of walls: the scene check refuses periodic axes, open faces and solids)
    for_hex_lattice(m, m.support, [&](const Vec3& p, bool inside) {
      double d2 = 0;
      for (int a = 0; a < 2; ++a) {
        double out = std::max({s.domain.min[a] - p[a], p[a] - s.domain.max[a], 0.0});
        d2 += out * out;
      }
      if (!inside && d2 < m.support * m.support) out.position.push_back(p);
    });
    out.body.assign(out.position.size(), 0);
    out.velocity.assign(out.position.size(), Vec3{0, 0, 0});
    return out;
  }
  // Per axis: wall layers below, the interior lattice, wall layers above (periodic: interior only).
  std::vector<double> coords[3];
  std::vector<bool> outside[3];
  for (int a = 0; a < 3; ++a) {
    if (a >= d) {
      coords[a] = {0.0};
      outside[a] = {false};
      continue;
    }
    double lo = s.domain.min[a], hi = s.domain.max[a];
    bool walls = !s.domain.periodic[a];
    // an open face has no wall layers (the lattice below it is still the walls' along the other axes)
    if (walls && !s.domain.is_open(a, false))
      for (int i = m.wall_layers - 1; i >= 0; --i) coords[a].push_back(lo - (i + 0.5) * dx), outside[a].push_back(true);
    long n = walls ? static_cast<long>(std::ceil((hi - lo) / dx - 1e-6)) : lattice_count(hi - lo, dx);
    for (long k = 0; k < n; ++k) {
      double x = lo + (k + 0.5) * dx;
      if (x > hi) break;
      coords[a].push_back(x);
      outside[a].push_back(false);
    }
    if (walls && !s.domain.is_open(a, true))
      for (int i = 0; i < m.wall_layers; ++i) coords[a].push_back(hi + (i + 0.5) * dx), outside[a].push_back(true);
  }
  for (size_t k = 0; k < coords[2].size(); ++k)
    for (size_t j = 0; j < coords[1].size(); ++j)
      for (size_t i = 0; i < coords[0].size(); ++i) {
        if (!(outside[0][i] || outside[1][j] || outside[2][k])) continue;
        out.position.push_back({coords[0][i], coords[1][j], coords[2][k]});
      }
  for (const auto& o : s.obstacles)
    for_domain_lattice_in(m, o.min, o.max, [&](const Vec3& p) {
      if (inside_box(p, o.min, o.max, d)) out.position.push_back(p);
    });
  out.body.assign(out.position.size(), 0);
  for (size_t k = 0; k < m.body_particles.size(); ++k) {
    out.position.insert(out.position.end(), m.body_particles[k].begin(), m.body_particles[k].end());
    out.body.resize(out.position.size(), static_cast<uint32_t>(k + 1));
  }
  out.velocity.assign(out.position.size(), Vec3{0, 0, 0});
  return out;
}

double hydrostatic_wall_density(const Model& m) {
  const double rho0 = m.scene.fluid.rest_density;
  const Vec3& g = m.scene.simulation.gravity;
  const double p = rho0 * std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) * m.fluid_height;
  return m.scene.fluid.eos == Eos::tait ? rho0 * std::pow(1.0 + p / m.eos_stiffness, 1.0 / 7.0)
                                        : rho0 + p / m.eos_stiffness;
}

std::vector<WallRestFluid> boundary_rest_fluid(const Model& m, const std::vector<Vec3>& boundary) {
  const Scene& s = m.scene;
  const int d = m.dimension;
  const double dx = m.spacing, H = m.support, share = m.mass / s.fluid.rest_density;
  long n[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) n[a] = lattice_count(s.domain.max[a] - s.domain.min[a], dx);
  const long reach = static_cast<long>(std::ceil(H / dx)) + 1;
  std::vector<WallRestFluid> out(boundary.size());
  const double rho_h = hydrostatic_wall_density(m);
  for (size_t b = 0; b < boundary.size(); ++b) {
    const Vec3& x = boundary[b];
    long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      long c = static_cast<long>(std::floor((x[a] - s.domain.min[a]) / dx));
      lo[a] = c - reach;
      hi[a] = c + reach;
      if (!s.domain.periodic[a]) lo[a] = std::max(lo[a], 0L), hi[a] = std::min(hi[a], n[a] - 1);
    }
    double sum = 0;
    Vec3 centre{0, 0, 0};
    for (long k = lo[2]; k <= hi[2]; ++k)
      for (long j = lo[1]; j <= hi[1]; ++j)
        for (long i = lo[0]; i <= hi[0]; ++i) {
          long idx[3] = {i, j, k};
          Vec3 p{0, 0, 0}, home{0, 0, 0};  // the lattice point (maybe a periodic image) and its home copy
          double r2 = 0;
          for (int a = 0; a < d; ++a) {
            p[a] = s.domain.min[a] + (idx[a] + 0.5) * dx;
            long w = ((idx[a] % n[a]) + n[a]) % n[a];
            home[a] = s.domain.min[a] + (w + 0.5) * dx;
            r2 += (x[a] - p[a]) * (x[a] - p[a]);
          }
          if (r2 >= H * H || in_solid(m, home)) continue;
          double w = share * kernel_w(s.simulation.kernel, m.kernel, std::sqrt(r2));
          sum += w;
          for (int a = 0; a < 3; ++a) centre[a] += w * p[a];
        }
    if (sum < kWallMinRestShare) continue;  // only the kernel's tail reaches fluid: no pressure term
    out[b].phi = sum;
    out[b].rho_h = rho_h;
    if (sum > 0)
      for (int a = 0; a < 3; ++a) {
        out[b].offset[a] = s.fluid.rest_density * (x[a] - centre[a] / sum);
        out[b].head += s.simulation.gravity[a] * out[b].offset[a];
      }
  }
  return out;
}

std::vector<uint32_t> walls_within_reach(const Model& m, const std::vector<Vec3>& boundary,
                                         const std::vector<uint32_t>& order) {
  const Scene& s = m.scene;
  std::vector<uint32_t> list;
  if (m.bodies_move) {
    for (uint32_t k = 0; k < order.size(); ++k) list.push_back(k);
    return list;
  }
  for (uint32_t k = 0; k < order.size(); ++k) {
    const Vec3& x = boundary[order[k]];
    double d2 = 0;
    for (int a = 0; a < m.dimension; ++a) {
      double out = std::max({s.domain.min[a] - x[a], x[a] - s.domain.max[a], 0.0});
      d2 += out * out;
    }
    if (d2 < m.support * m.support) list.push_back(k);
  }
  return list;
}

}  // namespace vksph
