// Sloshing (issue 19): a 2D tank of length L = 0.5 m holding water h = 0.2 m deep is shaken
// horizontally at low amplitude (A = 4 mm) near its first natural frequency for two periods and then
// held still; the free surface goes on oscillating at the first mode, and its period at height
// gauges beside the two end walls must be T1 = 2 pi / w1 within 10 %, w1^2 = g k1 tanh(k1 h),
// k1 = pi / L (linear potential theory of a rectangular tank; Faltinsen & Timokha 2009, sec. 4.3),
// computed here. The tank's side walls are two [[body]]s moved by one `table` motion (the drive,
// written here); its floor is the domain's, which the walls slide along: under artificial viscosity
// without wall friction the floor is free-slip, so an inviscid fluid cannot tell a sliding floor
// from one at rest. The drive x(t) = A sin(w1 t) sin^2(pi t / 2 T1) over 0 <= t <= 2 T1 (zero
// displacement and velocity at its end). The gauges' antisymmetric part (left - right) / 2 removes the
// symmetric modes; the first antisymmetric mode above w1 (k3 = 3 pi / L) is at 2.02 w1, forced 9x
// weaker.
// A second test drives the same tank the same way (the same displacement amplitude A) at 0.6 w1, w1
// and 1.5 w1 and asks that the response (the largest antisymmetric elevation over the drive and half
// a period after it) peaks at w1, as linear theory's does for these drives (computed and asserted
// too, so the comparison is not empty). The two-period window keeps the drive's spectrum broad, so
// the peak is not sharp (linear theory 8.8, 14.0, 12.5 mm); with the same peak acceleration instead
// of the same displacement, linear theory itself peaks below w1 (21.7, 14.0, 5.6 mm at 0.7, 1, 1.5 w1)
// and the SPH tank follows it (18.2, 11.7, 4.2 mm).
// Affordable: spacing h/16 (L/40, 640 fluid particles), speed of sound 10 m/s (Mach < 0.02 for the
// sloshing speeds, ~0.1 m/s; hydrostatic compression 2 %), 2 T1 driven plus 4 free periods (about 2.5 minutes on lavapipe, two cores).
// Label validation.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "tests/support/gpu_test.h"

namespace vksph {
namespace {

constexpr double kPi = std::numbers::pi;

// The tank, its drive x(t) = A sin(w t) sin^2(pi t / drive) (0 <= t <= drive), gauges 1.5 dx from the walls.
struct Tank {
  double g = 9.81, L = 0.5, h = 0.2, A = 0.004, wall = 0.04, gap = 0.01;
  double k1 = kPi / L, w1 = std::sqrt(g * k1 * std::tanh(k1 * h)), T1 = 2 * kPi / w1;
  double x0 = gap + wall, x1 = x0 + L, X = x1 + wall + gap;  // walls in the domain with a gap for the stroke
  double dx = h / 16, gl = x0 + 1.5 * dx, gr = x1 - 1.5 * dx;
  double drive = 2 * T1;
  double displacement(double w, double t) const {
    if (t <= 0 || t >= drive) return 0.0;
    const double s = std::sin(kPi * t / drive);
    return A * std::sin(w * t) * s * s;
  }
};

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

struct Gauges {
  std::vector<double> t, eta;  // the antisymmetric elevation (left - right) / 2
  double wall_s = 0;
};

// Runs the tank driven at w to end (a gtest failure if the run or its probes fail).
void run_tank(const Tank& k, const std::string& name, double w, double end, Gauges& out) {
  const std::string dir = test::temp_dir(name);
  {
    std::ofstream csv(dir + "/shake.csv");
    csv << "t, x, y\n";
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
      const double t = k.drive * i / n;
      csv << num(t) << ", " << num(k.displacement(w, t)) << ", 0\n";
    }
  }
  std::string walls;
  for (auto [wname, lo] : {std::pair{"left", k.gap}, std::pair{"right", k.x1}})
    walls += std::string("[[body]]\nname = \"") + wname + "\"\nmin = [" + num(lo) + ", 0.0]\nmax = [" +
             num(lo + k.wall) + ", 0.35]\nmotion = \"table\"\nfile = \"shake.csv\"\ncenter = [" +
             num(lo + k.wall / 2) + ", 0.2]\n";
  const std::string scene = dir + "/slosh.toml";
  std::ofstream(scene) << "[simulation]\ndimension = 2\nend_time = " << num(end) << "\n[fluid]\nspacing = " << num(k.dx)
                       << "\nspeed_of_sound = 10.0\nviscosity_model = \"artificial\"\nartificial_alpha = 0.01\n"
                       << "[[fluid.box]]\nmin = [" << num(k.x0) << ", 0.0]\nmax = [" << num(k.x1) << ", " << num(k.h)
                       << "]\n[domain]\nmin = [0.0, 0.0]\nmax = [" << num(k.X) << ", 0.4]\n[output]\nevery = 0.5\n"
                       << walls << "[[probe]]\nname = \"left\"\nkind = \"height\"\nposition = [" << num(k.gl)
                       << ", 0.1]\nevery = 0.01\n[[probe]]\nname = \"right\"\nkind = \"height\"\nposition = ["
                       << num(k.gr) << ", 0.1]\nevery = 0.01\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto r = test::run_cli("run " + scene + " -o " + dir + "/run --quiet");
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, 0) << r.output;
  auto rows = test::read_csv_rows(dir + "/run/probes.csv");
  ASSERT_GT(rows.size(), 100u);
  ASSERT_EQ(rows[0].size(), 3u);
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][1] == "nan" || rows[i][2] == "nan") continue;
    out.t.push_back(std::stod(rows[i][0]));
    out.eta.push_back(0.5 * (std::stod(rows[i][1]) - std::stod(rows[i][2])));
  }
}

// Linear theory for the drive at w: the odd modes a_n cos(k_n x), k_n = n pi / L, of the surface in
// the tank's frame obey a_n'' + w_n^2 a_n = 4 w_n^2 / (g L k_n^2) X'' (the dynamic condition with the
// potential X'' x projected on cos k_n x); RK4, X'' by central differences. Returns the largest
// |sum_n a_n cos(k_n (gl - x0))| (the gauges' antisymmetric part) for from <= t <= end.
double linear_amplitude(const Tank& k, double w, double from, double end) {
  auto Xdd = [&](double t) {
    const double e = 1e-4;
    return (k.displacement(w, t + e) - 2 * k.displacement(w, t) + k.displacement(w, t - e)) / (e * e);
  };
  const int modes = 3;
  double a[modes] = {0, 0, 0}, b[modes] = {0, 0, 0}, kn[modes], wn[modes], cn[modes];
  for (int m = 0; m < modes; ++m) {
    kn[m] = (2 * m + 1) * kPi / k.L;
    wn[m] = std::sqrt(k.g * kn[m] * std::tanh(kn[m] * k.h));
    cn[m] = 4 * wn[m] * wn[m] / (k.g * k.L * kn[m] * kn[m]);
  }
  const double step = 1e-4;
  double out = 0;
  for (double t = 0; t < end; t += step) {
    for (int m = 0; m < modes; ++m) {  // RK4 on (a, b = a')
      auto f = [&](double ti, double ai) { return cn[m] * Xdd(ti) - wn[m] * wn[m] * ai; };
      const double k1a = b[m], k1b = f(t, a[m]);
      const double k2a = b[m] + 0.5 * step * k1b, k2b = f(t + 0.5 * step, a[m] + 0.5 * step * k1a);
      const double k3a = b[m] + 0.5 * step * k2b, k3b = f(t + 0.5 * step, a[m] + 0.5 * step * k2a);
      const double k4a = b[m] + step * k3b, k4b = f(t + step, a[m] + step * k3a);
      a[m] += step / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
      b[m] += step / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
    }
    if (t + step >= from) {
      double e = 0;
      for (int m = 0; m < modes; ++m) e += a[m] * std::cos(kn[m] * (k.gl - k.x0));
      out = std::max(out, std::abs(e));
    }
  }
  return out;
}

TEST(Validation, SloshingTankOscillatesAtItsFirstNaturalMode) {
  const Tank k;
  const double end = k.drive + 4.2 * k.T1;
  Gauges gg;
  ASSERT_NO_FATAL_FAILURE(run_tank(k, "validation_sloshing", k.w1, end, gg));
  // the free part (after the drive), its mean removed
  std::vector<double> t, eta;
  double peak_driven = 0;
  for (size_t i = 0; i < gg.t.size(); ++i) {
    if (gg.t[i] <= k.drive) peak_driven = std::max(peak_driven, std::abs(gg.eta[i]));
    else t.push_back(gg.t[i]), eta.push_back(gg.eta[i]);
  }
  ASSERT_GT(t.size(), 100u);
  double mean = 0;
  for (double e : eta) mean += e / eta.size();
  double amplitude = 0;
  std::vector<double> up;  // upward zero crossings, linearly interpolated
  for (size_t i = 1; i < eta.size(); ++i) {
    amplitude = std::max(amplitude, std::abs(eta[i] - mean));
    const double a = eta[i - 1] - mean, b = eta[i] - mean;
    if (a < 0 && b >= 0) up.push_back(t[i - 1] + (t[i] - t[i - 1]) * a / (a - b));
  }
  ASSERT_GE(up.size(), 3u) << "at least two free periods";
  const double T = (up.back() - up.front()) / double(up.size() - 1);
  const double linear = linear_amplitude(k, k.w1, k.drive, end);
  std::printf("sloshing: linear theory's free antisymmetric amplitude at the gauges %.1f mm\n", linear * 1e3);
  std::printf("sloshing: L %.2f m, h %.2f m, A %.1f mm: T1 = %.4f s (w1 %.3f rad/s); free period %.4f s over %zu "
              "periods (%+.1f %%), antisymmetric amplitude %.1f mm (driven peak %.1f mm), wall %.0f s\n",
              k.L, k.h, k.A * 1e3, k.T1, k.w1, T, up.size() - 1, 100 * (T / k.T1 - 1), amplitude * 1e3,
              peak_driven * 1e3, gg.wall_s);
  EXPECT_GT(amplitude, 0.25 * k.A) << "the surface responds (driven at resonance it grows past A)";
  EXPECT_NEAR(T, k.T1, 0.10 * k.T1) << "the first natural mode's period";
}

TEST(Validation, SloshingTankRespondsMostAtItsFirstNaturalFrequency) {
  const Tank k;
  const double end = k.drive + 0.5 * k.T1;
  const double ratios[] = {0.6, 1.0, 1.5};
  double response[3], linear[3];
  for (int i = 0; i < 3; ++i) linear[i] = linear_amplitude(k, ratios[i] * k.w1, 0, end);
  ASSERT_TRUE(linear[1] > linear[0] && linear[1] > linear[2]) << "the reference peaks at w1 for these drives";
  for (int i = 0; i < 3; ++i) {
    Gauges gg;
    ASSERT_NO_FATAL_FAILURE(run_tank(k, "validation_sloshing_w" + num(ratios[i]), ratios[i] * k.w1, end, gg));
    response[i] = 0;
    for (double e : gg.eta) response[i] = std::max(response[i], std::abs(e));
    std::printf("sloshing driven at %.1f w1: largest antisymmetric elevation %.1f mm (linear theory %.1f mm), "
                "wall %.0f s\n",
                ratios[i], response[i] * 1e3, linear[i] * 1e3, gg.wall_s);
  }
  EXPECT_GT(response[1], response[0]) << "more at w1 than at 0.6 w1";
  EXPECT_GT(response[1], response[2]) << "more at w1 than at 1.5 w1";
}

}  // namespace
}  // namespace vksph
