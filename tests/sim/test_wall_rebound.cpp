// A rock rebounding off a near-rigid FE block (docs/validation.md, "Rebound off the FE wall"):
// the paper's wall of samples/one_rock.toml with E x 333 and rho x 42 (E = 1e13 Pa,
// rho = 1e5 kg/m3), so that the wall takes under 1 % of the rock's energy. Reference: the
// requested normal restitution e_n = 0.5, the rebound of the clipped spring-dashpot against a
// rigid surface. Tolerance 1 %: the wall's share of the energy (0.6-1 % of the rock's, from the
// FE ledger) bounds what its vibration may take from the rebound (at most about 0.5 % of e_n).
// The case fails if the dashpots of the several pinballs under one rock are each sized as if
// they were the only contact: e_n then falls with the pinball count (0.43 at 2 per edge, 0.36
// at 8).
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/dem_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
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
    const Rebound b = rebound({"coupling.pinballs_per_edge=" + std::to_string(per_edge),
                               "coupling.pinball_surface=\"spheres\""});
    EXPECT_LT(b.wall_share, 0.02) << per_edge << " per edge: the block is not near-rigid";
    EXPECT_NEAR(b.e_n, 0.5, 0.005) << per_edge << " pinballs per edge";
  }
}

TEST(wall_rebound, NormalRestitutionOffANearRigidBlockInTheEdgeMode) {
  const Rebound b = rebound({"coupling.mode=\"edges\""});
  EXPECT_NEAR(b.e_n, 0.5, 0.005);
}

// ------------------------------------------------------------------ oblique, 30 degrees

// The impact face's outward normal and its tangent (pointing up the face).
const double kNx = -1.0 / std::hypot(1.0, 0.2), kNy = 0.2 / std::hypot(1.0, 0.2);
const double kTx = kNy, kTy = -kNx;

struct Oblique {
  double v_n = 0.0, v_t = 0.0, spin = 0.0;   ///< after: along n, along t, |omega| r [m/s]
  double dt = 0.0;                           ///< the DEM step [s]
  double k_n = 0.0;                          ///< [N/m]
};

std::string num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

// The rock of one_rock.toml at 5 m/s, 30 degrees from the face normal (going up the face),
// mu = 0.1 so that it slides through the contact, `offset` [m] along the face from mid-height.
std::vector<std::string> oblique_keys(double offset) {
  const double th = std::numbers::pi / 6.0, v = 5.0, r = 0.15;
  const double vx = v * (-std::cos(th) * kNx + std::sin(th) * kTx);
  const double vy = v * (-std::cos(th) * kNy + std::sin(th) * kTy);
  const double fx = 7.1 + 0.2 * offset, fy = 0.5 + offset;   // a point of the face
  return {"dem.discs[0].velocity=[" + num(vx) + ", " + num(vy) + "]",
          "dem.discs[0].position=[" + num(fx + (r + 0.05) * kNx) + ", " +
              num(fy + (r + 0.05) * kNy) + "]",
          "dem.materials[0].mu=0.1"};
}

Oblique after(const Discs& d) {
  return {d.vx[0] * kNx + d.vy[0] * kNy, d.vx[0] * kTx + d.vy[0] * kTy,
          std::abs(d.omega[0]) * d.radius[0]};
}

Oblique oblique_on_block(double offset, const std::vector<std::string>& extra) {
  std::vector<std::string> set = {"materials[0].E=1e13", "materials[0].rho=1e5",
                                  "analysis.transient.duration=0.03", "coupling.mu=0.1"};
  const auto keys = oblique_keys(offset);
  set.insert(set.end(), keys.begin(), keys.end());
  set.insert(set.end(), extra.begin(), extra.end());
  const Scene s = load_scene_file(std::string(IW_SOURCE_SAMPLES) + "/one_rock.toml", set);
  CoupledAnalysis a(s, mesh_scene_body(s), s.dem.discs);
  const CoupledRunResult r = a.run(nullptr);
  Oblique o = after(a.dem().system().discs());
  o.dt = r.dem.dt;
  o.k_n = r.dem.normal_stiffness;
  return o;
}

// The same rock against a rigid line along the face, the DEM alone, at the step `dt`.
Oblique oblique_on_rigid_line(double dt) {
  std::vector<std::string> set = oblique_keys(0.0);
  set.push_back("dem.dt=" + num(dt));
  const Scene s = load_scene_file(std::string(IW_SOURCE_DIR) + "/tests/scenes/rock_on_line.toml", set);
  DemAnalysis a(s, s.dem.discs);
  const DemRunResult r = a.run(nullptr);
  Oblique o = after(a.system().discs());
  o.dt = r.dt;
  o.k_n = r.normal_stiffness;
  return o;
}

TEST(wall_rebound, ObliqueReboundOffANearRigidBlockMatchesARigidLine) {
  // docs/validation.md, "The wall's side". References:
  //  - the rigid-body impulse with Coulomb sliding throughout: v_n' = e v_n = 2.165 m/s,
  //    v_t' = v_t - mu (1 + e) v_n = 1.851 m/s, omega r = 2 mu (1 + e) v_n = 1.299 m/s. The
  //    spring-dashpot law meets the first in full; the Cundall-Strack spring sticks for about a
  //    quarter of the contact before it reaches mu F_n (the dashpot makes F_n jump at the
  //    touch, the tangential spring starts unloaded), so the tangential impulse falls short of
  //    mu J_n and, at this fine step, v_t' is 1.8 % higher and omega r 5 % lower;
  //  - hence for the tangential outcome: the same law against a rigid line along the face, the
  //    DEM alone at the same step. Tolerance 1 %, as for the head-on rebound (the block takes
  //    under 2 % of the rock's energy).
  // The edge mode (a smooth surface) at several points along the face. Without the shared
  // dashpot or the interface solve the normal rebound falls as in the head-on case.
  const Oblique rigid = oblique_on_rigid_line(oblique_on_block(0.0, {"coupling.mode=\"edges\""}).dt);
  const double vn0 = 5.0 * std::cos(std::numbers::pi / 6.0);
  EXPECT_NEAR(rigid.v_n, 0.5 * vn0, 0.01 * 0.5 * vn0);
  std::printf("rigid line: v_n' %.4f v_t' %.4f omega r %.4f (Coulomb throughout: %.4f %.4f %.4f)\n",
              rigid.v_n, rigid.v_t, rigid.spin, 0.5 * vn0, 2.5 - 0.15 * vn0, 0.3 * vn0);
  for (double offset : {0.0, 0.013, 0.027}) {
    const Oblique b = oblique_on_block(offset, {"coupling.mode=\"edges\""});
    EXPECT_DOUBLE_EQ(b.k_n, rigid.k_n);
    std::printf("edges, offset %.3f m: v_n' %.4f v_t' %.4f omega r %.4f\n", offset, b.v_n, b.v_t,
                b.spin);
    EXPECT_NEAR(b.v_n, rigid.v_n, 0.01 * rigid.v_n) << offset;
    EXPECT_NEAR(b.v_t, rigid.v_t, 0.01 * rigid.v_t) << offset;
    EXPECT_NEAR(b.spin, rigid.spin, 0.01 * rigid.spin) << offset;
  }
}

TEST(wall_rebound, ObliqueReboundOffPinballsDependsOnTheirSpacing) {
  // The same as above on pinballs. A pinball surface is a row of bumps: a rock whose contact
  // (half-width sqrt(2 R delta), 21 mm here) spans one or two pinballs meets a normal tilted
  // by up to atan(r_p / (R + r_p)), and the oblique outcome moves with where it lands. Measured
  // on 5 points along the face (docs/validation.md, "The wall's side"): the tangential
  // velocity after the impact scatters by -49..+43 % at 1 pinball per edge, +-20 % at 2 (the
  // default), +-9 % at 3, within 0.8 % at 4 and 1.3 % at 8 (the rock then touches several
  // pinballs at once). Reference: the rigid line, as above; tolerance 1.5 % at 4 per edge.
  const Oblique rigid = oblique_on_rigid_line(oblique_on_block(0.0, {"coupling.mode=\"edges\""}).dt);
  for (double offset : {0.0, 0.013, 0.027}) {
    const Oblique b = oblique_on_block(offset, {"coupling.pinballs_per_edge=4",
                                                "coupling.pinball_surface=\"spheres\""});
    std::printf("4 pinballs per edge, offset %.3f m: v_n' %.4f v_t' %.4f omega r %.4f\n", offset,
                b.v_n, b.v_t, b.spin);
    EXPECT_NEAR(b.v_n, rigid.v_n, 0.015 * rigid.v_n) << offset;
    EXPECT_NEAR(b.v_t, rigid.v_t, 0.015 * rigid.v_t) << offset;
    EXPECT_NEAR(b.spin, rigid.spin, 0.015 * rigid.spin) << offset;
  }
}

TEST(wall_rebound, ObliqueReboundOffThePinballPolylineMatchesARigidLine) {
  // coupling.pinball_surface = "polyline", the default (docs/design.md): a rock on a face
  // meets one contact, the polyline's through the pinballs' face points, whatever the pinball
  // count and the point of impact. Reference and tolerance as for the edge mode.
  const Oblique rigid = oblique_on_rigid_line(oblique_on_block(0.0, {"coupling.mode=\"edges\""}).dt);
  for (const char* per_edge : {"1", "2", "8"})
    for (double offset : {0.0, 0.013, 0.027}) {
      const Oblique b = oblique_on_block(offset, {std::string("coupling.pinballs_per_edge=") + per_edge});
      std::printf("polyline, %s per edge, offset %.3f m: v_n' %.4f v_t' %.4f omega r %.4f\n",
                  per_edge, offset, b.v_n, b.v_t, b.spin);
      EXPECT_NEAR(b.v_n, rigid.v_n, 0.01 * rigid.v_n) << per_edge << " " << offset;
      EXPECT_NEAR(b.v_t, rigid.v_t, 0.01 * rigid.v_t) << per_edge << " " << offset;
      EXPECT_NEAR(b.spin, rigid.spin, 0.01 * rigid.spin) << per_edge << " " << offset;
    }
  // Head on, the rebound keeps e_n on the polyline too, at any pinball count.
  for (const char* per_edge : {"1", "2", "8"}) {
    const Rebound h = rebound({std::string("coupling.pinballs_per_edge=") + per_edge});
    std::printf("polyline, %s per edge, head on: e_n %.4f\n", per_edge, h.e_n);
    EXPECT_NEAR(h.e_n, 0.5, 0.005) << per_edge;
  }
}

}  // namespace
}  // namespace iw
