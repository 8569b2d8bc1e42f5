// A rock rebounding off a near-rigid FE block (docs/validation.md, "Rebound off the FE wall"):
// the paper's wall of samples/one_rock.toml with E x 333 and rho x 42 (E = 1e13 Pa,
// rho = 1e5 kg/m3), so that the wall takes under 1 % of the rock's energy. Reference: the
// requested normal restitution e_n = 0.5, the rebound of the clipped spring-dashpot against a
// rigid surface. Tolerance 1 %: the wall's share of the energy (0.6-1 % of the rock's, from the
// FE ledger) bounds what its vibration may take from the rebound (at most about 0.5 % of e_n).
// The case fails if the dashpots of the several pinballs under one rock are each sized as if
// they were the only contact: e_n then falls with the pinball count (0.43 at 2 per edge, 0.36
// at 8).
#include "app/pipeline.h"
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

struct Rebound {
  double e_n = 0.0;       ///< -(v_after . n) / (v_before . n)
  double wall_share = 0.0;   ///< the wall's energy at the end / the rock's at the start
};

Rebound rebound(const std::vector<std::string>& extra) {
  std::vector<std::string> set = {"materials[0].E=1e13", "materials[0].rho=1e5",
                                  "analysis.transient.duration=0.02"};
  set.insert(set.end(), extra.begin(), extra.end());
  const Scene s = load_scene_file(std::string(IW_SOURCE_SAMPLES) + "/one_rock.toml", set);
  CoupledAnalysis a(s, mesh_scene_body(s), s.dem.discs);
  const CoupledRunResult r = a.run(nullptr);
  const Discs& d = a.dem().system().discs();
  EXPECT_EQ(d.size(), 1u);
  // The battered impact face: 0.2 m of batter over 1 m of height; outward normal (-1, 0.2).
  const double nx = -1.0 / std::hypot(1.0, 0.2), ny = 0.2 / std::hypot(1.0, 0.2);
  const double v0x = s.dem.discs.at(0).velocity.x(), v0y = s.dem.discs.at(0).velocity.y();
  Rebound out;
  out.e_n = -(d.vx[0] * nx + d.vy[0] * ny) / (v0x * nx + v0y * ny);
  const double rock0 = 0.5 * d.mass[0] * (v0x * v0x + v0y * v0y);
  out.wall_share = (a.fe().kinetic_energy() + a.fe().strain_energy()) / rock0;
  EXPECT_GT(r.transferred, 0.0);
  return out;
}

TEST(wall_rebound, NormalRestitutionOffANearRigidBlockDoesNotDependOnThePinballCount) {
  for (int per_edge : {1, 2, 4, 8}) {
    const Rebound b = rebound({"coupling.pinballs_per_edge=" + std::to_string(per_edge)});
    EXPECT_LT(b.wall_share, 0.02) << per_edge << " per edge: the block is not near-rigid";
    EXPECT_NEAR(b.e_n, 0.5, 0.005) << per_edge << " pinballs per edge";
  }
}

TEST(wall_rebound, NormalRestitutionOffANearRigidBlockInTheEdgeMode) {
  const Rebound b = rebound({"coupling.mode=\"edges\""});
  EXPECT_NEAR(b.e_n, 0.5, 0.005);
}

}  // namespace
}  // namespace iw
