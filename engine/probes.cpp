#include "engine/probes.h"

#include <cmath>

namespace vksph {
namespace {

struct Sample {
  double shepard = 0, pressure = 0;
  Vec3 velocity{};
};

// sum_j (m / rho_j) f_j W(|x - x_j|) and the Shepard sum sum_j (m / rho_j) W.
Sample interpolate(const Model& m, const io::Frame& f, const Vec3& x) {
  const auto* rho = f.find("density");
  const auto* p = f.find("pressure");
  const auto* v = f.find("velocity");
  Sample s;
  const Kernel k = m.scene.simulation.kernel;
  for (size_t j = 0; j < f.count(); ++j) {
    double r2 = 0;
    for (int a = 0; a < 3; ++a) {
      double d = x[a] - f.points[3 * j + a];
      r2 += d * d;
    }
    if (r2 >= m.support * m.support) continue;
    double w = m.mass / rho->real[j] * kernel_w(k, m.kernel, std::sqrt(r2));
    s.shepard += w;
    s.pressure += w * p->real[j];
    for (int a = 0; a < 3; ++a) s.velocity[a] += w * v->real[3 * j + a];
  }
  return s;
}

}  // namespace

std::vector<double> sample_probes(const Model& m, const io::Frame& f) {
  std::vector<double> out;
  const Scene& sc = m.scene;
  Vec3 g = sc.simulation.gravity;
  double gl = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  Vec3 up = gl > 0 ? Vec3{-g[0] / gl, -g[1] / gl, -g[2] / gl} : Vec3{0, 1, 0};
  for (const auto& pr : sc.probes) {
    if (pr.kind == ProbeKind::height) {
      // March along the line from the domain's lowest to highest point; the surface is the last
      // sample whose Shepard sum (the fluid's volume fraction) is at least 1/2.
      double lo = INFINITY, hi = -INFINITY;
      for (int c = 0; c < 8; ++c) {
        Vec3 q{c & 1 ? sc.domain.max[0] : sc.domain.min[0], c & 2 ? sc.domain.max[1] : sc.domain.min[1],
               c & 4 ? sc.domain.max[2] : sc.domain.min[2]};
        double h = q[0] * up[0] + q[1] * up[1] + q[2] * up[2];
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
      double h0 = pr.position[0] * up[0] + pr.position[1] * up[1] + pr.position[2] * up[2];
      double step = m.spacing / 4, height = 0;
      for (double h = lo; h <= hi; h += step) {
        Vec3 x;
        for (int a = 0; a < 3; ++a) x[a] = pr.position[a] + (h - h0) * up[a];
        if (interpolate(m, f, x).shepard >= 0.5) height = h - lo + step / 2;
      }
      out.push_back(height);
      continue;
    }
    Sample s = interpolate(m, f, pr.position);
    if (pr.kind == ProbeKind::pressure) {
      out.push_back(s.shepard > 0 ? s.pressure / s.shepard : 0.0);
    } else {
      double v2 = 0;
      for (int a = 0; a < 3; ++a) v2 += s.velocity[a] * s.velocity[a];
      out.push_back(s.shepard > 0 ? std::sqrt(v2) / s.shepard : 0.0);
    }
  }
  return out;
}

}  // namespace vksph
