#include "engine/cases.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/pvd.h"
#include "io/vtu.h"

namespace vksph::cases {
namespace {

struct FrameRef {
  double time;
  std::string path;
};

std::vector<FrameRef> frames_of(const std::string& run_dir) {
  std::vector<FrameRef> out;
  for (const auto& e : io::PvdSeries::read_pvd(run_dir + "/particles.pvd"))
    out.push_back({e.time, run_dir + "/" + e.file});
  return out;
}

const io::PointArray& array_of(const io::Frame& f, const std::string& name) {
  for (const auto& a : f.arrays)
    if (a.name == name) return a;
  throw std::runtime_error("frame has no array " + name);
}

}  // namespace

DamBreakFront dam_break_front(const std::string& run_dir, double a, double wall_x, double g,
                              const std::string& reference_csv) {
  DamBreakFront r;
  for (const auto& fr : frames_of(run_dir)) {
    io::Frame f = io::read_vtu(fr.path);
    std::vector<double> x(f.count());
    for (size_t i = 0; i < f.count(); ++i) x[i] = f.points[3 * i] - wall_x;
    if (x.empty()) continue;
    size_t k = std::min(x.size() - 1, size_t(std::floor(0.998 * double(x.size()))));
    std::nth_element(x.begin(), x.begin() + long(k), x.end());
    r.curve.emplace_back(fr.time * std::sqrt(2 * g / a), x[k] / a);
  }
  std::ifstream in(reference_csv);
  if (!in) throw std::runtime_error(reference_csv + ": cannot read the reference data");
  std::string line;
  double sum = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("source", 0) == 0) continue;
    std::stringstream ss(line);
    std::string source, n2, tdef, T, Z;
    std::getline(ss, source, ',');
    std::getline(ss, n2, ',');
    std::getline(ss, tdef, ',');
    std::getline(ss, T, ',');
    std::getline(ss, Z, ',');
    if (source != "pysph_mm_a2.25in_n2=2") continue;
    double Tr = std::stod(T), Zr = std::stod(Z);
    if (Zr < 1.3 || Zr > 3.7) continue;
    // first time the run's front reaches Zr, linearly interpolated between frames
    double Ts = NAN;
    for (size_t i = 1; i < r.curve.size(); ++i)
      if (r.curve[i - 1].second < Zr && r.curve[i].second >= Zr) {
        auto [T0, Z0] = r.curve[i - 1];
        auto [T1, Z1] = r.curve[i];
        Ts = T0 + (T1 - T0) * (Zr - Z0) / (Z1 - Z0);
        break;
      }
    if (std::isnan(Ts)) throw std::runtime_error(run_dir + ": the front never reached Z = " + std::to_string(Zr));
    r.points.push_back({Tr, Zr, Ts});
    sum += std::pow((Ts - Tr) / Tr, 2);
  }
  if (r.points.empty()) throw std::runtime_error(reference_csv + ": no a = 2.25 in, n^2 = 2 points in Z [1.3, 3.7]");
  r.rms_error = std::sqrt(sum / double(r.points.size()));
  return r;
}

Hydrostatic hydrostatic(const std::string& run_dir, double rho0, double g, double dx, double floor_y) {
  auto frames = frames_of(run_dir);
  if (frames.empty()) throw std::runtime_error(run_dir + ": no frames");
  auto top_of = [&](const io::Frame& f) {
    double top = -INFINITY;
    for (size_t i = 0; i < f.count(); ++i) top = std::max(top, f.points[3 * i + 1]);
    return top + dx / 2;
  };
  io::Frame first = io::read_vtu(frames.front().path), last = io::read_vtu(frames.back().path);
  Hydrostatic h;
  double surface = top_of(last);
  h.height = surface - floor_y;
  h.surface_drift = surface - top_of(first);
  const auto& p = array_of(last, "pressure").real;
  const auto& v = array_of(last, "velocity").real;
  double sum = 0, num = 0, den = 0;
  size_t n = 0;
  for (size_t i = 0; i < last.count(); ++i) {
    double speed = std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
    h.max_speed = std::max(h.max_speed, speed);
    double depth = surface - last.points[3 * i + 1];
    if (depth < 0.2 * h.height) continue;  // below the top fifth only
    double want = rho0 * g * depth;
    sum += std::abs(p[i] - want);
    num += (p[i] - want) * (p[i] - want);
    den += want * want;
    ++n;
  }
  h.mean_error = n ? sum / n / (rho0 * g * h.height) : NAN;
  h.l2_error = den > 0 ? std::sqrt(num / den) : NAN;
  return h;
}

}  // namespace vksph::cases
