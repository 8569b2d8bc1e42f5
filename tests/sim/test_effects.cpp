// Only the effects a scene calls for: summary.json's `effects` (RunOutcome's effect lists) names
// exactly the contributors that were built, an FE-only scene builds no DEM, a DEM-only scene
// builds no FE, and friction, rolling resistance, damping and gravity appear only when set.
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace iw {
namespace {

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

Scene load(const std::string& sample, std::vector<std::string> overrides) {
  overrides.push_back("output.snapshots=[0.0]");
  return load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/" + sample, overrides);
}

RunOutcome run(const std::string& sample, const std::vector<std::string>& overrides) {
  return run_scene(load(sample, overrides), {});   // no output folder: nothing written
}

TEST(effects, FeOnlySceneBuildsNoDem) {
  // The beam: T6, consistent mass, two supports, one point load; no damping, no gravity.
  const RunOutcome out = run("beam_modes.toml", {"analysis.transient.duration=0.001"});
  EXPECT_FALSE(out.dem.has_value());
  EXPECT_FALSE(out.coupled.has_value());
  EXPECT_EQ(sorted(out.result.effects),
            sorted({"fe_elastic_t6", "fe_inertia_consistent", "supports", "point_load"}));
}

TEST(effects, DampingAndGravityOnTheWallOnlyWhenSet) {
  Scene scene = load("beam_modes.toml",
                     {"analysis.transient.duration=0.001", "bodies[0].order=1",
                      "bodies[0].mass=\"lumped\"", "damping.type=\"rayleigh\"",
                      "damping.a0=1.0", "damping.a1=1e-6"});
  // The point load becomes the beam's self weight.
  scene.loads[0].type = LoadType::gravity;
  scene.loads[0].at.reset();
  scene.loads[0].acceleration = Eigen::Vector2d(0.0, -9.81);
  const RunOutcome out = run_scene(scene, {});
  EXPECT_EQ(sorted(out.result.effects), sorted({"fe_elastic_t3", "fe_inertia_lumped", "supports",
                                                "gravity", "rayleigh_damping"}));
}

TEST(effects, MaterialDampingRatioHoldsAtTheBodysFirstTwoModes) {
  // A damping_ratio on the material: Rayleigh damping whose ratio zeta(w) = a0 / (2 w) +
  // a1 w / 2 is 0.05 at the first two natural frequencies of the supported beam, as the modal
  // analysis of the same scene (run alongside) finds them.
  const RunOutcome out =
      run("beam_modes.toml", {"analysis.transient.duration=0.001", "materials[0].damping_ratio=0.05"});
  ASSERT_TRUE(out.result.material_damping.has_value());
  const FeRunResult::MaterialDamping& d = *out.result.material_damping;
  ASSERT_GE(out.result.modes_hz.size(), 2u);
  EXPECT_NEAR(d.f1_hz, out.result.modes_hz[0], 1e-6 * out.result.modes_hz[0]);
  EXPECT_NEAR(d.f2_hz, out.result.modes_hz[1], 1e-6 * out.result.modes_hz[1]);
  for (double f : {out.result.modes_hz[0], out.result.modes_hz[1]}) {
    const double w = 2.0 * 3.141592653589793 * f;
    EXPECT_NEAR(d.a0 / (2.0 * w) + d.a1 * w / 2.0, 0.05, 1e-9);
  }
  EXPECT_NE(std::find(out.result.effects.begin(), out.result.effects.end(), "rayleigh_damping"),
            out.result.effects.end());
  // Both forms at once are refused.
  EXPECT_THROW(load("beam_modes.toml", {"materials[0].damping_ratio=0.05", "damping.a0=1.0"}),
               InputError);
  // Without it: no damping.
  EXPECT_FALSE(run("beam_modes.toml", {"analysis.transient.duration=0.001"})
                   .result.material_damping.has_value());
}

TEST(effects, RigidWallSceneBuildsNoFe) {
  // A rock bouncing on a rigid floor, with gravity and friction.
  const RunOutcome out = run("disc_drop.toml", {"analysis.transient.duration=0.01"});
  ASSERT_TRUE(out.dem.has_value());
  EXPECT_FALSE(out.coupled.has_value());
  EXPECT_EQ(out.mesh.n_nodes(), 0);
  EXPECT_EQ(out.result.steps, 0);
  EXPECT_TRUE(out.result.effects.empty());
  EXPECT_EQ(sorted(out.dem->effects), sorted({"rigid_boundaries", "gravity", "friction"}));
}

TEST(effects, FrictionRollingAndGravityOnlyWhenSet) {
  // Friction off everywhere, no gravity: neither is listed.
  const RunOutcome bare =
      run("disc_drop.toml", {"analysis.transient.duration=0.01", "dem.materials[0].mu=0.0",
                             "dem.boundaries[0].mu=0.0", "gravity.acceleration=[0.0, 0.0]",
                             "dem.discs[0].velocity=[0.0, -1.0]"});
  ASSERT_TRUE(bare.dem.has_value());
  EXPECT_EQ(sorted(bare.dem->effects), sorted({"rigid_boundaries"}));
  // Rolling resistance and air drag when set.
  const RunOutcome rolling =
      run("disc_drop.toml", {"analysis.transient.duration=0.01",
                             "dem.materials[0].rolling_resistance=0.05", "dem.air_drag=0.1"});
  ASSERT_TRUE(rolling.dem.has_value());
  EXPECT_EQ(sorted(rolling.dem->effects), sorted({"rigid_boundaries", "gravity", "friction",
                                                  "rolling_resistance", "air_drag"}));
}

TEST(effects, CoupledSceneListsEachContributorOnce) {
  const RunOutcome out = run("beam_impact.toml", {"analysis.transient.duration=0.0005"});
  ASSERT_TRUE(out.coupled.has_value());
  const std::vector<std::string>& e = out.coupled->effects;
  for (const char* want : {"fe_elastic_t6", "fe_inertia_consistent", "supports", "dem_contacts",
                           "fe_coupling_pinballs", "friction"})
    EXPECT_NE(std::find(e.begin(), e.end(), want), e.end()) << want;
  // The beam scene has no gravity and no boundaries: neither may appear.
  EXPECT_EQ(std::find(e.begin(), e.end(), std::string("gravity")), e.end());
  EXPECT_EQ(std::find(e.begin(), e.end(), std::string("rigid_boundaries")), e.end());
  // One connected mesh: no contact between FE bodies is built.
  EXPECT_EQ(std::find(e.begin(), e.end(), std::string("fe_body_contacts")), e.end());
  std::vector<std::string> unique = sorted(e);
  EXPECT_EQ(std::unique(unique.begin(), unique.end()), unique.end()) << "an effect listed twice";
}

}  // namespace
}  // namespace iw
