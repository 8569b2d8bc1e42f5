// The DEM engine's physics outcomes (docs/validation.md): free fall exact under
// velocity Verlet, second-order convergence, requested restitution on a floor and head on with
// momentum conserved, rolling and sliding on a 30 degree incline, rolling resistance stopping
// distance, a smooth pass over polyline joints, energy conservation of an elastic box, a
// settling pile that creates no energy, removal of discs leaving the domain, initial overlaps.
#include "workflows/validation_dem.h"
#include "core/contact/contact_laws.h"
#include "core/dem/dem_system.h"
#include "core/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace iw {
namespace {

constexpr double kRho = 2600.0, kThick = 1.0, kG = 9.81;

ContactProperties props(double e_n, double e_t, double mu, double mu_r = 0.0) {
  return {e_n, e_t, mu, mu_r};
}

RigidPolyline line(std::vector<Eigen::Vector2d> pts, int boundary = 0, bool closed = false) {
  RigidPolyline l;
  l.points = std::move(pts);
  l.boundary = boundary;
  l.closed = closed;
  return l;
}

DemParameters params(double k_n, double dt, bool gravity, double kt_ratio = 2.0 / 7.0) {
  DemParameters p;
  p.normal_stiffness = k_n;
  p.tangential_stiffness = kt_ratio * k_n;
  p.dt = dt;
  if (gravity) p.gravity = Eigen::Vector2d(0.0, -kG);
  return p;
}

// The disc arrays of a large scene must not all start at one offset within a page (the cache
// sets they would share made the drift and kick passes of a million discs 25 % slower), and
// they must hold and free their elements like any vector (ASan checks the frees in CI).
TEST(dem_system, LargeDiscArraysStartAtDistinctOffsetsWithinAPage) {
  constexpr std::size_t n = 100000;   // 800 kB per array, far above the malloc mmap threshold
  std::vector<DiscArray<double>> arrays(13);
  std::vector<std::uintptr_t> offsets;
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    arrays[a].assign(n, static_cast<double>(a));
    offsets.push_back(reinterpret_cast<std::uintptr_t>(arrays[a].data()) % 4096);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(arrays[a].data()) % 64, 0u);   // whole lines
  }
  std::sort(offsets.begin(), offsets.end());
  EXPECT_EQ(std::adjacent_find(offsets.begin(), offsets.end()), offsets.end())
      << "two of 13 arrays start at the same offset within a page";
  arrays[3].resize(2 * n, -1.0);   // a reallocation keeps the elements
  EXPECT_EQ(arrays[3][n - 1], 3.0);
  EXPECT_EQ(arrays[3][2 * n - 1], -1.0);
  DiscArray<double> copy = arrays[5];
  EXPECT_EQ(copy[n / 2], 5.0);
}

TEST(dem_system, FreeFallIsExactUnderVelocityVerlet) {
  Discs discs;
  discs.add_disc(0.0, 10.0, 0.1, kRho, kThick, 0);
  DemSystem sim(discs, {props(0.5, 0.9, 0.5)}, {}, {}, params(1e6, 1e-3, true));
  for (int n = 0; n < 1000; ++n) sim.step();
  const double t = sim.time();
  EXPECT_NEAR(sim.discs().y[0], 10.0 - 0.5 * kG * t * t, 1e-11);
  EXPECT_NEAR(sim.discs().vy[0], -kG * t, 1e-11);
  EXPECT_LT(sim.relative_balance_error(), 1e-12);
  EXPECT_EQ(sim.effects(), std::vector<std::string>{"gravity"});
}

// The restitution, incline and rolling-resistance set-ups are the validation suite's own
// (workflows/validation_dem.cpp), so `impactwall validate` and these tests measure the same thing.
TEST(dem_system, FloorReturnsTheRequestedRestitution) {
  for (double e : {0.1, 0.5, 0.9}) EXPECT_NEAR(dem_floor_restitution(e), e, 0.01 * e) << e;
}

TEST(dem_system, RestitutionAtTheDefaultStepWithinOnePerCent) {
  // docs/validation.md, "Restitution at the user's step": at 0.2 dt_crit (about 8 steps per
  // contact) the floor and the head-on pair return the requested e within 1 %; before the
  // onset share and the fitted dashpot the floor gave 0.456 for 0.5 (disc_drop).
  for (double e : {0.1, 0.5, 0.9}) {
    EXPECT_NEAR(dem_floor_restitution(e, 0.2), e, 0.01 * e) << e;
    EXPECT_NEAR(dem_head_on(e, 0.2).restitution, e, 0.01 * e) << e;
  }
  const RestitutionRange r = dem_floor_restitution_range(0.5, 0.2, 16);
  EXPECT_NEAR(r.lowest, 0.5, 0.015 * 0.5);
  EXPECT_NEAR(r.highest, 0.5, 0.015 * 0.5);
}

TEST(dem_system, HeadOnReturnsTheRequestedRestitutionAndKeepsMomentum) {
  for (double e : {0.1, 0.5, 0.9}) {
    const HeadOnOutcome h = dem_head_on(e);
    EXPECT_NEAR(h.restitution, e, 0.01 * e) << e;
    EXPECT_LT(h.momentum_drift, 1e-12);
  }
}

TEST(dem_system, SecondOrderInTheTimeStep) {
  // A disc touching an elastic floor at t = 0 moving down at 1 m/s (no gravity, e_n = 1) moves
  // on the contact spring as y = r - (v / w) sin(w t), w = sqrt(k / m), while in contact. The
  // error at half the contact time falls by 4 per halving of dt: velocity Verlet is second order.
  const double r = 0.1, k = 1e6;
  auto error = [&](int steps_per_half_contact) {
    Discs discs;
    discs.add_disc(0.0, r, r, kRho, kThick, 0);
    discs.vy[0] = -1.0;
    const double w = std::sqrt(k / discs.mass[0]);
    const double t_end = 0.5 * std::numbers::pi / w;
    DemSystem sim(discs, {props(1.0, 1.0, 0.0)}, {line({{-1, 0}, {1, 0}})},
                  {props(1.0, 1.0, 0.0)}, params(k, t_end / steps_per_half_contact, false));
    for (int s = 0; s < steps_per_half_contact; ++s) sim.step();
    return std::abs(sim.discs().y[0] - (r - (1.0 / w) * std::sin(w * sim.time())));
  };
  const double e1 = error(50), e2 = error(100), e3 = error(200);
  EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.1) << e1 << " " << e2;
  EXPECT_NEAR(std::log2(e2 / e3), 2.0, 0.1) << e2 << " " << e3;
}

TEST(dem_system, InclineRollsAtTwoThirdsGSinThetaOrSlidesAtTheCoulombRate) {
  const double theta = std::numbers::pi / 6.0;
  // mu = 0.5 >= tan(30)/3 = 0.192: rolls without slip.
  const InclineOutcome roll = dem_incline(0.5);
  EXPECT_NEAR(roll.acceleration, 2.0 / 3.0 * kG * std::sin(theta), 0.01 * roll.acceleration);
  EXPECT_NEAR(roll.spin_ratio, 1.0, 0.01);   // omega r = v: no slip
  // mu = 0.1 < 0.192: slides with a = g (sin - mu cos) and spins up at 2 mu g cos / r.
  const InclineOutcome slide = dem_incline(0.1);
  EXPECT_NEAR(slide.acceleration, kG * (std::sin(theta) - 0.1 * std::cos(theta)),
              0.01 * slide.acceleration);
  EXPECT_NEAR(slide.spin_ratio,
              2.0 * 0.1 * std::cos(theta) / (std::sin(theta) - 0.1 * std::cos(theta)), 0.02);
}

TEST(dem_system, RollingResistanceStopsADiscWhereTheModelSays) {
  // Rolling on flat ground at v0: constant resisting torque mu_r r N decelerates it at
  // (2/3) mu_r g, so it stops after 3 v0^2 / (4 mu_r g).
  const double v0 = 2.0, mu_r = 0.05;
  double balance = 1.0;
  const double distance = dem_rolling_stop_distance(mu_r, v0, &balance);
  const double expected = 3.0 * v0 * v0 / (4.0 * mu_r * kG);
  EXPECT_NEAR(distance, expected, 0.01 * expected);
  EXPECT_LT(balance, 0.01);
}

TEST(dem_system, RollsOverPolylineJointsWithoutSnagOrJump) {
  // A disc rolling along a polyline with collinear joints and a slight convex crest keeps a
  // continuous speed, never leaves the ground by more than its static overlap, and never
  // touches two features at once at a convex joint.
  const double r = 0.1, k = 1e7;
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 8; ++i) pts.emplace_back(0.5 * i, 0.0);          // collinear joints
  pts.emplace_back(4.5, -0.005);                                          // 0.57 deg convex crest
  pts.emplace_back(6.0, -0.020);
  Discs discs;
  discs.add_disc(0.2, r, r, kRho, kThick, 0);
  const double m = discs.mass[0];
  discs.vx[0] = 1.5;
  discs.omega[0] = -1.5 / r;
  const double dt = 0.05 * critical_time_step(2.0 / 7.0 * k, m / 3.0, 0.0);
  DemSystem sim(discs, {props(0.5, 0.9, 0.8)}, {line(pts)}, {props(0.5, 0.9, 0.8)},
                params(k, dt, true));
  double max_jump = 0.0, prev_speed = 1.5, max_height = 0.0;
  while (sim.discs().x[0] < 5.8) {
    sim.step();
    const double speed = std::hypot(sim.discs().vx[0], sim.discs().vy[0]);
    max_jump = std::max(max_jump, std::abs(speed - prev_speed));
    prev_speed = speed;
    // Height above the local ground line.
    const double x = sim.discs().x[0];
    const double ground = x <= 4.0 ? 0.0 : (x <= 4.5 ? -0.005 * (x - 4.0) / 0.5
                                                     : -0.005 - 0.015 * (x - 4.5) / 1.5);
    max_height = std::max(max_height, sim.discs().y[0] - ground - r);
    EXPECT_LE(sim.n_contacts(), 1u) << "x = " << x;
  }
  EXPECT_LT(max_jump, 1e-3);
  EXPECT_LT(max_height, 1e-4);
}

TEST(dem_system, ElasticFrictionlessBoxConservesEnergyToOrderDtSquared) {
  auto run = [](double dt) {
    Discs discs;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const std::size_t k = discs.add_disc(0.3 + 0.25 * i, 0.3 + 0.25 * j, 0.1, kRho, kThick, 0);
        discs.vx[k] = 2.0 * u(rng);
        discs.vy[k] = 2.0 * u(rng);
      }
    const std::vector<Eigen::Vector2d> box = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
    DemSystem sim(discs, {props(1.0, 1.0, 0.0)}, {line(box, 0, true)}, {props(1.0, 1.0, 0.0)},
                  params(1e6, dt, true));
    double worst = 0.0;
    while (sim.time() < 1.0) {
      sim.step();
      worst = std::max(worst, std::abs(sim.energy().total() - sim.initial_energy()));
    }
    return worst / sim.initial_energy();
  };
  const double e1 = run(2e-4), e2 = run(1e-4);
  EXPECT_LT(e1, 2e-3);
  EXPECT_GT(e1 / e2, 3.0);   // second order: about 4
}

TEST(dem_system, SettledPileLeftTenSecondsDecaysCreatesNoEnergyAndDoesNotCreep) {
  // 96 polydisperse discs poured into a box settle, then stay for 10 s of physical time:
  // kinetic energy falls by 3 orders of magnitude, the ledger never shows energy created
  // beyond 1 % of the peak kinetic energy, and between t = 5 s and 10 s nine discs in ten move
  // by less than 0.1 mm (no creep).
  Discs discs;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> radius(0.05, 0.1);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 12; ++i) discs.add_disc(0.15 + 0.22 * i + 0.02 * (j % 2), 0.15 + 0.22 * j,
                                                radius(rng), kRho, kThick, 0);
  const std::vector<Eigen::Vector2d> box = {{0, 4}, {0, 0}, {2.8, 0}, {2.8, 4}};
  const double k = 1e7;
  const double dt = 0.2 * DemSystem::critical_time_step(discs, {props(0.5, 0.9, 0.5)},
                                                        {props(0.5, 0.9, 0.5)}, true, k,
                                                        2.0 / 7.0 * k);
  DemSystem sim(discs, {props(0.5, 0.9, 0.5)}, {line(box)}, {props(0.5, 0.9, 0.5)},
                params(k, dt, true));
  double peak_kinetic = 0.0;
  DiscArray<double> x5, y5;
  while (sim.time() < 10.0) {
    sim.step();
    peak_kinetic = std::max(peak_kinetic, sim.energy().kinetic);
    ASSERT_LT(sim.energy().total() - sim.initial_energy(), 0.01 * peak_kinetic + 1e-9);
    if (x5.empty() && sim.time() >= 5.0) {
      x5 = sim.discs().x;
      y5 = sim.discs().y;
    }
  }
  EXPECT_LT(sim.energy().kinetic, 1e-3 * peak_kinetic);
  EXPECT_LT(sim.relative_balance_error(), 0.02);
  EXPECT_EQ(sim.removed_count(), 0);
  // Creep: the 90th percentile of the displacements between t = 5 s and 10 s. (Without
  // rolling resistance a disc resting on a flat top may keep rolling slowly, which is not
  // creep of the pile; the maximum is bounded more loosely for that reason.)
  std::vector<double> moved;
  for (std::size_t i = 0; i < x5.size(); ++i)
    moved.push_back(std::hypot(sim.discs().x[i] - x5[i], sim.discs().y[i] - y5[i]));
  std::sort(moved.begin(), moved.end());
  EXPECT_LT(moved[moved.size() * 9 / 10], 1e-4) << "90th percentile";
  EXPECT_LT(moved.back(), 1e-2) << "largest";
}

TEST(dem_system, ObliqueImpactInGrossSlipMatchesTheRigidBodyPrediction) {
  // docs/validation.md (oblique impact): normal speed v_n, tangential v_t, no spin, |v_t| > 3 mu (1 + e_n) v_n:
  // the disc slides throughout and leaves with v_t' = v_t - mu (1 + e_n) v_n and
  // omega' r = -2 mu (1 + e_n) v_n (clockwise for motion to +x on a floor below).
  const double r = 0.1, e_n = 0.5, mu = 0.3, v_n = 1.0, v_t = 3.0, k = 1e8;
  Discs discs;
  discs.add_disc(0.0, r + 1e-3, r, kRho, kThick, 0);
  discs.vx[0] = v_t;
  discs.vy[0] = -v_n;
  const double dt = 0.01 * critical_time_step(k, discs.mass[0], clipped_damping_ratio_for_restitution(e_n));
  DemSystem sim(discs, {props(e_n, 0.9, mu)}, {line({{-1, 0}, {5, 0}})}, {props(e_n, 0.9, mu)},
                params(k, dt, false));
  while (sim.discs().vy[0] < 0.0 || sim.n_contacts() > 0) sim.step();
  const double impulse = mu * (1 + e_n) * v_n;
  EXPECT_NEAR(sim.discs().vy[0], e_n * v_n, 0.01 * e_n * v_n);
  EXPECT_NEAR(sim.discs().vx[0], v_t - impulse, 0.01 * (v_t - impulse));
  // The tangential spring starts unloaded while the dashpot gives the normal force a jump at
  // first touch, so friction reaches the Coulomb cap a few steps late: 1.3 % less spin here.
  EXPECT_NEAR(sim.discs().omega[0] * r, -2.0 * impulse, 0.02 * 2.0 * impulse);
  // The rebound angle from the normal: atan(v_t' / (e_n v_n)).
  EXPECT_NEAR(std::atan2(sim.discs().vx[0], sim.discs().vy[0]),
              std::atan2(v_t - impulse, e_n * v_n), 0.01);
}

TEST(dem_system, ObliqueImpactInStickFollowsTheSpringModelsOwnPrediction) {
  // docs/validation.md (oblique impact), stick branch: with e_n = e_t = 1 (no dashpots) and friction high
  // enough to stick, the contact point moves tangentially as an oscillator of frequency
  // w_t = sqrt(k_t / m_t), m_t = m / 3, during the normal contact of duration pi / w_n,
  // w_n = sqrt(k_n / m): it leaves with v_t' = v_t cos(pi w_t / w_n) (Maw, Barber & Fawcett
  // 1976, linear springs). With k_t / k_n = 2/7: w_t / w_n = sqrt(6/7) and v_t' = -0.973 v_t.
  const double r = 0.1, v_n = 1.0, v_t = 0.5, k = 1e8;
  Discs discs;
  discs.add_disc(0.0, r + 1e-4, r, kRho, kThick, 0);
  discs.vx[0] = v_t;
  discs.vy[0] = -v_n;
  const double dt = 0.002 * critical_time_step(k, discs.mass[0], 0.0);
  DemSystem sim(discs, {props(1.0, 1.0, 1e3)}, {line({{-1, 0}, {5, 0}})}, {props(1.0, 1.0, 1e3)},
                params(k, dt, false));
  while (sim.discs().vy[0] < 0.0 || sim.n_contacts() > 0) sim.step();
  const double predicted = v_t * std::cos(std::numbers::pi * std::sqrt(6.0 / 7.0));
  // Tangential velocity of the contact point (below the centre): v_x + omega r.
  const double contact = sim.discs().vx[0] + sim.discs().omega[0] * r;
  EXPECT_NEAR(contact, predicted, 0.01 * std::abs(predicted));
  EXPECT_NEAR(sim.discs().vy[0], v_n, 1e-3 * v_n);   // e_n = 1
  // Angular momentum about the contact point is conserved in the impact: m v_x r + I omega
  // (tangential impulse acts at the contact point).
  const double m = discs.mass[0], inertia = discs.inertia[0];
  const double l0 = -m * v_t * r;   // about the contact point, counter-clockwise
  const double l1 = -m * sim.discs().vx[0] * r + inertia * sim.discs().omega[0];
  EXPECT_NEAR(l1, l0, 0.01 * std::abs(l0));
}

TEST(dem_system, DiscsLeavingTheDomainAreCountedAndRemoved) {
  Discs discs;
  for (int i = 0; i < 5; ++i) discs.add_disc(0.3 * i, 1.0 + 0.5 * i, 0.1, kRho, kThick, 0);
  discs.vx[1] = 50.0;
  discs.vx[3] = -50.0;
  DemParameters p = params(1e6, 1e-4, true);
  p.domain = {-1.0, -100.0, 2.5, 100.0};
  DemSystem sim(discs, {props(0.5, 0.9, 0.5)}, {}, {}, p);
  for (int n = 0; n < 2000; ++n) sim.step();
  EXPECT_EQ(sim.removed_count(), 2);
  EXPECT_EQ(sim.discs().size(), 3u);
  std::vector<int> ids = sim.ids();
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<int>{0, 2, 4}));
  EXPECT_LT(sim.relative_balance_error(), 1e-9);
}

TEST(dem_system, InitialOverlapsAreAnInputErrorNamingThePairs) {
  Discs discs;
  discs.add_disc(0.0, 1.0, 0.1, kRho, kThick, 0);
  discs.add_disc(0.15, 1.0, 0.1, kRho, kThick, 0);
  try {
    DemSystem sim(discs, {props(0.5, 0.9, 0.5)}, {}, {}, params(1e6, 1e-4, true));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("discs 0 and 1 overlap"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace iw
