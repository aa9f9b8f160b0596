// engine/probes: SPH interpolation at probe points against an analytic hydrostatic field.
#include <gtest/gtest.h>

#include "engine/model.h"
#include "engine/particles.h"
#include "engine/probes.h"

using namespace vksph;

TEST(Probes, PressureAndHeightOfAnAnalyticHydrostaticColumn) {
  Scene s;
  s.source = "probe-test";
  s.simulation.dimension = 2;
  s.fluid.spacing = 0.01;
  s.domain.min = {0, 0, 0};
  s.domain.max = {0.5, 0.6, 0};
  FluidBox b;
  b.min = {0, 0, 0};
  b.max = {0.5, 0.4, 0};
  s.fluid.boxes.push_back(b);
  s.probes = {{"p_deep", ProbeKind::pressure, {0.25, 0.1, 0}},
              {"p_shallow", ProbeKind::pressure, {0.25, 0.3, 0}},
              {"v", ProbeKind::velocity, {0.25, 0.2, 0}},
              {"surface", ProbeKind::height, {0.25, 0.0, 0}}};
  Model m = make_model(s);
  ParticleSet ps = make_fluid(m);
  io::Frame f;
  f.points.resize(3 * ps.size());
  io::PointArray vel{"velocity", 3, io::PointArray::Type::real, {}, {}}, rho{"density", 1, io::PointArray::Type::real, {}, {}},
      p{"pressure", 1, io::PointArray::Type::real, {}, {}};
  for (size_t i = 0; i < ps.size(); ++i) {
    for (int a = 0; a < 3; ++a) f.points[3 * i + a] = ps.position[i][a];
    vel.real.insert(vel.real.end(), {0.5, 0.0, 0.0});
    rho.real.push_back(1000.0);
    p.real.push_back(1000.0 * 9.81 * (0.4 - ps.position[i][1]));
  }
  f.arrays = {vel, rho, p};
  auto v = sample_probes(m, f);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[0], 1000 * 9.81 * 0.3, 0.01 * 1000 * 9.81 * 0.3);
  EXPECT_NEAR(v[1], 1000 * 9.81 * 0.1, 0.01 * 1000 * 9.81 * 0.1);
  EXPECT_NEAR(v[2], 0.5, 0.005);
  EXPECT_NEAR(v[3], 0.4, s.fluid.spacing) << "free-surface height";
}
