// The contact laws a scene sets from physical inputs. R_t, the practitioners' tangential
// restitution (docs/design.md, "Tangential restitution R_t"): the mapping to the tangential
// spring by hand, and a disc striking a rigid floor without spin
// at 30 and 60 degrees: where its contact sticks it leaves with R_t of its tangential velocity,
// where Coulomb's cap binds it leaves at the Coulomb limit. The Hertz line contact's approach
// by hand and its linear equivalent's energy (dem.stiffness = "materials").
#include "workflows/validation_dem.h"
#include "core/contact/contact_laws.h"
#include "core/dem/dem_system.h"
#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace iw {
namespace {

TEST(tangential_restitution, TheSpringRatioByHand) {
  // Undamped normal contact: omega t_c = pi. R_t = 2/3 leaves the contact point at rest
  // (beta = 0): a quarter period, k_t / k_n = (1/3) (1/2)^2 = 1/12.
  EXPECT_NEAR(clipped_contact_phase(0.0), std::numbers::pi, 1e-15);
  EXPECT_NEAR(tangential_stiffness_ratio_for_restitution(2.0 / 3.0, 0.0), 1.0 / 12.0, 1e-12);
  // R_t = 1/3: the contact point reversed, a half period: k_t / k_n = 1/3.
  EXPECT_NEAR(tangential_stiffness_ratio_for_restitution(1.0 / 3.0, 0.0), 1.0 / 3.0, 1e-12);
  EXPECT_EQ(tangential_stiffness_ratio_for_restitution(1.0, 0.0), 0.0);
  // Damped: the clipped force ends at omega_d t = pi - 2 asin(zeta).
  const double z = 0.2;
  EXPECT_NEAR(clipped_contact_phase(z), (std::numbers::pi - 2.0 * std::asin(z)) / std::sqrt(1 - z * z),
              1e-15);
  EXPECT_THROW((void)tangential_stiffness_ratio_for_restitution(0.3, 0.2), std::invalid_argument);
}

TEST(tangential_restitution, StickingContactsReturnRtAtFineSteps) {
  for (double angle : {30.0, 60.0})
    for (double r_t : {0.5, 0.8}) {
      const TangentialRebound out = dem_tangential_rebound(r_t, angle, 10.0, 0.005);
      // The cap ends the contact sliding as the normal force fades (1.9 % at 30 degrees).
      EXPECT_NEAR(out.tangential_ratio, r_t, 0.02 * r_t) << "angle " << angle << " R_t " << r_t;
    }
}

TEST(tangential_restitution, AtTheUsersStepRtStaysWithinFourPerCent) {
  // 8-10 steps per contact: where the contact starts and ends within a step moves the
  // tangential spring's phase (measured: -3.5 % to +2.8 %; docs/validation.md).
  for (double angle : {30.0, 60.0})
    for (double r_t : {0.5, 0.8}) {
      const TangentialRebound out = dem_tangential_rebound(r_t, angle, 10.0, 0.2);
      EXPECT_NEAR(out.tangential_ratio, r_t, 0.04 * r_t) << "angle " << angle << " R_t " << r_t;
    }
}

TEST(tangential_restitution, WhereTheCapBindsItIsTheCoulombLimit) {
  for (const auto& [angle, mu] : {std::pair{30.0, 0.1}, std::pair{60.0, 0.03}}) {
    const TangentialRebound out = dem_tangential_rebound(0.5, angle, mu, 0.2);
    const double a = angle * std::numbers::pi / 180.0;
    const double limit = 1.0 - mu * std::tan(a) * (1.0 + out.normal_ratio);
    EXPECT_NEAR(out.tangential_ratio, limit, 0.02 * limit) << "angle " << angle;
  }
}

TEST(line_contact, TheApproachOfTwoCylindersByHand) {
  // p = 1e5 N/m on two granite cylinders of 0.1 m (E 50 GPa, nu 0.25): c = 1.875e-11 1/Pa,
  // R = 0.05 m, b = sqrt(4 p R 2c / pi) = 4.886e-4 m, delta = (2 p / pi) 2c (ln(4 r / b) - 1/2).
  const double c = (1.0 - 0.25 * 0.25) / 50e9;
  const double b = std::sqrt(4.0 * 1e5 * 0.05 * 2.0 * c / std::numbers::pi);
  EXPECT_NEAR(b, 4.886e-4, 1e-7);
  const double delta = 2.0 * 1e5 / std::numbers::pi * 2.0 * c * (std::log(0.4 / b) - 0.5);
  EXPECT_NEAR(line_contact_approach(1e5, 0.1, c, 0.1, c), delta, 1e-12 * delta);
  EXPECT_NEAR(delta, 1.482e-5, 1e-8);
  // A rigid partner adds nothing of its own.
  EXPECT_NEAR(line_contact_approach(1e5, 0.1, c, 0.1, 0.0),
              2.0 * 1e5 / std::numbers::pi * c *
                  (std::log(0.4 / std::sqrt(4.0 * 1e5 * 0.05 * c / std::numbers::pi)) - 0.5),
              1e-18);
}

TEST(line_contact, TheEquivalentSpringStoresTheImpactEnergyAtTheSameApproach) {
  const double c = (1.0 - 0.25 * 0.25) / 50e9, m = 81.7, v = 5.0;
  const LineContactEquivalent q = line_contact_equivalent(m, v, 1.0, 0.1, c, 0.1, 0.0);
  // The work of the line contact up to the approach, by trapezoids on 200000 points.
  double work = 0.0, p_prev = 0.0, d_prev = 0.0;
  for (int i = 1; i <= 200000; ++i) {
    const double p = q.force * i / 200000.0, d = line_contact_approach(p, 0.1, c, 0.1, 0.0);
    work += 0.5 * (p + p_prev) * (d - d_prev);
    p_prev = p;
    d_prev = d;
  }
  EXPECT_NEAR(work, 0.5 * m * v * v, 1e-4 * 0.5 * m * v * v);
  EXPECT_NEAR(q.overlap, line_contact_approach(q.force, 0.1, c, 0.1, 0.0), 1e-12);
  EXPECT_NEAR(0.5 * q.k * q.overlap * q.overlap, 0.5 * m * v * v, 1e-9 * m * v * v);
  EXPECT_NEAR(q.duration, std::numbers::pi * std::sqrt(m / q.k), 1e-15);
}

TEST(contact_kinds, EachBoundaryContactTakesItsOwnStiffness) {
  // Two discs, each falling on its own floor with its own k_n (DemParameters::boundary_stiffness):
  // undamped (e_n = 1), each contact lasts pi sqrt(m / k) of its own k.
  const double k1 = 1e7, k2 = 4e7, rho = 2600.0, r = 0.1;
  Discs discs;
  discs.add_disc(0.0, r + 0.01, r, rho, 1.0, 0);
  discs.add_disc(5.0, r + 0.01, r, rho, 1.0, 0);
  discs.vy[0] = discs.vy[1] = -2.0;
  const double m = discs.mass[0];
  DemParameters p;
  p.normal_stiffness = k2;
  p.tangential_stiffness = 2.0 / 7.0 * k2;
  p.dt = 0.002 * std::numbers::pi * std::sqrt(m / k2);
  p.boundary_stiffness = {k1, k2};
  RigidPolyline a, b;
  a.points = {{-1.0, 0.0}, {1.0, 0.0}};
  a.boundary = 0;
  b.points = {{4.0, 0.0}, {6.0, 0.0}};
  b.boundary = 1;
  const ContactProperties floor{1.0, 0.9, 0.0, 0.0};
  DemSystem sim(discs, {floor}, {a, b}, {floor, floor}, p);
  double in_contact[2] = {0.0, 0.0};
  while (sim.time() < 0.2) {
    sim.step();
    for (int i = 0; i < 2; ++i)
      if (sim.discs().y[i] < r) in_contact[i] += p.dt;
  }
  EXPECT_NEAR(in_contact[0], std::numbers::pi * std::sqrt(m / k1), 0.01 * std::sqrt(m / k1));
  EXPECT_NEAR(in_contact[1], std::numbers::pi * std::sqrt(m / k2), 0.01 * std::sqrt(m / k2));
  // A table of the wrong size is refused.
  p.boundary_stiffness = {k1};
  EXPECT_THROW(DemSystem(discs, {floor}, {a, b}, {floor, floor}, p), InputError);
}

}  // namespace
}  // namespace iw
