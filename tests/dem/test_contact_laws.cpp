// Unit tests of the contact laws (core/contact/contact_laws.h; Teixeira et al., eqs. 5 and 6): hand values
// of the kinematics, the Cundall-Strack spring (stick, Coulomb cap, rescale, rotation, Newton's
// third law), effective masses, damping formulas.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/contact/contact_force.h"
#include "core/contact/contact_laws.h"

namespace iw {
namespace {

using Eigen::Vector2d;

TEST(contact_kinematics, HandValuesWithSpin) {
  // Disc 1 at the origin, r = 1; disc 2 at (1.5, 0), r = 1: overlap 0.5, n = (1, 0).
  // Contact points: (1, 0) on disc 1 and (0.5, 0) on disc 2.
  // v_c1 = (1, 0) + 2 z x (1, 0) = (1, 2); v_c2 = (-1, 0.5) + 3 z x (-1, 0) = (-1, -2.5).
  // Relative (2 wrt 1) = (-2, -4.5): normal part -2 (approach: delta grows at 2 m/s),
  // tangential part (0, -4.5).
  const auto k = disc_pair_kinematics({0, 0}, {1, 0}, 2.0, 1.0, {1.5, 0}, {-1, 0.5}, 3.0, 1.0);
  EXPECT_DOUBLE_EQ(k.overlap, 0.5);
  EXPECT_DOUBLE_EQ(k.normal.x(), 1.0);
  EXPECT_DOUBLE_EQ(k.normal.y(), 0.0);
  EXPECT_DOUBLE_EQ(k.overlap_rate, 2.0);
  EXPECT_DOUBLE_EQ(k.tangential_velocity.x(), 0.0);
  EXPECT_DOUBLE_EQ(k.tangential_velocity.y(), -4.5);
}

TEST(contact_kinematics, RollingWithoutSlipHasNoTangentialVelocity) {
  // Disc 1 (r = 1) rolls clockwise at 1 rad/s on a fixed disc 2 below it: its lowest point is at
  // rest, so the relative tangential velocity is 0. Diagonal normal to exercise the projection.
  const Vector2d n(std::sqrt(0.5), -std::sqrt(0.5));
  const Vector2d t(n.y(), -n.x());  // n rotated clockwise: the tangent the rolling moves along
  const Vector2d v1 = -t * 1.0;     // v = -omega x (r n) with omega = -1
  const auto k = disc_pair_kinematics({0, 0}, v1, -1.0, 1.0, 2.0 * n, {0, 0}, 0.0, 1.0);
  EXPECT_NEAR(k.tangential_velocity.norm(), 0.0, 1e-15);
  EXPECT_NEAR(k.overlap, 0.0, 1e-15);
  // And the same pair seen from the other side gives the opposite tangential velocity.
  const auto a = disc_pair_kinematics({0, 0}, {0.3, 0.1}, 0.7, 0.5, {0.8, 0.2}, {-0.1, 0.4}, -1.2,
                                      0.4);
  const auto b = disc_pair_kinematics({0.8, 0.2}, {-0.1, 0.4}, -1.2, 0.4, {0, 0}, {0.3, 0.1}, 0.7,
                                      0.5);
  EXPECT_NEAR((a.tangential_velocity + b.tangential_velocity).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(a.overlap_rate, b.overlap_rate);
  EXPECT_NEAR((a.normal + b.normal).norm(), 0.0, 1e-15);
}

TEST(contact_kinematics, TorquesOfATangentialForce) {
  // Force (0, 1) on disc 2 at its contact point (-r2 n): torque -r2 (n x f) = -2 for r2 = 2.
  // Disc 1 gets (0, -1) at r1 n = (1, 0): torque 1 * (-1) = -1.
  const auto t = contact_torques({1, 0}, 1.0, 2.0, {0, 1});
  EXPECT_DOUBLE_EQ(t.on_1, -1.0);
  EXPECT_DOUBLE_EQ(t.on_2, -2.0);
  // A purely normal force makes no torque.
  const auto z = contact_torques({0.6, 0.8}, 1.0, 2.0, {0.6 * 5, 0.8 * 5});
  EXPECT_NEAR(z.on_1, 0.0, 1e-14);
  EXPECT_NEAR(z.on_2, 0.0, 1e-14);
}

TEST(contact_normal, ClippedNeverTensile) {
  EXPECT_DOUBLE_EQ(normal_force(1e6, 1e3, 1e-3, 0.5), 1e3 + 5e2);
  EXPECT_EQ(normal_force(1e6, 1e3, 1e-3, -2.0), 0.0);  // separating fast: would pull, clipped
  EXPECT_EQ(normal_force(1e6, 1e3, -1e-3, 5.0), 0.0);  // no overlap, no force
}

TEST(contact_normal, DampingRatioFormulas) {
  EXPECT_DOUBLE_EQ(damping_ratio_from_restitution(1.0), 0.0);
  const double l = std::log(0.5);
  EXPECT_DOUBLE_EQ(damping_ratio_from_restitution(0.5),
                   -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l));
  EXPECT_THROW((void)damping_ratio_from_restitution(0.0), std::invalid_argument);
  EXPECT_THROW((void)clipped_damping_ratio_for_restitution(1.5), std::invalid_argument);
  // Known points of the clipped relation: zeta = 0 is elastic; critical damping ends the contact
  // at omega t = 2 with x' = -e^{-2} v0.
  EXPECT_DOUBLE_EQ(clipped_restitution(0.0), 1.0);
  EXPECT_NEAR(clipped_restitution(1.0), std::exp(-2.0), 1e-15);
  EXPECT_NEAR(clipped_restitution(1.0 - 1e-6), std::exp(-2.0), 1e-6);
  EXPECT_NEAR(clipped_restitution(1.0 + 1e-6), std::exp(-2.0), 1e-6);
  // Monotone decreasing across the three branches.
  double prev = 1.0;
  for (double z = 0.01; z < 20.0; z *= 1.1) {
    const double e = clipped_restitution(z);
    EXPECT_LT(e, prev) << z;
    prev = e;
  }
  for (double e : {0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    EXPECT_NEAR(clipped_restitution(clipped_damping_ratio_for_restitution(e)), e, 1e-12 * e);
  }
  EXPECT_EQ(clipped_damping_ratio_for_restitution(1.0), 0.0);
  EXPECT_DOUBLE_EQ(damping_coefficient(0.25, 4.0, 9.0), 2.0 * 0.25 * 6.0);
}

TEST(contact_discrete, OnsetShareCreditsTheStepTheContactSpans) {
  // Touch a quarter step ago (delta = 0.25 delta_dot dt): the evaluation stands for 1/2 + 1/4
  // of a step of the dashpot's force. Established (delta > delta_dot dt: in contact at the
  // previous step), separating or apart: the whole dashpot.
  EXPECT_DOUBLE_EQ(onset_damping_share(0.25, 1.0, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(onset_damping_share(1.0, 1.0, 1.0), 1.5);
  EXPECT_DOUBLE_EQ(onset_damping_share(1.5, 1.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(onset_damping_share(0.25, -1.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(onset_damping_share(0.0, 1.0, 1.0), 1.0);
}

TEST(contact_discrete, SchemeTendsToTheClippedLawAsTheStepShrinks) {
  // Reference: the closed form clipped_restitution(zeta). At omega dt = 5e-4 (6,000 steps per
  // contact) the scheme is within 0.1 % of it at any onset phase (the error is first order:
  // 0.18 % at 0.002 for e = 0.1); at omega dt = 0.3 without the fitted ratio it is 0.5 % or
  // more off at some phase.
  for (double e : {0.1, 0.5, 0.9}) {
    const double zeta = clipped_damping_ratio_for_restitution(e);
    for (double phase : {0.0, 0.3, 0.7})
      EXPECT_NEAR(discrete_restitution(zeta, 5e-4, phase), e, 1e-3 * e) << e << " " << phase;
    double worst = 0.0;
    for (int j = 0; j < 16; ++j)
      worst = std::max(worst, std::abs(discrete_restitution(zeta, 0.3, (j + 0.5) / 16) / e - 1));
    EXPECT_GT(worst, 0.005) << e;
  }
  EXPECT_THROW((void)discrete_restitution(0.1, 0.1, 1.0), std::invalid_argument);
}

TEST(contact_discrete, FittedRatioReturnsTheRestitutionAtTheDefaultStep) {
  // The default step is 0.2 dt_crit on the lightest pair: omega dt = 0.2 w_c, w_c =
  // 2 (sqrt(1 + zeta^2) - zeta). Reference: the requested e. Over 64 onset phases the scheme
  // with the fitted ratio stays within 1.5 % of e there (the linear spring's kinks alone give
  // +-1.3 % near e = 1) and within 0.7 % at 0.1 w_c; its midrange within 0.6 %.
  for (double e : {0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double zeta0 = clipped_damping_ratio_for_restitution(e);
    const DiscreteDamping fit = discrete_damping_for_restitution(e);
    const double w_c = 2.0 * (std::sqrt(1.0 + zeta0 * zeta0) - zeta0);
    // Fitted to 0.3 w_c, or to 0.225 w_c where the scheme cannot return e at 0.3 w_c (e = 0.1).
    EXPECT_GE(fit.w_max, 0.225 * w_c - 1e-12) << e;
    EXPECT_LE(fit.w_max, 0.3 * w_c + 1e-12) << e;
    for (const auto& [f, tol] : {std::pair{0.1, 0.007}, std::pair{0.2, 0.015}}) {
      const double w = f * w_c;
      double lo = 1e300, hi = -1e300;
      for (int j = 0; j < 64; ++j) {
        const double r = discrete_restitution(zeta0 * fit.ratio(w), w, (j + 0.5) / 64);
        lo = std::min(lo, r);
        hi = std::max(hi, r);
      }
      EXPECT_NEAR(lo, e, tol * e) << e << " at " << f;
      EXPECT_NEAR(hi, e, tol * e) << e << " at " << f;
      EXPECT_NEAR(0.5 * (lo + hi), e, 0.006 * e) << e << " at " << f;
    }
  }
  // e = 1 has no dashpot to fit; the ratio is 1 at every step.
  EXPECT_DOUBLE_EQ(discrete_damping_for_restitution(1.0).ratio(0.3), 1.0);
}

TEST(contact_masses, EffectiveAndTangentialMass) {
  EXPECT_DOUBLE_EQ(effective_mass(2.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(effective_mass(3.0, INFINITY), 3.0);
  EXPECT_DOUBLE_EQ(effective_mass(INFINITY, 3.0), 3.0);
  // Two solid discs: m_t = m_eff / 3.
  const double m1 = 2.0, r1 = 0.3, m2 = 5.0, r2 = 0.7;
  const double mt = tangential_effective_mass(m1, m2, r1, r2, 0.5 * m1 * r1 * r1,
                                              0.5 * m2 * r2 * r2);
  EXPECT_NEAR(mt, effective_mass(m1, m2) / 3.0, 1e-15);
  // Disc on a rigid wall: 1/m_t = 1/m + r^2/I = 3/m.
  EXPECT_NEAR(tangential_effective_mass(m1, INFINITY, r1, 0.0, 0.5 * m1 * r1 * r1, INFINITY),
              m1 / 3.0, 1e-15);
}

TEST(contact_masses, TangentialMassOverAnyRangeOfMagnitudes) {
  // The one-division form for two discs agrees with the term-by-term sum of compliances, also
  // where the products of the masses and inertias would underflow or overflow (the term-by-term
  // sum is then used), and for inertias other than that of a solid disc.
  auto reference = [](double m1, double m2, double r1, double r2, double i1, double i2) {
    return 1.0 / (1.0 / m1 + 1.0 / m2 + r1 * r1 / i1 + r2 * r2 / i2);
  };
  for (double scale : {1e-120, 1e-30, 1.0, 1e30, 1e120}) {
    const double m1 = 2.0 * scale, m2 = 5.0 * scale, r1 = 0.3, r2 = 0.7;
    const double i1 = m1 * r1 * r1, i2 = 0.1 * m2 * r2 * r2;  // a ring and a small hub
    const double mt = tangential_effective_mass(m1, m2, r1, r2, i1, i2);
    EXPECT_NEAR(mt, reference(m1, m2, r1, r2, i1, i2), 1e-14 * mt) << "scale " << scale;
  }
  // A point contact (zero radii): the plain effective mass.
  EXPECT_NEAR(tangential_effective_mass(2.0, 5.0, 0.0, 0.0, 1.0, 1.0), effective_mass(2.0, 5.0),
              1e-15);
}

TEST(contact_time_step, Formula) {
  EXPECT_DOUBLE_EQ(critical_time_step(4.0, 1.0, 0.0), 1.0);  // 2 / omega, omega = 2
  EXPECT_DOUBLE_EQ(critical_time_step(4.0, 1.0, 0.75), (2.0 / 2.0) * (1.25 - 0.75));
}

TEST(contact_tangential, PureStickSpring) {
  const Vector2d n(0.6, 0.8);
  const Vector2d t(-0.8, 0.6);
  const Vector2d v = 1e-3 * t;
  const double dt = 1e-4, kt = 1e5;
  Vector2d xi = Vector2d::Zero();
  TangentialResult r{};
  for (int s = 0; s < 100; ++s) {
    r = tangential_force(xi, n, v, dt, kt, 0.0, 0.5, 1e3);
    xi = r.spring;
    ASSERT_FALSE(r.sliding);
    ASSERT_EQ(r.friction_dissipation, 0.0);
  }
  const Vector2d expected = -kt * v * dt * 100;
  EXPECT_NEAR((r.force - expected).norm(), 0.0, 1e-12 * expected.norm());
  // The dashpot adds -c_t v_t.
  const auto d = tangential_force(xi, n, v, dt, kt, 50.0, 0.5, 1e3);
  EXPECT_NEAR((d.force - (-kt * d.spring - 50.0 * v)).norm(), 0.0, 1e-12);
}

TEST(contact_tangential, CoulombCapAndRescale) {
  const Vector2d n(0.0, 1.0);
  const Vector2d v(2.0, 0.0);
  const double kt = 1e6, mu = 0.4, fn = 100.0, dt = 1e-3;
  const auto r = tangential_force(Vector2d::Zero(), n, v, dt, kt, 10.0, mu, fn);
  ASSERT_TRUE(r.sliding);
  EXPECT_DOUBLE_EQ(r.force.norm(), mu * fn);
  EXPECT_DOUBLE_EQ(r.force.x(), -mu * fn);  // opposes the relative slip
  EXPECT_DOUBLE_EQ(kt * r.spring.norm(), mu * fn);
  // Force times slip: the trial elongation was v dt = 2e-3, the spring keeps mu fn / kt = 4e-5.
  EXPECT_NEAR(r.friction_dissipation, mu * fn * (v.x() * dt - mu * fn / kt), 1e-12);
  // Continued sliding stays on the cap with the spring at the limit.
  const auto r2 = tangential_force(r.spring, n, v, dt, kt, 10.0, mu, fn);
  EXPECT_TRUE(r2.sliding);
  EXPECT_DOUBLE_EQ(kt * r2.spring.norm(), mu * fn);
  // No normal force, no friction.
  const auto r0 = tangential_force(r.spring, n, v, dt, kt, 10.0, mu, 0.0);
  EXPECT_EQ(r0.force.norm(), 0.0);
  EXPECT_EQ(r0.spring.norm(), 0.0);
}

TEST(contact_tangential, RotationKeepsLength) {
  const Vector2d xi(0.0, 2e-3);  // tangent to n = (1, 0)
  const double a = 0.3;          // the pair has turned by 0.3 rad
  const Vector2d n(std::cos(a), std::sin(a));
  const auto r = tangential_force(xi, n, Vector2d::Zero(), 1e-4, 1e5, 0.0, 10.0, 1e6);
  EXPECT_NEAR(r.spring.norm(), xi.norm(), 1e-18);
  EXPECT_NEAR(r.spring.dot(n), 0.0, 1e-18);
  EXPECT_GT(r.spring.dot(xi), 0.0);  // same sense as before
}

TEST(contact_tangential, RotationOfASpringWithANormalPart) {
  // A spring that has gained a normal part (the pair turned) is projected on the tangent line and
  // rescaled to its old length, on the side of its tangential part.
  const Vector2d n(0.6, 0.8), t(-0.8, 0.6);
  for (double s : {1.0, -1.0}) {
    const Vector2d xi = 3e-4 * n + s * 4e-4 * t;  // |xi| = 5e-4
    const auto r = tangential_force(xi, n, Vector2d::Zero(), 1e-4, 1e5, 0.0, 10.0, 1e6);
    EXPECT_FALSE(r.sliding);
    EXPECT_NEAR((r.spring - s * 5e-4 * t).norm(), 0.0, 1e-18);
    EXPECT_NEAR((r.force + 1e5 * r.spring).norm(), 0.0, 1e-13);
  }
  // A spring along the normal has no tangential direction to keep: it is dropped.
  const auto r = tangential_force(2e-4 * Vector2d(1.0, 0.0), Vector2d(1.0, 0.0), Vector2d::Zero(),
                                  1e-4, 1e5, 0.0, 10.0, 1e6);
  EXPECT_EQ(r.spring.norm(), 0.0);
  EXPECT_EQ(r.force.norm(), 0.0);
}

TEST(contact_tangential, CapIsTheNormOfTheTrialForce) {
  // Just below and just above mu F_n the law sticks and slides: the test is on |F_t|.
  const Vector2d n(0.6, 0.8), t(-0.8, 0.6);
  const double kt = 1e5, mu = 0.5, fn = 100.0;
  const double limit = mu * fn / kt;  // elongation at the cap
  const auto below =
      tangential_force((1.0 - 1e-9) * limit * t, n, Vector2d::Zero(), 1e-4, kt, 0.0, mu, fn);
  EXPECT_FALSE(below.sliding);
  EXPECT_EQ(below.friction_dissipation, 0.0);
  const auto above =
      tangential_force((1.0 + 1e-9) * limit * t, n, Vector2d::Zero(), 1e-4, kt, 0.0, mu, fn);
  EXPECT_TRUE(above.sliding);
  EXPECT_DOUBLE_EQ(above.force.norm(), mu * fn);
  EXPECT_GT(above.friction_dissipation, 0.0);
}

TEST(contact_tangential, NewtonsThirdLawFromTheOtherSide) {
  // Seen from disc 2 the normal, the relative velocity and the spring all change sign, so the
  // force on "disc 2" (now disc 1) is the opposite: action equals reaction.
  const Vector2d n(0.6, 0.8), xi(-4e-4, 3e-4), v(-0.08, 0.06);
  for (double fn : {1e3, 10.0}) {  // sticking, then sliding
    const auto a = tangential_force(xi, n, v, 1e-3, 1e5, 20.0, 0.5, fn);
    const auto b = tangential_force(-xi, -n, -v, 1e-3, 1e5, 20.0, 0.5, fn);
    EXPECT_EQ(a.sliding, b.sliding);
    EXPECT_NEAR((a.force + b.force).norm(), 0.0, 1e-13);
    EXPECT_NEAR((a.spring + b.spring).norm(), 0.0, 1e-18);
    EXPECT_DOUBLE_EQ(a.friction_dissipation, b.friction_dissipation);
  }
}

// contact_force (core/contact/contact_force.h): the whole law of one contact, by hand.
ContactState approaching_pair() {
  // Two discs, r = 0.1 m each, overlap 1 mm, approaching at 2 m/s, sliding 1 m/s tangentially.
  ContactState c;
  c.kin = disc_pair_kinematics({0, 0}, {1, 0}, 0.0, 0.1, {0.199, 0}, {-1, 1}, 0.0, 0.1);
  c.m_eff = 2.0;
  c.m_t = 2.0 / 3.0;
  c.r1 = c.r2 = 0.1;
  c.i_eff = 0.005;
  return c;
}

TEST(contact_force, NormalSpringDashpotAndLedgerTerms) {
  // No friction, no tangential spring: f = (k delta + c delta_dot) n, c = 2 zeta sqrt(m k).
  ContactLaw law;
  law.zeta_n = 0.3;
  law.k_n = 1e6;
  const ContactState c = approaching_pair();
  ASSERT_NEAR(c.kin.overlap, 1e-3, 1e-15);
  ASSERT_NEAR(c.kin.overlap_rate, 2.0, 1e-15);
  const ContactForce f = contact_force(law, c, 1e-5);
  const double c_n = 2.0 * 0.3 * std::sqrt(2.0 * 1e6);
  EXPECT_NEAR(f.force.x(), 1e6 * 1e-3 + c_n * 2.0, 1e-9);
  EXPECT_NEAR(f.force.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.damping_normal, c_n * 2.0, 1e-9);
  EXPECT_NEAR(f.spring_normal, 0.5 * 1e6 * 1e-6, 1e-15);
  EXPECT_EQ(f.spring_tangential, 0.0);
  EXPECT_EQ(f.friction, 0.0);
  EXPECT_EQ(f.spring, Vector2d::Zero());
  // A force along the line of centres has no moment about either centre.
  EXPECT_NEAR(f.torque_1, 0.0, 1e-12);
  EXPECT_NEAR(f.torque_2, 0.0, 1e-12);
}

TEST(contact_force, SlidingIsCappedAndTheLedgerKeepsTheLoss) {
  // mu = 0.5 caps the tangential force at 0.5 f_n; the sliding loss is booked and the spring
  // is reset to the cap, so fixed = -(spring change + loss).
  ContactLaw law;
  law.k_n = 1e6;
  law.k_t = 2e5;
  law.mu = 0.5;
  const ContactState c = approaching_pair();
  const double dt = 1e-2;   // v_t dt = 10 mm: the trial force k_t xi = 2000 N > mu f_n = 500 N
  const ContactForce f = contact_force(law, c, dt);
  const double f_n = 1e6 * 1e-3;
  EXPECT_NEAR(f.tangential_force.norm(), 0.5 * f_n, 1e-9);
  EXPECT_NEAR(f.tangential_force.y(), -0.5 * f_n, 1e-9);   // opposes the slip of disc 2 (+y)
  EXPECT_NEAR(f.spring.norm(), 0.5 * f_n / 2e5, 1e-15);
  EXPECT_NEAR(f.spring_tangential, 0.5 * 2e5 * f.spring.squaredNorm(), 1e-15);
  EXPECT_GT(f.friction, 0.0);
  EXPECT_NEAR(f.tangential_fixed, -(f.spring_tangential + f.friction), 1e-15);
  // The tangential force at the rim turns both discs the same way: equal torques r f_t.
  EXPECT_NEAR(f.torque_1, f.torque_2, 1e-9);
  EXPECT_NEAR(std::abs(f.torque_2), 0.1 * 0.5 * f_n, 1e-9);
}

TEST(contact_force, RollingTorqueOpposesTheSpinAndCannotReverseIt) {
  ContactLaw law;
  law.k_n = 1e6;
  law.rolling_resistance = 0.1;
  ContactState c = approaching_pair();
  c.omega_rel = 2.0;
  const double f_n = 1e6 * 1e-3;
  // Disc-disc: r_eff = r1 r2 / (r1 + r2) = 0.05 m; M = mu_r r_eff f_n = 5 N m against the spin.
  ContactForce f = contact_force(law, c, 1e-5);
  EXPECT_NEAR(f.rolling_torque, -0.1 * 0.05 * f_n, 1e-12);
  EXPECT_NEAR(f.torque_2, -0.1 * 0.05 * f_n, 1e-9);
  EXPECT_NEAR(f.torque_1, 0.1 * 0.05 * f_n, 1e-9);
  // Against a surface the rolling radius is the disc's own (r2 = 0.1 m).
  c.surface = true;
  f = contact_force(law, c, 1e-5);
  EXPECT_NEAR(f.rolling_torque, -0.1 * 0.1 * f_n, 1e-12);
  // A slow spin: the cap |omega| i_eff / dt = 1e-4 * 0.005 / 1e-5 = 0.05 N m holds it.
  c.omega_rel = -1e-4;
  f = contact_force(law, c, 1e-5);
  EXPECT_NEAR(f.rolling_torque, 1e-4 * 0.005 / 1e-5, 1e-12);
}

}  // namespace
}  // namespace iw
