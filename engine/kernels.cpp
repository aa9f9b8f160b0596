#include "engine/kernels.h"

#include <cmath>
#include <numbers>

namespace vksph {

KernelConstants kernel_constants(Kernel k, int d, double H) {
  const double pi = std::numbers::pi;
  KernelConstants c;
  c.support = H;
  double h = H / 2.0;
  switch (k) {
    case Kernel::cubic_spline:
      c.norm = d == 3 ? 1.0 / (pi * h * h * h) : 10.0 / (7.0 * pi * h * h);
      c.grad_norm = c.norm / h;
      break;
    case Kernel::wendland_c2:
      c.norm = d == 3 ? 21.0 / (2.0 * pi * H * H * H) : 7.0 / (pi * H * H);
      c.grad_norm = c.norm / H;
      break;
    case Kernel::muller2003:
      c.norm = d == 3 ? 315.0 / (64.0 * pi * std::pow(H, 9)) : 4.0 / (pi * std::pow(H, 8));
      c.grad_norm = d == 3 ? 45.0 / (pi * std::pow(H, 6)) : 30.0 / (pi * std::pow(H, 5));
      break;
  }
  c.lap_norm = d == 3 ? 45.0 / (pi * std::pow(H, 6)) : 40.0 / (pi * std::pow(H, 5));
  return c;
}

double kernel_w(Kernel k, const KernelConstants& c, double r) {
  const double H = c.support;
  switch (k) {
    case Kernel::cubic_spline: {
      double q = 2.0 * r / H;
      if (q < 1.0) return c.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
      if (q < 2.0) return c.norm * 0.25 * std::pow(2.0 - q, 3);
      return 0.0;
    }
    case Kernel::wendland_c2: {
      double q = r / H;
      return q < 1.0 ? c.norm * std::pow(1.0 - q, 4) * (1.0 + 4.0 * q) : 0.0;
    }
    case Kernel::muller2003:
      return r < H ? c.norm * std::pow(H * H - r * r, 3) : 0.0;
  }
  return 0.0;
}

double kernel_dw(Kernel k, const KernelConstants& c, double r) {
  const double H = c.support;
  switch (k) {
    case Kernel::cubic_spline: {
      double q = 2.0 * r / H;
      if (q < 1.0) return c.grad_norm * (-3.0 * q + 2.25 * q * q);
      if (q < 2.0) return c.grad_norm * (-0.75 * (2.0 - q) * (2.0 - q));
      return 0.0;
    }
    case Kernel::wendland_c2: {
      double q = r / H;
      return q < 1.0 ? c.grad_norm * (-20.0 * q * std::pow(1.0 - q, 3)) : 0.0;
    }
    case Kernel::muller2003:
      return r < H ? -c.grad_norm * (H - r) * (H - r) : 0.0;
  }
  return 0.0;
}

double kernel_lap_visc(const KernelConstants& c, double r) { return r < c.support ? c.lap_norm * (c.support - r) : 0.0; }

double lattice_kernel_sum(Kernel k, const KernelConstants& c, int d, double dx) {
  int n = static_cast<int>(std::ceil(c.support / dx)) + 1;
  double sum = 0.0;
  for (int z = (d == 3 ? -n : 0); z <= (d == 3 ? n : 0); ++z)
    for (int y = -n; y <= n; ++y)
      for (int x = -n; x <= n; ++x) sum += kernel_w(k, c, dx * std::sqrt(double(x * x + y * y + z * z)));
  return sum;
}

}  // namespace vksph
