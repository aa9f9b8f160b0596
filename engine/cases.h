// Validation cases: metrics computed from a run directory against reference data
// (DESIGN.md §3.4). Reused by the tests, `vksph study` and the README's tables.
#pragma once

#include <string>
#include <vector>

namespace vksph::cases {

struct FrontPoint {
  double T_ref, Z, T_sim;  // Martin & Moyce T at front position Z, and ours
};

struct DamBreakFront {
  double rms_error = 0;            // RMS of (T_sim - T_ref) / T_ref over the points
  std::vector<FrontPoint> points;  // Z in [1.3, 3.7] of the a = 2.25 in, n^2 = 2 series
  std::vector<std::pair<double, double>> curve;  // (T, Z) of the run, one per frame
};

// Front = x of the 0.2 % most advanced particle from the back wall at x = wall_x; Z = front/a,
// T = t sqrt(2 g / a). reference_csv: dambreak2d_martin_moyce1952_surge_front.csv.
DamBreakFront dam_break_front(const std::string& run_dir, double column_width, double wall_x, double g,
                              const std::string& reference_csv);

struct Hydrostatic {
  double mean_error = 0;      // mean |p - rho0 g depth| / (rho0 g H) below the top fifth
  double l2_error = 0;        // relative L2 error of p against rho0 g depth (same particles)
  double max_speed = 0;       // at the last frame
  double surface_drift = 0;   // free-surface height change from frame 0 [m]
  double height = 0;          // H at the last frame [m]
};

// At the last frame of the run; the free surface is the highest particle + dx/2.
Hydrostatic hydrostatic(const std::string& run_dir, double rest_density, double g, double spacing, double floor_y);

}  // namespace vksph::cases
