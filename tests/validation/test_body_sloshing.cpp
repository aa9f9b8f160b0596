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

TEST(Validation, SloshingTankOscillatesAtItsFirstNaturalMode) {
  const double g = 9.81, L = 0.5, h = 0.2, A = 0.004, wall = 0.04, gap = 0.01;
  const double k1 = kPi / L, w1 = std::sqrt(g * k1 * std::tanh(k1 * h)), T1 = 2 * kPi / w1;
  const double drive = 2 * T1, end = drive + 4.2 * T1;
  const std::string dir = test::temp_dir("validation_sloshing");
  {
    std::ofstream csv(dir + "/shake.csv");
    csv << "t, x, y\n";
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
      const double t = drive * i / n, s = std::sin(kPi * t / drive);
      char line[80];
      std::snprintf(line, sizeof line, "%.9g, %.9g, 0\n", t, A * std::sin(w1 * t) * s * s);
      csv << line;
    }
  }
  // domain [0, L + 2 wall + 2 gap]: the walls stand in it with a gap either side for the stroke
  const double x0 = gap + wall, x1 = x0 + L, X = x1 + wall + gap;
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", v);
    return std::string(b);
  };
  std::string walls;
  for (auto [name, lo] : {std::pair{"left", gap}, std::pair{"right", x1}})
    walls += std::string("[[body]]\nname = \"") + name + "\"\nmin = [" + num(lo) + ", 0.0]\nmax = [" + num(lo + wall) +
             ", 0.35]\nmotion = \"table\"\nfile = \"shake.csv\"\ncenter = [" + num(lo + wall / 2) + ", 0.2]\n";
  const double dx = h / 16, gl = x0 + 1.5 * dx, gr = x1 - 1.5 * dx;
  const std::string scene = dir + "/slosh.toml";
  std::ofstream(scene) << "[simulation]\ndimension = 2\nend_time = " << num(end) << "\n[fluid]\nspacing = " << num(dx)
                       << "\nspeed_of_sound = 10.0\nviscosity_model = \"artificial\"\nartificial_alpha = 0.01\n"
                       << "[[fluid.box]]\nmin = [" << num(x0) << ", 0.0]\nmax = [" << num(x1) << ", " << num(h)
                       << "]\n[domain]\nmin = [0.0, 0.0]\nmax = [" << num(X) << ", 0.4]\n[output]\nevery = 0.5\n"
                       << walls << "[[probe]]\nname = \"left\"\nkind = \"height\"\nposition = [" << num(gl)
                       << ", 0.1]\nevery = 0.01\n[[probe]]\nname = \"right\"\nkind = \"height\"\nposition = ["
                       << num(gr) << ", 0.1]\nevery = 0.01\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto r = test::run_cli("run " + scene + " -o " + dir + "/run --quiet");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, 0) << r.output;
  auto rows = test::read_csv_rows(dir + "/run/probes.csv");
  ASSERT_GT(rows.size(), 100u);
  ASSERT_EQ(rows[0].size(), 3u);
  // the antisymmetric elevation, free part (after the drive), its mean removed
  std::vector<double> t, eta;
  double peak_driven = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][1] == "nan" || rows[i][2] == "nan") continue;
    const double ti = std::stod(rows[i][0]), e = 0.5 * (std::stod(rows[i][1]) - std::stod(rows[i][2]));
    if (ti <= drive) peak_driven = std::max(peak_driven, std::abs(e));
    else t.push_back(ti), eta.push_back(e);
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
  // linear theory's amplitude for this drive (printed, not asserted: the bound of the issue is the
  // mode's period): the odd modes a_n cos(k_n x), k_n = n pi / L, of the surface in the tank's frame
  // obey a_n'' + w_n^2 a_n = 4 w_n^2 / (g L k_n^2) X'' (the dynamic condition with the potential X'' x
  // projected on cos k_n x); RK4, X'' by central differences of the drive; the gauges'
  // antisymmetric part is sum_n a_n cos(k_n (gl - x0)).
  double linear = 0;
  {
    auto X = [&](double tt) {
      if (tt <= 0 || tt >= drive) return 0.0;
      const double sn = std::sin(kPi * tt / drive);
      return A * std::sin(w1 * tt) * sn * sn;
    };
    auto Xdd = [&](double tt) {
      const double e = 1e-4;
      return (X(tt + e) - 2 * X(tt) + X(tt - e)) / (e * e);
    };
    const int modes = 3;
    double a[modes] = {0, 0, 0}, b[modes] = {0, 0, 0}, kn[modes], wn[modes], cn[modes];
    for (int m = 0; m < modes; ++m) {
      kn[m] = (2 * m + 1) * kPi / L;
      wn[m] = std::sqrt(g * kn[m] * std::tanh(kn[m] * h));
      cn[m] = 4 * wn[m] * wn[m] / (g * L * kn[m] * kn[m]);
    }
    const double step = 1e-4;
    for (double tt = 0; tt < end; tt += step) {
      for (int m = 0; m < modes; ++m) {  // RK4 on (a, b = a')
        auto f = [&](double ti, double ai) { return cn[m] * Xdd(ti) - wn[m] * wn[m] * ai; };
        const double k1a = b[m], k1b = f(tt, a[m]);
        const double k2a = b[m] + 0.5 * step * k1b, k2b = f(tt + 0.5 * step, a[m] + 0.5 * step * k1a);
        const double k3a = b[m] + 0.5 * step * k2b, k3b = f(tt + 0.5 * step, a[m] + 0.5 * step * k2a);
        const double k4a = b[m] + step * k3b, k4b = f(tt + step, a[m] + step * k3a);
        a[m] += step / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
        b[m] += step / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
      }
      if (tt > drive) {
        double e = 0;
        for (int m = 0; m < modes; ++m) e += a[m] * std::cos(kn[m] * (gl - x0));
        linear = std::max(linear, std::abs(e));
      }
    }
  }
  std::printf("sloshing: linear theory's free antisymmetric amplitude at the gauges %.1f mm\n", linear * 1e3);
  std::printf("sloshing: L %.2f m, h %.2f m, A %.1f mm: T1 = %.4f s (w1 %.3f rad/s); free period %.4f s over %zu "
              "periods (%+.1f %%), antisymmetric amplitude %.1f mm (driven peak %.1f mm), wall %.0f s\n",
              L, h, A * 1e3, T1, w1, T, up.size() - 1, 100 * (T / T1 - 1), amplitude * 1e3, peak_driven * 1e3, wall_s);
  EXPECT_GT(amplitude, 0.25 * A) << "the surface responds (driven at resonance it grows past A)";
  EXPECT_NEAR(T, T1, 0.10 * T1) << "the first natural mode's period";
}

}  // namespace
}  // namespace vksph
