// Multi-rate FE-DEM stepping (docs/design.md, "FE-DEM coupling"): the FE at DT = n dt, the discs
// at dt inside it. One rock (r = 0.15 m, 2600 kg/m3, 5 m/s) strikes the paper's impact wall
// (5.2 geometry, 240 T3, E = 30 GPa) at mid-height; the wall's critical node (the highest peak
// von Mises) is a base corner, which the two base corners share within round-off.
// Reference: the lockstep run (n = 1) at the same DEM step. The staggered interface predicts the
// wall's path over DT, an error second order in DT: on the pinballs' polyline (the default
// surface) the peak von Mises at the critical node moved by +0.49 % at n = 2 and +1.70 % at
// n = 4, the interface limit dem.safety x 2 sqrt(m_node / k_n) (a ratio of 3.5 for twice the
// DT). Tolerances: 1 % at n = 2, 2 % at the limit. Above the limit the staggered contact on the
// lightest node creates energy and the run is stopped.
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace iw {
namespace {

#ifndef IW_SOURCE_SAMPLES
#define IW_SOURCE_SAMPLES "samples"
#endif
// samples/one_rock.toml, cut to 0.015 s (the peak comes at about 0.01 s).
Scene one_rock() {
  return load_scene_file(std::string(IW_SOURCE_SAMPLES) + "/one_rock.toml",
                         {"analysis.transient.duration=0.015"});
}

struct Outcome {
  double peak = 0.0, energy_error = 0.0;
};

Outcome run(const Scene& base, const FeMesh& mesh, double dt, int n) {
  Scene s = base;
  s.transient.dt = n * dt;
  s.coupling.substeps = n;
  CoupledAnalysis a(s, mesh, s.dem.discs);
  const CoupledRunResult r = a.run(nullptr);
  EXPECT_EQ(r.substeps, n);
  return {r.critical.at(0).max_von_mises, r.max_relative_energy_error};
}

TEST(multirate, WithinTheInterfaceLimitKeepsTheCriticalPeakWithinOnePercent) {
  const Scene base = one_rock();
  const FeMesh mesh = mesh_scene_body(base);
  // dt0: the DEM's own step (dem.safety x its critical step, the rock on the lightest node);
  // the interface limit on DT is dem.safety x the staggered limit.
  double dt0 = 0.0, limit = 0.0;
  {
    Scene probe = base;
    probe.transient.dt = 1.0e-3;
    CoupledAnalysis a(probe, mesh, probe.dem.discs);
    dt0 = a.dem().system().parameters().dt;
    limit = base.dem.safety * a.staggered_limit();
  }
  ASSERT_GT(dt0, 0.0);
  ASSERT_LE(dt0, limit * (1.0 + 1e-9)) << "the DEM step alone is already above the limit";
  // A DEM step four times finer than its own, the FE at up to the limit.
  const double dt = 0.25 * dt0;
  const Outcome one = run(base, mesh, dt, 1);
  ASSERT_GT(one.peak, 1e6) << "the rock did not load the wall";
  for (int n : {2, 4}) {
    ASSERT_LE(n * dt, limit * (1.0 + 1e-9));
    const Outcome multi = run(base, mesh, dt, n);
    std::printf("n = %d: peak %.4f MPa (n = 1: %.4f), energy error %.3g\n", n, multi.peak / 1e6,
                one.peak / 1e6, multi.energy_error);
    EXPECT_NEAR(multi.peak / one.peak, 1.0, n == 2 ? 0.01 : 0.02)
        << "n = " << n << ": " << multi.peak / 1e6 << " MPa against " << one.peak / 1e6 << " MPa";
    EXPECT_LT(multi.energy_error, 0.01) << "n = " << n;
  }
  // Four times the limit: the staggered contact on the lightest node creates energy, and the
  // energy watch stops the run.
  Scene over = base;
  over.transient.dt = 16 * dt;
  over.coupling.substeps = 16;
  CoupledAnalysis a(over, mesh, over.dem.discs);
  EXPECT_THROW((void)a.run(nullptr), SolverError);
}

}  // namespace
}  // namespace iw
