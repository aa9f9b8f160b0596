// engine/surface with anisotropic kernels (Yu & Turk 2013): the GPU's smoothed centres and G
// against a brute-force double-precision oracle on random clouds (0 and 1 particles, odd sizes,
// everything in one cell, negative coordinates, isolated particles), the field against the
// oracle's sum, and meshes: a jittered slab's top flatter than the isotropic one's, a sphere
// still one closed surface of the same volume.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "engine/surface/surface.h"
#include "tests/support/gpu_test.h"

using namespace vksph;
using vksph::test::GpuTest;

namespace {

constexpr double kSpacing = 0.01;

surface::Parameters aniso_params() {
  surface::Parameters p;
  p.spacing = kSpacing;
  p.kernel = surface::Kernel::anisotropic;
  return p;
}

// ---- oracle (double precision, brute force over every pair) --------------------------------
struct Shape {
  std::array<double, 3> centre{};
  double reach = 0;
  std::array<double, 9> g{};  // row-major, symmetric
  double det = 0;
  bool near_threshold = false;  // a neighbour at r_c within float rounding while N is at N_eps
};

// Cyclic Jacobi to convergence: a = v diag(e) v^T, v's columns the eigenvectors.
void jacobi(std::array<double, 9>& a, std::array<double, 9>& v) {
  v = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = a[1] * a[1] + a[2] * a[2] + a[5] * a[5], diag = a[0] * a[0] + a[4] * a[4] + a[8] * a[8];
    if (off <= 1e-32 * diag || off == 0) return;
    for (auto [p, q] : {std::pair{0, 1}, {0, 2}, {1, 2}}) {
      double apq = a[3 * p + q];
      if (apq == 0) continue;
      double theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
      double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
      double c = 1 / std::sqrt(t * t + 1), s = t * c;
      // a <- J^T a J, v <- v J with J_pp = J_qq = c, J_pq = s, J_qp = -s
      std::array<double, 9> j{1, 0, 0, 0, 1, 0, 0, 0, 1};
      j[3 * p + p] = c, j[3 * q + q] = c, j[3 * p + q] = s, j[3 * q + p] = -s;
      std::array<double, 9> ja{}, r{}, vr{};
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
          for (int m = 0; m < 3; ++m) ja[3 * i + k] += j[3 * m + i] * a[3 * m + k];
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
          for (int m = 0; m < 3; ++m) {
            r[3 * i + k] += ja[3 * i + m] * j[3 * m + k];
            vr[3 * i + k] += v[3 * i + m] * j[3 * m + k];
          }
      a = r;
      v = vr;
    }
  }
}

std::vector<Shape> oracle_shapes(const std::vector<double>& x, const surface::Parameters& p) {
  const auto& an = p.anisotropy;
  const double r = p.support * p.spacing, rc = an.radius * r, h_inv = 2.0 / r;
  const size_t n = x.size() / 3;
  std::vector<Shape> out(n);
  for (size_t i = 0; i < n; ++i) {
    double sw = 0, sd[3] = {0, 0, 0}, sdd[9] = {};
    uint32_t count = 0;
    bool edge = false;
    for (size_t j = 0; j < n; ++j) {
      double d[3] = {x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]};
      double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (std::abs(dist - rc) < 1e-5 * rc) edge = true;
      if (dist >= rc) continue;
      if (j != i) ++count;
      double w = 1 - std::pow(dist / rc, 3);
      sw += w;
      for (int a = 0; a < 3; ++a) {
        sd[a] += w * d[a] / rc;
        for (int b = 0; b < 3; ++b) sdd[3 * a + b] += w * d[a] * d[b] / (rc * rc);
      }
    }
    Shape& s = out[i];
    double mean[3];
    for (int a = 0; a < 3; ++a) mean[a] = sd[a] / sw;
    std::array<double, 9> c{};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c[3 * a + b] = sdd[3 * a + b] / sw - mean[a] * mean[b];
    for (int a = 0; a < 3; ++a) s.centre[a] = x[3 * i + a] + an.lambda * rc * mean[a];
    std::array<double, 3> sigma{an.kn, an.kn, an.kn};
    std::array<double, 9> v{1, 0, 0, 0, 1, 0, 0, 0, 1};
    s.near_threshold = edge && (count == an.min_neighbours || count == an.min_neighbours + 1);
    if (count > an.min_neighbours) {
      std::array<double, 9> a = c;
      jacobi(a, v);
      std::array<double, 3> ev{std::max(a[0], 0.0), std::max(a[4], 0.0), std::max(a[8], 0.0)};
      double s1 = *std::max_element(ev.begin(), ev.end());
      if (s1 > 1e-12) {
        double top = 0;
        for (int k = 0; k < 3; ++k) {
          sigma[k] = an.ks / surface::kFullNeighbourhoodVariance * std::max(ev[k], s1 / an.kr);
          top = std::max(top, sigma[k]);
        }
        if (top > an.max_axis)
          for (double& sk : sigma) sk *= an.max_axis / top;
      }
    }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double g = 0;
        for (int k = 0; k < 3; ++k) g += v[3 * a + k] * (h_inv / sigma[k]) * v[3 * b + k];
        s.g[3 * a + b] = g;
      }
    s.det = h_inv * h_inv * h_inv / (sigma[0] * sigma[1] * sigma[2]);
    s.reach = r * std::max({sigma[0], sigma[1], sigma[2]});
  }
  return out;
}

double unit_spline(double q) {
  if (q < 1) return (1 - 1.5 * q * q + 0.75 * q * q * q) / M_PI;
  if (q < 2) return 0.25 * std::pow(2 - q, 3) / M_PI;
  return 0;
}

double oracle_field(const std::vector<Shape>& shapes, const std::array<double, 3>& pt, double volume) {
  double f = 0;
  for (const auto& s : shapes) {
    double d[3] = {pt[0] - s.centre[0], pt[1] - s.centre[1], pt[2] - s.centre[2]}, q2 = 0;
    for (int a = 0; a < 3; ++a) {
      double u = s.g[3 * a] * d[0] + s.g[3 * a + 1] * d[1] + s.g[3 * a + 2] * d[2];
      q2 += u * u;
    }
    f += volume * s.det * unit_spline(std::sqrt(q2));
  }
  return f;
}

// A dense jittered blob, a sparse scatter around it, optionally shifted.
std::vector<double> cloud(size_t n, uint32_t seed, std::array<double, 3> at, double extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> p;
  for (size_t i = 0; i < n; ++i) {
    double s = i % 5 == 4 ? 3 * extent : extent;  // every fifth particle sparse
    for (int a = 0; a < 3; ++a) p.push_back(at[a] + s * (u(rng) - 0.5));
  }
  return p;
}

std::vector<double> jittered_box(std::array<int, 3> n, double jitter, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * kSpacing, jitter * kSpacing);
  std::vector<double> p;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        p.push_back((i + 0.5) * kSpacing + u(rng));
        p.push_back((j + 0.5) * kSpacing + u(rng));
        p.push_back((k + 0.5) * kSpacing + u(rng));
      }
  return p;
}

std::vector<double> lattice_ball(std::array<double, 3> c, double R) {
  std::vector<double> p;
  int n = int(std::ceil(R / kSpacing)) + 1;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        double x = i * kSpacing, y = j * kSpacing, z = k * kSpacing;
        if (x * x + y * y + z * z <= R * R) p.insert(p.end(), {c[0] + x, c[1] + y, c[2] + z});
      }
  return p;
}

// Heights (in spacings) of the upward-facing vertices over the middle of a slab.
std::vector<double> top_heights(const surface::Mesh& m, double lo, double hi) {
  std::vector<double> top;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    double x = m.points[3 * v] / kSpacing, z = m.points[3 * v + 2] / kSpacing;
    if (m.normals[3 * v + 1] > 0.5 && x > lo && x < hi && z > lo && z < hi) top.push_back(m.points[3 * v + 1] / kSpacing);
  }
  return top;
}

double rms_about_mean(const std::vector<double>& v) {
  double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size(), s = 0;
  for (double y : v) s += (y - mean) * (y - mean);
  return std::sqrt(s / v.size());
}

}  // namespace

class SurfaceAnisotropic : public GpuTest {};

TEST_F(SurfaceAnisotropic, KernelsAndFieldMatchBruteForceDoubleOracle) {
  struct Case { const char* name; std::vector<double> pts; };
  std::vector<Case> cases;
  cases.push_back({"empty", {}});
  cases.push_back({"one particle", {0.013, -0.021, 0.5}});
  cases.push_back({"seven particles", cloud(7, 1, {0.1, 0.2, 0.3}, 2 * kSpacing)});
  cases.push_back({"777 particles", cloud(777, 2, {0.05, 0.0, 0.02}, 9 * kSpacing)});
  cases.push_back({"40 in one cell", cloud(40, 3, {0.105, 0.105, 0.105}, 1.5 * kSpacing)});
  cases.push_back({"negative coordinates", cloud(501, 4, {-1.3, -0.7, -2.1}, 8 * kSpacing)});
  {
    // two blobs 1.5 m apart: the box of cells exceeds 4 N, cells are hashed (and collide)
    auto a = cloud(300, 5, {0.0, 0.0, 0.0}, 6 * kSpacing), b = cloud(300, 6, {1.5, -1.5, 1.5}, 6 * kSpacing);
    a.insert(a.end(), b.begin(), b.end());
    cases.push_back({"hashed cells", a});
  }
  auto p = aniso_params();
  p.anisotropy.lambda = 0.9;  // centre smoothing on: the oracle checks the smoothed centres
  surface::Reconstructor rec(ctx(), p);
  rec.keep_kernels(true);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    auto m = rec.reconstruct(c.pts);
    const size_t n = c.pts.size() / 3;
    const auto& k = rec.last_kernels();
    ASSERT_EQ(k.centres.size(), n * 4);
    ASSERT_EQ(k.g.size(), n * 8);
    auto want = oracle_shapes(c.pts, p);
    double g_err = 0, det_err = 0, centre_err = 0, reach_err = 0;
    size_t aniso = 0;
    for (size_t i = 0; i < n; ++i) {
      if (want[i].near_threshold) continue;
      const float* g = &k.g[8 * i];
      const double got[9] = {g[0], g[4], g[5], g[4], g[1], g[6], g[5], g[6], g[2]};
      double num = 0, den = 0;
      for (int e = 0; e < 9; ++e) {
        num += std::pow(got[e] - want[i].g[e], 2);
        den += std::pow(want[i].g[e], 2);
      }
      g_err = std::max(g_err, std::sqrt(num / den));
      det_err = std::max(det_err, std::abs(g[3] / want[i].det - 1));
      for (int a = 0; a < 3; ++a) centre_err = std::max(centre_err, std::abs(k.centres[4 * i + a] - want[i].centre[a]));
      reach_err = std::max(reach_err, std::abs(k.centres[4 * i + 3] / want[i].reach - 1));
      aniso += std::abs(want[i].g[0] - want[i].g[4]) > 1e-3 * want[i].g[0];
    }
    // the field at band points, including the oracle's own reach
    const auto& band = rec.last_band();
    auto field = rec.last_field();
    double f_err = 0, f_max = 0;
    size_t sampled = 0;
    for (size_t b = 0; b < band.bricks.size(); b += 1 + band.bricks.size() / 40)
      for (uint32_t l = 0; l < 512; l += 7) {
        std::array<double, 3> pt = {band.origin[0] + band.cell * (band.bricks[b][0] * 8 + (l & 7)),
                                    band.origin[1] + band.cell * (band.bricks[b][1] * 8 + ((l >> 3) & 7)),
                                    band.origin[2] + band.cell * (band.bricks[b][2] * 8 + (l >> 6))};
        double f = oracle_field(want, pt, std::pow(kSpacing, 3));
        f_err = std::max(f_err, std::abs(f - field[b * 512 + l]));
        f_max = std::max(f_max, f);
        ++sampled;
      }
    std::printf("%-22s N = %4zu (%zu anisotropic): max rel err G %.2e, det %.2e, reach %.2e, centre %.2e dx; "
                "field max err %.2e (max %.3f, %zu points, reach %.2f dx)\n",
                c.name, n, aniso, g_err, det_err, reach_err, centre_err / kSpacing, f_err, f_max, sampled,
                rec.stats().reach / kSpacing);
    EXPECT_LT(g_err, 1e-3);
    EXPECT_LT(det_err, 3e-3);
    EXPECT_LT(reach_err, 1e-3);
    EXPECT_LT(centre_err, 1e-4 * kSpacing);
    EXPECT_LT(f_err, 2e-3 * std::max(1.0, f_max));
    if (n == 0) EXPECT_EQ(m.triangle_count(), 0u);
  }
}

TEST_F(SurfaceAnisotropic, JitteredSlabTopIsFlatterThanIsotropic) {
  auto pts = jittered_box({40, 10, 40}, 0.25, 5);
  // isotropic, anisotropic, anisotropic with Yu & Turk's centre smoothing (lambda 0.9)
  double rms[3];
  for (int k = 0; k < 3; ++k) {
    auto p = aniso_params();
    if (k == 0) p.kernel = surface::Kernel::isotropic;
    if (k == 2) p.anisotropy.lambda = 0.9;
    surface::Reconstructor rec(ctx(), p);
    auto m = rec.reconstruct(pts);
    auto rep = surface::analyse(m);
    EXPECT_TRUE(rep.closed());
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.euler, 2);
    auto top = top_heights(m, 10, 30);
    ASSERT_GT(top.size(), 200u);
    rms[k] = rms_about_mean(top);
    double mean = std::accumulate(top.begin(), top.end(), 0.0) / top.size();
    auto [lo, hi] = std::minmax_element(top.begin(), top.end());
    std::printf("%s (lambda %.1f): jittered slab top (particles to 9.5 dx): %zu vertices, height RMS %.4f dx, "
                "range %.4f dx, mean %.3f dx; %llu triangles, %.0f ms\n", surface::kernel_name(p.kernel),
                p.anisotropy.lambda, top.size(), rms[k], *hi - *lo, mean, (unsigned long long)rep.triangles,
                rec.stats().total_ms);
  }
  EXPECT_LT(rms[1], 0.6 * rms[0]) << "anisotropic kernels flatten the free surface";
  EXPECT_LT(rms[2], 0.6 * rms[0]);
}

TEST_F(SurfaceAnisotropic, SphereIsOneClosedSurfaceOfTheFluidsVolume) {
  const double R = 20 * kSpacing;
  auto pts = lattice_ball({0.1, -0.2, 0.3}, R);
  const size_t n = pts.size() / 3;
  const double fluid_volume = n * std::pow(kSpacing, 3);
  const double Req = std::cbrt(3 * fluid_volume / (4 * M_PI));
  for (double lambda : {0.0, 0.9}) {
    SCOPED_TRACE(lambda);
    auto p = aniso_params();
    p.anisotropy.lambda = lambda;
    surface::Reconstructor rec(ctx(), p);
    rec.set_timing(lambda == 0.0);
    auto m = rec.reconstruct(pts);
    for (const auto& [pass, ms] : rec.stats().pass_ms) std::printf("  %-34s %8.2f ms\n", pass.c_str(), ms);
    auto rep = surface::analyse(m);
    EXPECT_TRUE(rep.closed()) << rep.boundary_edges << " boundary, " << rep.nonmanifold_edges << " non-manifold, "
                              << rep.misoriented_edges << " misoriented edges";
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.euler, 2);
    double max_dev = 0, mean_dev = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      double len = std::hypot(m.points[3 * v] - 0.1, m.points[3 * v + 1] + 0.2, m.points[3 * v + 2] - 0.3);
      max_dev = std::max(max_dev, std::abs(len - Req));
      mean_dev += (len - Req) / m.vertex_count();
    }
    std::printf("anisotropic (lambda %.1f) sphere R = 20 dx, %zu particles: %llu triangles, volume %.4f of the "
                "fluid's, max |r - Req| %.3f dx, mean %.3f dx; reach %.2f dx, %llu bricks, %.0f ms\n", lambda, n,
                (unsigned long long)rep.triangles, rep.volume / fluid_volume, max_dev / kSpacing, mean_dev / kSpacing,
                rec.stats().reach / kSpacing, (unsigned long long)rec.stats().bricks, rec.stats().total_ms);
    if (lambda == 0.0) {
      EXPECT_NEAR(rep.volume / fluid_volume, 1.0, 0.03);
      EXPECT_LT(max_dev, 0.6 * kSpacing);
    } else {
      EXPECT_NEAR(rep.volume / fluid_volume, 0.88, 0.03) << "Laplacian smoothing of the centres shrinks the ball";
    }
  }
}
