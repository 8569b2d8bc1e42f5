// The design's sensitivity study without running a scene: the reruns' `--set` lines from the
// scene (DT halved; the element size or count; k_n through the stiffness or the overlap), the
// value a check is compared by, and the changes and the convergence flag as docs/accuracy.md
// states them.
#include "workflows/sensitivity.h"
#include "core/io/scene_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace iw {
namespace {

const char* kScene = R"(
[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400.0

[[bodies]]
name = "wall"
material = "concrete"
[bodies.geometry]
type = "trapezoid"
origin = [0.0, 0.0]
height = 1.0
base_width = 0.5
top_width = 0.3
element_count = 60

[[supports]]
set = "base"
fix = ["x", "y"]

[dem]
stiffness = "auto"
max_overlap = 0.02

[[dem.materials]]
name = "rock"

[[dem.discs]]
position = [-0.3, 0.5]
velocity = [5.0, 0.0]
radius = 0.1

[analysis.transient]
duration = 0.01
dt = 3e-6
)";

bool has(const SensitivityVariant& v, const std::string& line) {
  for (const auto& o : v.overrides)
    if (o == line) return true;
  return false;
}

TEST(sensitivity, TheRerunsHalveTheStepAndThenTheElementSizeOrDoubleKn) {
  const Scene scene = load_scene_text(kScene, "scene.toml");
  const std::vector<SensitivityVariant> v = sensitivity_variants(scene, scene.transient.dt);
  ASSERT_EQ(v.size(), 3u);
  for (const auto& x : v) EXPECT_TRUE(has(x, "analysis.transient.dt=1.5e-06")) << x.name;
  // An element count: 4x for half the size in 2D.
  EXPECT_TRUE(has(v[1], "bodies[0].geometry.element_count=240"));
  // "auto" stiffness goes as 1 / f^2: f / sqrt 2 doubles it.
  EXPECT_TRUE(has(v[2], "dem.max_overlap=0.0141421356"));
}

TEST(sensitivity, AGivenStiffnessAndElementSizeAreScaledDirectly) {
  std::string text = kScene;
  text.replace(text.find("element_count = 60"), 18, "element_size = 0.04");
  text.replace(text.find("stiffness = \"auto\"\nmax_overlap = 0.02"), 37, "stiffness = 2e9");
  const Scene given = load_scene_text(text, "s.toml");
  const std::vector<SensitivityVariant> v = sensitivity_variants(given, given.transient.dt);
  EXPECT_TRUE(has(v[1], "bodies[0].geometry.element_size=0.02"));
  EXPECT_TRUE(has(v[2], "dem.stiffness=4e+09"));
}

TEST(sensitivity, ACheckIsComparedByItsUtilizationOrElseItsDemand) {
  std::string quantity;
  standards::Check c = standards::make_check("concrete tension", 2.0e6, 1.45e6, "Pa", "");
  EXPECT_DOUBLE_EQ(sensitivity_value(c, &quantity), 2.0 / 1.45);
  EXPECT_EQ(quantity, "utilization");
  c = standards::make_check("rocks passed", 7.0, 0.0, "rocks", "");
  EXPECT_DOUBLE_EQ(sensitivity_value(c, &quantity), 7.0);
  EXPECT_EQ(quantity, "rocks");
}

TEST(sensitivity, ChangesAreAgainstTheRunForDtAndAgainstDtHalfForTheOthers) {
  DesignSensitivity s;
  s.checks = {"a", "b", "c"};
  s.run = {1.0, 0.0, 2.0};
  s.variants.resize(3);
  s.variants[0].values = {1.02, 0.0, 2.0};
  s.variants[1].values = {1.0, 0.0, 2.5};
  s.variants[2].values = {1.0608, 1.0, 2.0};
  EXPECT_NEAR(*s.change(0, 0), 0.02, 1e-12);
  EXPECT_NEAR(*s.change(1, 0), 0.02 / 1.02, 1e-12);   // against DT/2, not the run
  EXPECT_NEAR(*s.change(2, 0), 0.04, 1e-12);
  EXPECT_TRUE(s.converged(0));
  EXPECT_EQ(*s.change(0, 1), 0.0);
  EXPECT_TRUE(std::isinf(*s.change(2, 1)));   // a value leaving 0
  EXPECT_FALSE(s.converged(1));
  EXPECT_NEAR(*s.change(1, 2), 0.25, 1e-12);
  EXPECT_FALSE(s.converged(2));
  s.tolerance = 0.3;
  EXPECT_TRUE(s.converged(2));
  // A rerun that did not finish leaves its changes unknown, and nothing converged.
  s.variants[1].status = "failed";
  s.variants[1].values.clear();
  EXPECT_FALSE(s.change(1, 0).has_value());
  EXPECT_FALSE(s.converged(0));
  s.variants[1].status = "ok";
  s.variants[1].values = {1.0, 0.0, 2.5};
  s.variants[0].status = "failed";
  EXPECT_FALSE(s.change(2, 0).has_value());   // its reference is the DT/2 rerun
}

}  // namespace
}  // namespace iw
