// A wall on a frictional base ([[supports]] type = "frictional", core/fem/foundation.h) against
// closed forms of a block on a Winkler foundation with Coulomb friction:
//  - at rest under its weight it settles W / (k_v B t), the base carries N = W, and the steps
//    are not solved (the static start is the base's equilibrium);
//  - under a horizontal pulse it slides as a block on an elastic-perfectly-plastic tangential
//    spring: within 0.5 % of that closed form, and within 2 % of the rigid-plastic block
//    (v0^2 / (2 mu g) after the pulse) on a stiff base;
//  - under a slowly growing horizontal load its heel lifts when the base resultant leaves the
//    middle third (e = B / 6, the linear base pressure of a Winkler foundation reaching zero),
//    and then tilts as a rigid block on a tensionless Winkler foundation;
//  - a run stopped after it slid and resumed from its checkpoint ends bitwise as the whole.
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/checkpoint.h"
#include "core/sim/fe_analysis.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace iw {
namespace {

constexpr double kG = 9.81, kRho = 2400.0, kB = 2.0, kH = 0.4, kMu = 0.5;

// A 2 m x 0.4 m concrete block on a frictional base, under its weight, and under a horizontal
// body force `ax` [m/s^2] with the time function `time` (a TOML inline table).
std::string block_scene(double subgrade, double ax, const std::string& time, double duration,
                        double dt, double mu = kMu, double youngs = 30e9) {
  return R"(
[[materials]]
name = "c"
E = )" + std::to_string(youngs) + R"(
nu = 0.2
rho = 2400.0
[[bodies]]
name = "block"
material = "c"
plane = "strain"
[bodies.geometry]
type = "rectangle"
origin = [0.0, 0.0]
width = 2.0
height = 0.4
element_size = 0.1
[[supports]]
set = "bottom"
type = "frictional"
mu = )" + std::to_string(mu) + R"(
subgrade_modulus = )" + std::to_string(subgrade) + R"(
[[loads]]
type = "gravity"
acceleration = [0.0, -9.81]
[[loads]]
type = "gravity"
acceleration = [)" + std::to_string(ax) + R"(, 0.0]
time = )" + time + R"(
[analysis.transient]
duration = )" + std::to_string(duration) + R"(
dt = )" + std::to_string(dt) + R"(
initial = "static"
[output]
probe_every = 5
[[output.sections]]
name = "base"
set = "bottom"
)";
}

FeRunResult run(const std::string& text) {
  const Scene scene = load_scene_text(text, "block.toml");
  FeAnalysis a(scene, mesh_scene_body(scene));
  return a.run(nullptr);
}

TEST(frictional_base, AtRestItSettlesByItsWeightOverTheSubgradeModulusAndIsNotSolved) {
  const double k = 1e9;
  const Scene scene =
      load_scene_text(block_scene(k, 0.0, "{ type = \"constant\" }", 0.01, 2e-5), "block.toml");
  FeAnalysis a(scene, mesh_scene_body(scene));
  const FeRunResult r = a.run(nullptr);
  ASSERT_TRUE(r.base_motion.has_value());
  // Settlement: the base springs carry W, so their weighted mean compression is W / (k_v B t).
  const Eigen::VectorXd u = a.displacement();
  const FeMesh& mesh = a.model().mesh();
  double sum = 0.0, weight = 0.0;
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    if (mesh.nodes(n, 1) != 0.0) continue;
    const double w = (mesh.nodes(n, 0) == 0.0 || mesh.nodes(n, 0) == kB) ? 0.5 : 1.0;
    sum += w * u(2 * n + 1);
    weight += w;
  }
  const double settlement = kRho * kH * kG / k;   // W / (k_v B) with W = rho B H g
  EXPECT_NEAR(-sum / weight, settlement, 1e-3 * settlement);
  EXPECT_EQ(r.steps_at_rest, r.steps);
  const double w = kRho * kB * kH * kG;   // per metre
  ASSERT_FALSE(r.sections.empty());
  EXPECT_NEAR(r.sections[0].normal.back(), w, 1e-6 * w);
  EXPECT_NEAR(r.sections[0].shear.back(), 0.0, 1e-6 * w);
  EXPECT_EQ(r.base_motion->uplift.back(), 0.0);
  EXPECT_NEAR(r.base_motion->rotation.back(), 0.0, 1e-12);
}

// The block on a tangential spring K = k_h B (t = 1 m) capped at mu W: it sticks until K x
// reaches mu W, slides with (F - mu W) / M to the pulse's end, then decelerates at mu g; once
// stopped it springs back by mu W / K to the spring's anchor.
double elastic_plastic_slide(double k, double ax, double tau) {
  const double m = kRho * kB * kH, w = m * kG, f = m * ax, stiff = k * kB;
  const double omega = std::sqrt(stiff / m), c = 1.0 - kMu * w / f;
  const double t1 = std::acos(c) / omega;
  const double x1 = f / stiff * (1.0 - c), v1 = f / (m * omega) * std::sin(omega * t1);
  const double a = (f - kMu * w) / m, rest = tau - t1;
  const double x = x1 + v1 * rest + 0.5 * a * rest * rest, v = v1 + a * rest;
  return x + v * v / (2.0 * kMu * kG) - kMu * w / stiff;
}

double slide_of(const FeRunResult& r) {
  return r.base_motion->slide.back() - r.base_motion->slide.front();
}

TEST(frictional_base, APulseSlidesItAsABlockOnAnElasticPlasticCoulombSpring) {
  const double ax = 2.0 * kG, tau = 0.02;
  for (const double k : {1e8, 1e9}) {
    const FeRunResult r = run(block_scene(
        k, ax, "{ type = \"pulse\", t0 = 0.001, duration = 0.02 }", 0.25, 2e-5));
    const double expected = elastic_plastic_slide(k, ax, tau);
    EXPECT_NEAR(slide_of(r), expected, 0.005 * expected) << "k_v = " << k;
    // The base carries mu N while it slides, N = W.
    const SectionHistory& s = r.sections[0];
    const std::size_t mid = s.t.size() / 8;   // t ~ 0.03 s, after the pulse, still sliding
    ASSERT_GT(s.t[mid], 0.021);
    ASSERT_LT(s.t[mid], 0.06);
    EXPECT_NEAR(-s.shear[mid] / s.normal[mid], kMu, 1e-6) << "at t = " << s.t[mid];
  }
}

TEST(frictional_base, OnAStiffBaseThePulseSlidesItAsARigidPlasticBlock) {
  const double ax = 2.0 * kG, tau = 0.02;
  const FeRunResult r =
      run(block_scene(1e10, ax, "{ type = \"pulse\", t0 = 0.001, duration = 0.02 }", 0.25, 1e-5));
  const double a = ax - kMu * kG, v0 = a * tau;
  const double expected = 0.5 * a * tau * tau + v0 * v0 / (2.0 * kMu * kG);
  EXPECT_NEAR(slide_of(r), expected, 0.02 * expected);
}

TEST(frictional_base, ItsHeelLiftsWhenTheBaseResultantLeavesTheMiddleThird) {
  // A horizontal body force a on the centroid at h = H / 2 puts the resultant at
  // e = a h / g from the base's centre: the heel opens at e = B / 6, a = g B / (6 h).
  const double onset = kG * kB / (6.0 * 0.5 * kH);
  const double top = 1.5 * onset, ramp = 0.3;
  // Friction high enough to hold it from sliding (a / g reaches 2.5), and the block far
  // stiffer than its base (E = 1e13 Pa, k_v = 1e8 Pa/m: its Winkler length (4 E I / k_v)^(1/4)
  // is 6.8 m, 3.4 times its length), so that it tilts as a rigid block.
  const double k = 1e8;
  const FeRunResult r = run(block_scene(
      k, top, "{ type = \"ramp\", t0 = 0.0, duration = " + std::to_string(ramp) + " }", ramp,
      2e-5, 5.0, 1e13));
  const BaseMotionHistory& m = *r.base_motion;
  std::size_t first = 0;
  while (first < m.t.size() && m.uplift[first] == 0.0) ++first;
  ASSERT_LT(first, m.t.size()) << "the heel never lifted";
  const double lifted_at = top * m.t[first] / ramp;
  EXPECT_NEAR(lifted_at, onset, 0.02 * onset);
  // Beyond it the base is a tensionless Winkler foundation under a rigid block: it presses over
  // c = 3 (B/2 - e) with a triangle q_max = 2 W / c, tilting theta = q_max / (k_v c) =
  // 2 W / (k_v c^2) (a base that held tension would tilt 12 W e / (k_v B^3), 16 % less here).
  const double w = kRho * kB * kH * kG, e = top * 0.5 * kH / kG, c = 3.0 * (0.5 * kB - e);
  const double tilt = 2.0 * w / (k * c * c);   // > 0: toward +x, the way the load pushes
  EXPECT_NEAR(m.rotation.back(), tilt, 0.03 * tilt);
  EXPECT_NEAR(m.uplift.back(), 1.0 - c / kB, 0.03);
  // Held by the friction: no slip, only the tangential springs' stretch under the pressed
  // length c, F / (k_h c) with F = M a (k_h = k_v).
  const double stretch = w * top / kG / (k * c);
  EXPECT_GT(slide_of(r), 0.5 * stretch);
  EXPECT_LT(slide_of(r), 1.5 * stretch);

}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 8) == 0);
}

TEST(frictional_base, ARunStoppedAfterItSlidResumesBitwise) {
  const Scene scene = load_scene_text(
      block_scene(1e9, 2.0 * kG, "{ type = \"pulse\", t0 = 0.001, duration = 0.02 }", 0.12,
                  2e-5),
      "block.toml");
  const FeMesh mesh = mesh_scene_body(scene);
  FeAnalysis whole(scene, mesh);
  const FeRunResult a = whole.run(nullptr);

  FeAnalysis first(scene, mesh);
  std::atomic<bool> cancel{false};
  std::string state;
  first.set_cancel_flag(&cancel);
  first.set_checkpoint_sink(&state);
  const FeRunResult stopped = first.run(nullptr, [&](double f) {
    // t = 0.096 s: it has slid and stopped, its base held by the friction's anchors
    if (f >= 0.8) cancel = true;
  });
  ASSERT_TRUE(stopped.cancelled);
  ASSERT_GT(std::abs(stopped.base_motion->slide.back() - stopped.base_motion->slide.front()),
            1e-4);
  CheckpointReader in(std::move(state), "test checkpoint");
  ResultsPosition unused;
  ASSERT_FALSE(get_position(in, unused));
  FeAnalysis second(scene, mesh);
  const FeRunResult b = second.run(nullptr, {}, &in);
  EXPECT_TRUE(in.at_end());
  const Eigen::VectorXd ua = whole.displacement(), ub = second.displacement();
  EXPECT_TRUE(same_bits(std::vector<double>(ua.data(), ua.data() + ua.size()),
                        std::vector<double>(ub.data(), ub.data() + ub.size())));
  EXPECT_TRUE(same_bits(a.base_motion->slide, b.base_motion->slide));
  EXPECT_TRUE(same_bits(a.base_motion->rotation, b.base_motion->rotation));
  EXPECT_TRUE(same_bits(a.sections[0].shear, b.sections[0].shear));
}

// Each refusal names the key and says what would do.
std::string refusal(const std::string& text) {
  try {
    const Scene scene = load_scene_text(text, "block.toml");
    FeAnalysis a(scene, mesh_scene_body(scene));
    (void)a.run(nullptr);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(frictional_base, BadBasesAreRefusedWithTheKeyAndTheRemedy) {
  const std::string ok = block_scene(1e9, 0.0, "{ type = \"constant\" }", 0.001, 2e-5);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = ok;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  // Not a flat base: the block's left side.
  EXPECT_NE(refusal(with("set = \"bottom\"\ntype", "set = \"left\"\ntype"))
                .find("supports[0].set: edge set 'left' is not a flat horizontal base"),
            std::string::npos);
  // No weight.
  {
    std::string t = ok;
    const std::size_t from = t.find("[[loads]]"), to = t.find("[analysis.transient]");
    ASSERT_NE(from, std::string::npos);
    t.erase(from, to - from);
    EXPECT_NE(refusal(t).find("needs its weight: add a [[loads]] table with type = \"gravity\""),
              std::string::npos)
        << refusal(t);
  }
  // A step too long for the explicit base springs.
  const std::string long_step = refusal(with("dt = " + std::to_string(2e-5), "dt = 0.0005"));
  EXPECT_NE(long_step.find("analysis.transient.dt: 0.0005 s is too long for the frictional base"),
            std::string::npos)
      << long_step;
  // With another support.
  EXPECT_NE(refusal(with("[[loads]]", "[[supports]]\nset = \"left\"\nfix = [\"x\"]\n[[loads]]"))
                .find("a body on a frictional base has no other supports"),
            std::string::npos);
  // A fixed support's key on a frictional one.
  EXPECT_NE(refusal(with("mu = ", "fix = [\"x\"]\nmu = ")).find("fix"), std::string::npos);
}

}  // namespace
}  // namespace iw
