// The wall's ledger (docs/design.md, "FE-DEM coupling", "Interface solve"): the work the rocks
// do on the wall (the DEM's booking, force . pinball path) equals the work the wall receives (the
// FE's, averaged coupling load . du), relative to the wall's own energy (its largest kinetic +
// strain energy plus the largest work it had received). The bound is 1 %; the interface
// solve meets it to the solve's tolerance (measured 3e-6 on the paper's wall over 1.2 s, theta
// 0.6 and 1/2), so the tests hold 1e-3. The predicted interface (x_n + DT v_n) gives 1.3 % on
// the same scene, 9 times the work before the pinball dashpots were shared: either would fail.
// Cases with sustained contact: the pile of the paper's wall (the rocks reach the wall at about
// 0.69 s and rest against it), and a rock sliding down the battered face under gravity.
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace iw {
namespace {

#ifndef IW_SOURCE_SAMPLES
#define IW_SOURCE_SAMPLES "samples"
#endif

constexpr double kWallLedger = 1e-3;

CoupledRunResult run(const std::string& sample, const std::vector<std::string>& set) {
  const Scene s = load_scene_file(std::string(IW_SOURCE_SAMPLES) + "/" + sample, set);
  CoupledAnalysis a(s, mesh_scene_body(s), scene_discs(s));
  return a.run(nullptr);
}

void expect_closed(const CoupledRunResult& r, double min_work) {
  EXPECT_TRUE(r.interface_solved);
  EXPECT_GT(std::abs(r.transferred), min_work) << "the rocks did little work on the wall";
  EXPECT_LT(r.wall_relative_energy_error, kWallLedger)
      << "on " << r.transferred << " J, received " << r.received << " J";
  EXPECT_LT(r.wall_relative_energy_error_max, kWallLedger);
  EXPECT_EQ(r.interface.unconverged, 0);
}

class PaperWall : public ::testing::TestWithParam<double> {};

TEST_P(PaperWall, ThePileAgainstTheWallKeepsTheWallLedger) {
  const std::string theta = std::to_string(GetParam());
  const CoupledRunResult r =
      run("impact_wall.toml", {"analysis.transient.duration=1.1", "output.snapshots=[0.0]",
                               "analysis.transient.theta1=" + theta,
                               "analysis.transient.theta2=" + theta, "coupling.critical_nodes=0"});
  expect_closed(r, 0.0);
  EXPECT_GT(r.interface.solves, 30000) << "the rocks did not stay against the wall";
}

INSTANTIATE_TEST_SUITE_P(Theta, PaperWall, ::testing::Values(0.5, 0.6));

class SlidingRock : public ::testing::TestWithParam<double> {};

TEST_P(SlidingRock, ARockSlidingDownTheFaceKeepsTheWallLedger) {
  // The battered face runs from (7, 0) to (7.2, 1): outward normal (-1, 0.2) / |.|. The rock
  // (r = 0.15 m) starts 0.1 mm off the face at 0.6 m, at rest, and slides and bounces down it
  // (the pinballs' bumps kick it off the face now and then).
  const double nx = -1.0 / std::hypot(1.0, 0.2), ny = 0.2 / std::hypot(1.0, 0.2);
  const double r = 0.1501, px = 7.0 + 0.2 * 0.6, py = 0.6;
  const std::string theta = std::to_string(GetParam());
  const std::string position =
      "dem.discs[0].position=[" + std::to_string(px + r * nx) + "," + std::to_string(py + r * ny) + "]";
  const CoupledRunResult res = run(
      "one_rock.toml",
      {position, "dem.discs[0].velocity=[0.0,0.0]", "gravity.acceleration=[0.0,-9.81]",
       "dem.materials[0].mu=0.3", "coupling.mu=0.3", "coupling.e_n=0.1", "analysis.transient.duration=0.2",
       "analysis.transient.dt=4e-6", "analysis.transient.theta1=" + theta,
       "analysis.transient.theta2=" + theta});
  expect_closed(res, 0.0);
  EXPECT_GT(res.interface.solves, 1000) << "the rock did not meet the face";
}

INSTANTIATE_TEST_SUITE_P(Theta, SlidingRock, ::testing::Values(0.5, 0.6));

TEST(RestingRock, ARockDroppedOnTheTopOfTheWallKeepsTheWallLedger) {
  // Dropped from 1 cm onto the top edge (y = 1 m, 0.3 m wide): it bounces and rolls on it.
  const CoupledRunResult res = run(
      "one_rock.toml",
      {"dem.discs[0].position=[7.25,1.16]", "dem.discs[0].velocity=[0.0,0.0]",
       "gravity.acceleration=[0.0,-9.81]", "analysis.transient.duration=0.2",
       "analysis.transient.dt=4e-6"});
  expect_closed(res, 0.0);
  EXPECT_GT(res.interface.solves, 1000) << "the rock did not meet the wall";
}

}  // namespace
}  // namespace iw
