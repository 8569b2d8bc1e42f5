// The scene-level DEM driver: auto stiffness and auto dt from the scene, a stiff head-on
// collision at 30 m/s that neither tunnels nor produces NaN, a user dt above the critical step
// refused unless allowed, and an auto stiffness without any speed scale refused.
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/dem_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace iw {
namespace {

const char* kHeadOn = R"(
title = "two rocks head on at 30 m/s"
[dem]
stiffness = "auto"
max_overlap = 0.01
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
mu = 0.8
[[dem.discs]]
position = [-0.5, 0.0]
velocity = [30.0, 0.0]
radius = 0.1
[[dem.discs]]
position = [0.5, 0.0]
velocity = [-30.0, 0.0]
radius = 0.1
[analysis.transient]
duration = 0.05
)";

TEST(dem_analysis, StiffHeadOnAt30MpsWithAutoStiffnessNeitherTunnelsNorBlowsUp) {
  const Scene scene = load_scene_text(kHeadOn, "head_on.toml");
  DemAnalysis analysis(scene, scene.dem.discs);
  // Auto stiffness from the largest initial speed: k = rho pi t v^2 / f^2.
  const double k_expected = 2600 * M_PI * 1.0 * 30.0 * 30.0 / (0.01 * 0.01);
  const DemRunResult r = analysis.run(nullptr);
  EXPECT_NEAR(r.normal_stiffness, k_expected, 1e-9 * k_expected);
  EXPECT_NEAR(r.dt, 0.2 * r.dt_critical, 1e-15);
  const Discs& d = analysis.system().discs();
  ASSERT_EQ(d.size(), 2u);
  // No tunnelling: the discs bounced back and are apart, in their original order.
  EXPECT_LT(d.x[0], d.x[1]);
  EXPECT_LT(d.vx[0], 0.0);
  EXPECT_GT(d.vx[1], 0.0);
  // At the default dt (0.2 of the critical step, ~10 steps per contact) the restitution is
  // within a few per cent (docs/validation.md, "Restitution at the user's step"); this case is
  // about stability.
  EXPECT_NEAR((d.vx[1] - d.vx[0]) / 60.0, 0.5, 0.05);
  EXPECT_TRUE(std::isfinite(d.x[0] + d.x[1] + d.vx[0] + d.vx[1]));
  EXPECT_LT(r.max_relative_energy_error, 0.02);
}

TEST(dem_analysis, OneRockAgainstALineAtTheDefaultsKeepsItsLedger) {
  // A rock at 5 m/s, 30 degrees off the normal of a line, every setting at its default. The
  // ledger booked each dashpot's work whole at the evaluation, half a step before the kinetic
  // energy holds it: at the touch the dashpot's force jumps to c v, and the ledger showed
  // 2 zeta omega dt = 16 % of the energy in motion for one step, so the run stopped with
  // "energy was created" (5.9 %). Booked by the trapezoid rule it follows the kinetic energy:
  // measured 0.79 %. Bound: the 2 % the other DEM runs keep.
  const Scene scene = load_scene_file(std::string(IW_SOURCE_DIR) + "/tests/scenes/rock_on_line.toml");
  DemAnalysis analysis(scene, scene.dem.discs);
  const DemRunResult r = analysis.run(nullptr);
  EXPECT_FALSE(r.cancelled);
  EXPECT_GE(r.time_reached, 0.03);
  EXPECT_LT(r.max_relative_energy_error, 0.02);
}

TEST(dem_analysis, UserDtAboveTheCriticalStepIsRefusedUnlessAllowed) {
  const std::vector<std::string> too_big = {"dem.dt=1e-3"};
  try {
    const Scene scene = load_scene_text(kHeadOn, "head_on.toml", too_big);
    DemAnalysis analysis(scene, scene.dem.discs);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("above the critical step"), std::string::npos) << e.what();
  }
  // Allowed, the run starts, and the stability watch stops it once the ledger shows energy
  // created, naming the step and the critical step.
  const Scene scene =
      load_scene_text(kHeadOn, "head_on.toml", {"dem.dt=1e-3", "dem.allow_unstable=true"});
  DemAnalysis analysis(scene, scene.dem.discs);
  try {
    analysis.run(nullptr);
    FAIL() << "the unstable run was not stopped";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("energy was created"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("critical"), std::string::npos) << e.what();
  }
}

TEST(dem_analysis, AutoStiffnessWithoutAnySpeedScaleIsRefused) {
  const std::vector<std::string> at_rest = {"dem.discs[0].velocity=[0.0, 0.0]",
                                            "dem.discs[1].velocity=[0.0, 0.0]"};
  const Scene scene = load_scene_text(kHeadOn, "head_on.toml", at_rest);
  EXPECT_THROW(DemAnalysis(scene, scene.dem.discs), InputError);
}

}  // namespace
}  // namespace iw
