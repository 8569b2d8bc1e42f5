// The wall as a rigid block (core/stability/rigid_block.h) against closed forms: section
// properties of a rectangle and a trapezoid, the static checks by hand, a Coulomb block sliding
// under an impulse (d = v0^2 / (2 mu g), Newmark 1965) and the overturning threshold of a
// rocking block (Housner 1963), within 2 % (docs/design-checks.md, "Validation rows").
#include "core/fem/mesh.h"
#include "core/stability/rigid_block.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace iw {
namespace {

constexpr double kG = 9.81;

RigidBlock rectangle_block(double width, double height) {
  const FeMesh mesh = test::structured_rectangle(width, height, 8, 16, 1);
  return rigid_block_of(mesh, 2400.0, 1.0, kG);
}

TEST(rigid_block, SectionPropertiesOfARectangleAndATrapezoid) {
  const double b = 0.5, h = 1.0, rho = 2400.0;
  const RigidBlock r = rectangle_block(b, h);
  EXPECT_NEAR(r.mass, rho * b * h, 1e-9 * rho);
  EXPECT_NEAR(r.xc, b / 2, 1e-12);
  EXPECT_NEAR(r.yc, h / 2, 1e-12);
  EXPECT_NEAR(r.inertia_c, rho * b * h * (b * b + h * h) / 12.0, 1e-9 * r.inertia_c);
  EXPECT_DOUBLE_EQ(r.x_left, 0.0);
  EXPECT_DOUBLE_EQ(r.x_right, b);
  // A trapezoid (base 0.5, top 0.3, height 1, the right side vertical): centroid by hand.
  FeMesh t;
  t.nodes.resize(4, 2);
  t.nodes << 0.0, 0.0, 0.5, 0.0, 0.5, 1.0, 0.2, 1.0;
  t.elements.resize(2, 3);
  t.elements << 0, 1, 2, 0, 2, 3;
  const RigidBlock q = rigid_block_of(t, rho, 1.0, kG);
  const double area = 0.5 * (0.5 + 0.3) * 1.0;
  EXPECT_NEAR(q.mass, rho * area, 1e-9);
  // Rectangle [0.2, 0.5] x [0, 1] plus the triangle (0,0), (0.2,0), (0.2,1).
  const double xc = (0.3 * 0.35 + 0.1 * (0.4 / 3.0)) / area;
  const double yc = (0.3 * 0.5 + 0.1 * (1.0 / 3.0)) / area;
  EXPECT_NEAR(q.xc, xc, 1e-12);
  EXPECT_NEAR(q.yc, yc, 1e-12);
}

TEST(rigid_block, StaticChecksByHand) {
  // Rectangle 0.5 x 1, W = 11772 N; P = 2 kN to +x at 0.4 m above the base, 1 kN down at
  // x = 0.1 (on the heel side of the right toe).
  const RigidBlock b = rectangle_block(0.5, 1.0);
  const double w = b.weight(), p = 2000.0, q = 1000.0;
  ResultantLoad l;
  l.fx = p;
  l.y_fx = 0.4 * p;
  l.fy = -q;
  l.x_fy = 0.1 * -q;
  const StaticStability s = static_stability(b, l, 0.6);
  EXPECT_EQ(s.toe_side, 1);
  EXPECT_NEAR(s.normal, w + q, 1e-9);
  EXPECT_NEAR(s.overturning, 0.4 * p, 1e-9);
  EXPECT_NEAR(s.resisting, w * 0.25 + q * 0.4, 1e-9);
  EXPECT_NEAR(s.fs_overturning, (w * 0.25 + q * 0.4) / (0.4 * p), 1e-9);
  EXPECT_NEAR(s.fs_sliding, 0.6 * (w + q) / p, 1e-9);
  const double a = (w * 0.25 + q * 0.4 - 0.4 * p) / (w + q);
  EXPECT_NEAR(s.from_toe, a, 1e-12);
  EXPECT_NEAR(s.eccentricity, 0.25 - a, 1e-12);
  ASSERT_LE(std::abs(s.eccentricity), 0.5 / 6.0);
  EXPECT_NEAR(s.q_max, (w + q) / 0.5 * (1 + 6 * (0.25 - a) / 0.5), 1e-6);
  // Mirrored: the same load to -x tips about the left toe with the same factors.
  ResultantLoad m;
  m.fx = -p;
  m.y_fx = 0.4 * -p;
  m.fy = -q;
  m.x_fy = 0.4 * -q;   // at x = 0.4, as 0.1 from the right toe is from the left one
  const StaticStability sm = static_stability(b, m, 0.6);
  EXPECT_EQ(sm.toe_side, -1);
  EXPECT_NEAR(sm.fs_overturning, s.fs_overturning, 1e-9);
  EXPECT_NEAR(sm.eccentricity, s.eccentricity, 1e-12);
  // Outside the middle third: a larger thrust, triangular pressure 2 N / (3 a).
  l.fx = 6000.0;
  l.y_fx = 0.4 * 6000.0;
  const StaticStability big = static_stability(b, l, 0.6);
  ASSERT_GT(big.eccentricity, 0.5 / 6.0);
  EXPECT_NEAR(big.q_max, 2.0 * big.normal / (3.0 * big.from_toe), 1e-6);
}

TEST(rigid_block, CoulombBlockSlidesTheClosedFormDistanceUnderAnImpulse) {
  // Newmark's sliding block: v0 = J / M, d = v0^2 / (2 mu g), for an impulse far above mu N.
  const RigidBlock b = rectangle_block(0.5, 1.0);
  const double mu = 0.6, v0 = 0.5;
  const double j = b.mass * v0;
  const double d = v0 * v0 / (2 * mu * kG);
  const SlidingResponse r = coulomb_sliding(b, single_impulse(j, 0.2, 1e-4, 1e-4, 1.0), mu);
  EXPECT_NEAR(r.max_displacement, d, 0.02 * d);
  std::printf("slide ratio %.6f\n", r.max_displacement / d);
  EXPECT_NEAR(r.final_displacement, d, 0.02 * d);
  EXPECT_NEAR(r.max_velocity, v0, 0.02 * v0);
  EXPECT_GE(r.first_slip, 0.0);
  // Below the friction limit it never slides.
  WallLoadHistory small = single_impulse(0.0, 0.2, 1e-3, 1e-3, 0.1);
  small.fx[0] = 0.9 * mu * b.weight();
  EXPECT_EQ(coulomb_sliding(b, small, mu).max_displacement, 0.0);
}

TEST(rigid_block, RockingBlockOverturnsAtHousnersThreshold) {
  // Housner (1963): a rectangle of half-width bh, half-height hh, R = sqrt(bh^2 + hh^2),
  // alpha = atan(bh / hh), I_O = 4/3 M R^2, p^2 = 3 g / (4 R), overturns from rest on its base
  // when omega0 > p sqrt(2 (1 - cos alpha)). An impulse J at height y gives I_O omega0 = J y.
  const double width = 0.5, height = 1.0;
  const RigidBlock b = rectangle_block(width, height);
  const double bh = width / 2, hh = height / 2, rr = std::hypot(bh, hh);
  const double alpha = std::atan(bh / hh);
  const double p = std::sqrt(3.0 * kG / (4.0 * rr));
  const double omega_c = p * std::sqrt(2.0 * (1.0 - std::cos(alpha)));
  const double io = 4.0 / 3.0 * b.mass * rr * rr;
  const double y = 0.9 * height;
  const double j_c = io * omega_c / y;
  auto overturns = [&](double j) {
    return housner_rocking(b, single_impulse(j, y, 1e-5, 1e-3, 4.0)).overturned;
  };
  EXPECT_FALSE(overturns(0.98 * j_c));
  EXPECT_TRUE(overturns(1.02 * j_c));
  // The threshold found by bisection, within 2 %.
  double lo = 0.5 * j_c, hi = 2.0 * j_c;
  for (int it = 0; it < 30; ++it) (overturns(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  EXPECT_NEAR(0.5 * (lo + hi), j_c, 0.02 * j_c);
  std::printf("threshold ratio %.6f\n", 0.5 * (lo + hi) / j_c);
  const RockingResponse r = housner_rocking(b, single_impulse(0.98 * j_c, y, 1e-5, 1e-3, 4.0));
  EXPECT_NEAR(r.alpha_right, alpha, 1e-9);
  EXPECT_GT(r.max_rotation, 0.5 * alpha);
  EXPECT_LT(r.max_rotation, alpha);
  EXPECT_GE(r.impacts, 1);
}

TEST(rigid_block, ImpulseFactorIsTheImpulseThatWouldTipTheBlockOver) {
  // Half of Housner's overturning impulse: the block rocks and lands; the factor read from its
  // largest rotation is the factor that would tip it over, 2, within 2 %.
  const RigidBlock b = rectangle_block(0.5, 1.0);
  const double rr = std::hypot(0.25, 0.5), alpha = std::atan(0.5);
  const double omega_c = std::sqrt(3.0 * kG / (4.0 * rr)) * std::sqrt(2.0 * (1.0 - std::cos(alpha)));
  const double y = 0.9, j_c = 4.0 / 3.0 * b.mass * rr * rr * omega_c / y;
  const RockingResponse r = housner_rocking(b, single_impulse(0.5 * j_c, y, 1e-5, 1e-3, 2.0));
  ASSERT_FALSE(r.overturned);
  EXPECT_NEAR(rocking_impulse_factor(r), 2.0, 0.04);
  EXPECT_GT(r.max_right, 0.0);
  // A block pushed the other way rocks about its left corner, and the factor reads that side.
  const RockingResponse l = housner_rocking(b, single_impulse(-0.5 * j_c, y, 1e-5, 1e-3, 2.0));
  EXPECT_GT(l.max_left, 0.0);
  EXPECT_NEAR(rocking_impulse_factor(l), 2.0, 0.04);
  RockingResponse none;
  EXPECT_GT(rocking_impulse_factor(none), 1e20);
}

TEST(rigid_block, LandingKeepsHousnersAngularVelocityRatio) {
  // For a rectangle omega' / omega = 1 - 3/2 sin^2 alpha.
  const RigidBlock b = rectangle_block(0.5, 1.0);
  const double alpha = std::atan(0.25 / 0.5);
  const double expected = 1.0 - 1.5 * std::sin(alpha) * std::sin(alpha);
  EXPECT_NEAR(rocking_impact_ratio(b, true), expected, 1e-9);
  EXPECT_NEAR(rocking_impact_ratio(b, false), expected, 1e-9);
}

TEST(rigid_block, ABlockUnderASubcriticalMomentStaysOnItsBase) {
  // A steady push whose moment about the toe is below the weight's: no uplift.
  const RigidBlock b = rectangle_block(0.5, 1.0);
  WallLoadHistory h = single_impulse(0.0, 0.5, 1e-2, 1e-2, 0.5);
  for (std::size_t k = 0; k < h.size(); ++k) {
    h.fx[k] = 0.95 * b.weight() * 0.25 / 0.5;
    h.y_fx[k] = 0.5 * h.fx[k];
  }
  const RockingResponse r = housner_rocking(b, h);
  EXPECT_EQ(r.max_rotation, 0.0);
  EXPECT_LT(r.first_uplift, 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) {
    h.fx[k] *= 1.1 / 0.95;
    h.y_fx[k] = 0.5 * h.fx[k];
  }
  EXPECT_GT(housner_rocking(b, h).max_rotation, 0.0);
}

}  // namespace
}  // namespace iw
