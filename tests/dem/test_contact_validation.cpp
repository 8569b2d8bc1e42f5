// Physics outcomes of the contact laws integrated in time (docs/validation.md, and the
// critical step of docs/design.md, sim/): binary-collision restitution with the clipped normal
// law, contact duration of the unclipped model, stability of the explicit step, oblique impact
// of a disc on a rigid wall in the gross-slip regime.
//
// Integrator used throughout: velocity Verlet in kick-drift-kick form with the velocity-dependent
// forces evaluated at the half-step velocity (the usual explicit DEM choice; second order for
// position-only forces, first order in the dashpot term, whose error ~ zeta omega dt is ~1e-5
// here). It is the scheme whose critical step critical_time_step() gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "core/contact/contact_laws.h"

namespace iw {
namespace {

using Eigen::Vector2d;

constexpr double kRho = 2600.0, kThick = 1.0, kRadius = 0.1;
const double kMass = kRho * std::numbers::pi * kRadius * kRadius * kThick;

// Head-on collision along x of disc 1 (mass m1, moving +v0) with disc 2 (mass m2, at rest; an
// infinite m2 is a fixed wall), normal law normal_force(k, c), through disc_pair_kinematics.
// Returns the restitution: separation speed / approach speed.
double measure_restitution(double zeta, double m1, double m2) {
  const double k = 1e7;
  const double m_eff = effective_mass(m1, m2);
  const double c = damping_coefficient(zeta, m_eff, k);
  const double omega = std::sqrt(k / m_eff);
  const double dt = 2e-5 / (omega * std::max(1.0, zeta));
  const double v0 = 1.0;
  Vector2d p1(0.0, 0.0), p2(2.0 * kRadius, 0.0), v1(v0, 0.0), v2(0.0, 0.0);
  const bool wall = std::isinf(m2);
  Vector2d f2 = Vector2d::Zero();  // force on disc 2 at the current step
  bool touched = false;
  for (long step = 0; step < 100000000L; ++step) {
    v1 -= 0.5 * dt * f2 / m1;
    if (!wall) v2 += 0.5 * dt * f2 / m2;
    p1 += dt * v1;
    p2 += dt * v2;
    const auto kin = disc_pair_kinematics(p1, v1, 0.0, kRadius, p2, v2, 0.0, kRadius);
    f2 = normal_force(k, c, kin.overlap, kin.overlap_rate) * kin.normal;
    v1 -= 0.5 * dt * f2 / m1;
    if (!wall) v2 += 0.5 * dt * f2 / m2;
    if (kin.overlap > 0.0) touched = true;
    if (touched && kin.overlap < 0.0) break;  // separated: no force from here on
  }
  return (v2.x() - v1.x()) / v0;
}

TEST(contact_restitution, CorrectedDampingReturnsTheRequestedRestitution) {
  for (double e : {0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double z_fix = clipped_damping_ratio_for_restitution(e);
    const double z_raw = damping_ratio_from_restitution(e);
    const double e_floor = measure_restitution(z_fix, kMass, INFINITY);  // disc on rigid floor
    const double e_pair = measure_restitution(z_fix, kMass, kMass);      // equal discs head on
    const double e_raw = measure_restitution(z_raw, kMass, INFINITY);
    std::printf("e requested %.2f: uncorrected zeta %.4f -> %.5f, corrected zeta %.4f -> "
                "%.5f (floor), %.5f (pair)\n",
                e, z_raw, e_raw, z_fix, e_floor, e_pair);
    EXPECT_NEAR(e_floor, e, 0.005 * e) << "floor, e = " << e;
    EXPECT_NEAR(e_pair, e, 0.005 * e) << "pair, e = " << e;
    // The closed form itself predicts the uncorrected outcome.
    EXPECT_NEAR(e_raw, clipped_restitution(z_raw), 0.005 * e_raw);
  }
}

TEST(contact_restitution, UncorrectedDampingMissesLowRestitution) {
  // Why the correction exists: with the clipped force the classical zeta returns ~0.25 for 0.1.
  const double e_raw = measure_restitution(damping_ratio_from_restitution(0.1), kMass, INFINITY);
  EXPECT_GT(std::abs(e_raw - 0.1) / 0.1, 0.5);
  EXPECT_NEAR(e_raw, 0.25, 0.01);
}

TEST(contact_restitution, UnclippedContactDuration) {
  // 1-DOF overlap x with the tensile-capable law m x'' = -(k x + c x'): the contact lasts until x
  // returns to 0, t_c = pi / sqrt(omega^2 - beta^2).
  const double k = 1e7, m = 0.5 * kMass;
  for (double zeta : {0.0, 0.2, 0.6}) {
    const double c = damping_coefficient(zeta, m, k);
    const double tc = unclipped_contact_duration(k, m, c);
    const double dt = tc * 1e-5;
    double x = 0.0, v = 1.0, f = 0.0, t = 0.0;
    for (;;) {
      v += 0.5 * dt * f / m;
      const double x_old = x;
      x += dt * v;
      t += dt;
      f = -(k * x + c * v);
      v += 0.5 * dt * f / m;
      if (x < 0.0) {
        t -= dt * x / (x - x_old);  // linear interpolation of the zero crossing
        break;
      }
    }
    EXPECT_NEAR(t, tc, 1e-4 * tc) << "zeta " << zeta;
  }
}

TEST(contact_time_step, StabilityProbe) {
  // Damped 1-DOF oscillator, leapfrog with the damping at the lagging half-step velocity:
  // bounded at 0.99 dt_crit, exponentially growing at 1.01 dt_crit.
  const double k = 1e7, m = 3.0;
  auto peak = [&](double zeta, double factor) {
    const double dt = factor * critical_time_step(k, m, zeta);
    const double c = damping_coefficient(zeta, m, k);
    double x = 1.0, v_half = 0.0, peak_x = 0.0;
    for (int s = 0; s < 20000; ++s) {
      v_half += dt * (-(k * x + c * v_half) / m);
      x += dt * v_half;
      peak_x = std::max(peak_x, std::abs(x));
    }
    return peak_x;
  };
  for (double zeta : {0.0, 0.1, 0.5, 1.0, 2.0}) {
    EXPECT_LT(peak(zeta, 0.99), 10.0) << "zeta " << zeta;
    EXPECT_GT(peak(zeta, 1.01), 1e6) << "zeta " << zeta;
  }
}

// Oblique impact of a solid disc on the rigid half-plane y < 0 (docs/validation.md, "Rocks (DEM)"): normal
// speed vn, tangential speed vt, no spin. Disc is "1", the wall "2", so n = (0, -1).
struct ObliqueOutcome {
  double vx, vy, omega;
};

ObliqueOutcome oblique_impact(double vn, double vt, double e_n, double mu) {
  const double m = kMass, r = kRadius, inertia = 0.5 * m * r * r;
  const double kn = 1e8, kt = kn;
  const double cn = damping_coefficient(clipped_damping_ratio_for_restitution(e_n), m, kn);
  const double mt = tangential_effective_mass(m, INFINITY, r, 0.0, inertia, INFINITY);
  const double ct = damping_coefficient(damping_ratio_from_restitution(0.9), mt, kt);
  const double dt = 1e-3 * std::sqrt(m / kn);
  const Vector2d n(0.0, -1.0);
  Vector2d p(0.0, r), v(vt, -vn), xi = Vector2d::Zero(), f = Vector2d::Zero();
  double omega = 0.0, torque = 0.0;
  bool touched = false;
  for (long s = 0; s < 10000000L; ++s) {
    v += 0.5 * dt * f / m;
    omega += 0.5 * dt * torque / inertia;
    p += dt * v;
    const double overlap = r - p.y();
    f.setZero();
    torque = 0.0;
    if (overlap > 0.0) {
      touched = true;
      // Wall contact point at rest; relative velocity of the wall (2) w.r.t. the disc's point.
      const Vector2d vc = v + Vector2d(-omega * (r * n).y(), omega * (r * n).x());
      const Vector2d vrel = -vc;
      const Vector2d vt_rel = vrel - vrel.dot(n) * n;
      const double fn = normal_force(kn, cn, overlap, -(-v).dot(n));
      const auto tang = tangential_force(xi, n, vt_rel, dt, kt, ct, mu, fn);
      xi = tang.spring;
      const Vector2d f_on_wall = fn * n + tang.force;
      f = -f_on_wall;
      torque = contact_torques(n, r, 0.0, f_on_wall).on_1;
    } else {
      xi.setZero();  // the spring lives only as long as the contact
      if (touched) break;
    }
    v += 0.5 * dt * f / m;
    omega += 0.5 * dt * torque / inertia;
  }
  return {v.x(), v.y(), omega};
}

TEST(contact_oblique_impact, GrossSlipOnARigidWall) {
  const double e_n = 0.5, mu = 0.3, vn = 1.0;
  for (double vt : {2.0, 3.0, -5.0}) {  // all above 3 mu (1 + e_n) vn = 1.35
    ASSERT_GT(std::abs(vt), 3.0 * mu * (1.0 + e_n) * vn);
    const auto out = oblique_impact(vn, vt, e_n, mu);
    const double sgn = vt > 0.0 ? 1.0 : -1.0;
    const double vt_expected = vt - sgn * mu * (1.0 + e_n) * vn;
    // Friction at the lowest point spins the disc towards rolling: clockwise (omega < 0) for
    // motion towards +x.
    const double wr_expected = -sgn * 2.0 * mu * (1.0 + e_n) * vn;
    std::printf("vt %.2f: vt' %.5f (expected %.5f), omega r %.5f (expected %.5f), vn' %.5f\n", vt,
                out.vx, vt_expected, out.omega * kRadius, wr_expected, out.vy);
    EXPECT_NEAR(out.vx, vt_expected, 0.02 * std::abs(vt_expected));
    EXPECT_NEAR(out.omega * kRadius, wr_expected, 0.02 * std::abs(wr_expected));
    EXPECT_NEAR(out.vy, e_n * vn, 0.005 * e_n * vn);
  }
}

}  // namespace
}  // namespace iw
