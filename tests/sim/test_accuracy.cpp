// Accuracy presets (core/sim/accuracy.h): the loader takes `accuracy = "fast" | "standard" |
// "fine"` only for a coupled scene and only without the keys it sets, and the run resolves DT to
// the preset's fraction of the staggered contact limit 2 sqrt(m_node / k_n), computed here by
// hand for the paper's beam (samples/beam_impact.toml).
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/accuracy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace iw {
namespace {

std::string sample_text(const std::string& name) {
  std::ifstream in(std::string(IW_SOURCE_DIR) + "/samples/" + name, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The beam sample without its explicit DT: the scene a preset may be given for.
std::string beam_without_dt() {
  std::string text = sample_text("beam_impact.toml");
  const std::size_t at = text.find("\ndt = 2e-5");
  EXPECT_NE(at, std::string::npos);
  text.erase(at + 1, text.find('\n', at + 1) - at);
  return text;
}

Scene load_text(const std::string& text, const std::vector<std::string>& overrides) {
  return load_scene_text(text, std::string(IW_SOURCE_DIR) + "/samples/beam_impact.toml", overrides,
                         std::string(IW_SOURCE_DIR) + "/samples");
}

std::string error_of(const std::string& text, const std::vector<std::string>& overrides) {
  try {
    load_text(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

// The beam's limit from its data: structured T6 mesh of 0.5 m squares split in two, so the
// lightest node behind a pinball carries rho t A / 6 with A = 0.125 m2; k_n auto is
// rho_disc pi t v^2 / f^2 (core/sim/dem_analysis.cpp) with v = 5 m/s (no gravity) and f = 0.01.
double beam_limit_by_hand() {
  const double m_node = 1000.0 * 1.0 * (0.5 * 0.5 / 2.0) / 6.0;
  const double k_n = 7800.0 * std::numbers::pi * 1.0 * 5.0 * 5.0 / (0.01 * 0.01);
  return 2.0 * std::sqrt(m_node / k_n);
}

TEST(accuracy, TableIsOrderedCoarseToFineWithinTheWarningThreshold) {
  const auto presets = accuracy_presets();
  ASSERT_EQ(presets.size(), 3u);
  EXPECT_EQ(presets[0].name, "fast");
  EXPECT_EQ(presets[1].name, "standard");
  EXPECT_EQ(presets[2].name, "fine");
  for (std::size_t k = 0; k < presets.size(); ++k) {
    // The driver warns when DT > dem.safety x limit: no preset may ask for that.
    EXPECT_LE(presets[k].dt_factor, presets[k].dem_safety) << presets[k].name;
    if (k > 0) {
      EXPECT_LT(presets[k].dt_factor, presets[k - 1].dt_factor);
    }
  }
  EXPECT_EQ(find_accuracy_preset("standard"), &presets[1]);
  EXPECT_EQ(find_accuracy_preset("custom"), nullptr);
}

TEST(accuracy, EachPresetResolvesToItsFractionOfTheStaggeredLimit) {
  const double limit = beam_limit_by_hand();
  for (const AccuracyPreset& p : accuracy_presets()) {
    const Scene scene =
        load_text(beam_without_dt(), {"accuracy=" + std::string(p.name),
                                      "analysis.transient.duration=0.0005", "output.snapshots=[0.0]"});
    EXPECT_EQ(scene.accuracy, p.name);
    EXPECT_EQ(scene.dem.safety, p.dem_safety);
    EXPECT_EQ(scene.transient.dt, 0.0) << "DT is known only once the body is meshed";
    const FeMesh mesh = mesh_scene_body(scene);
    const std::vector<DiscSpec> discs = scene_discs(scene);
    EXPECT_NEAR(staggered_contact_limit(scene, mesh, discs) / limit, 1.0, 1e-9);
    const Scene resolved = resolve_accuracy(scene, mesh, discs);
    EXPECT_NEAR(resolved.transient.dt / (p.dt_factor * limit), 1.0, 1e-9) << p.name;
    EXPECT_EQ(resolved.dem.safety, p.dem_safety);
    // The run steps at that DT and finds the same limit.
    const RunOutcome out = run_scene(scene, {});
    ASSERT_TRUE(out.coupled.has_value());
    EXPECT_EQ(out.coupled->fe_dt, resolved.transient.dt);
    EXPECT_NEAR(out.coupled->staggered_limit / limit, 1.0, 1e-9);
    EXPECT_TRUE(out.coupled->warnings.empty()) << out.coupled->warnings.front();
  }
}

TEST(accuracy, SceneWithoutPresetKeepsItsOwnStep) {
  const Scene scene = load_text(sample_text("beam_impact.toml"), {});
  EXPECT_TRUE(scene.accuracy.empty());
  const Scene resolved = resolve_accuracy(scene, mesh_scene_body(scene), scene_discs(scene));
  EXPECT_EQ(resolved.transient.dt, 2e-5);
}

TEST(accuracy, UnknownPresetIsRefusedWithTheAllowedValues) {
  const std::string e = error_of(beam_without_dt(), {"accuracy=quick"});
  EXPECT_NE(e.find("accuracy: must be one of \"fast\", \"standard\", \"fine\" (got \"quick\")"),
            std::string::npos)
      << e;
  const std::string n = error_of(beam_without_dt(), {"accuracy=0.1"});
  EXPECT_NE(n.find("accuracy: must be one of \"fast\", \"standard\", \"fine\" (got "),
            std::string::npos)
      << n;
}

TEST(accuracy, PresetAndTheKeysItSetsAreNotGivenTogether) {
  // The sample gives its DT: a preset on top of it names both keys.
  const std::string dt = error_of(sample_text("beam_impact.toml"), {"accuracy=fine"});
  EXPECT_NE(dt.find("analysis.transient.dt: not with accuracy = \"fine\""), std::string::npos)
      << dt;
  EXPECT_NE(dt.find("give accuracy or the per-key values, not both"), std::string::npos) << dt;
  const std::string safety = error_of(beam_without_dt(), {"accuracy=fast", "dem.safety=0.1"});
  EXPECT_NE(safety.find("dem.safety: not with accuracy = \"fast\""), std::string::npos) << safety;
  const std::string dem_dt = error_of(beam_without_dt(), {"accuracy=fast", "dem.dt=1e-6"});
  EXPECT_NE(dem_dt.find("dem.dt: not with accuracy = \"fast\""), std::string::npos) << dem_dt;
  // dem.dt = "auto" is what the preset assumes anyway.
  EXPECT_EQ(load_text(beam_without_dt(), {"accuracy=fast", "dem.dt=\"auto\""}).accuracy, "fast");
}

TEST(accuracy, SceneWithoutCouplingRefusesAPreset) {
  // FE only: no contact limit to take a fraction of.
  const std::string fe = [] {
    try {
      load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/beam_modes.toml", {"accuracy=fine"});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(fe.find("accuracy: only for a scene with both [[bodies]] and discs"), std::string::npos)
      << fe;
  // DEM only, likewise.
  const std::string dem = [] {
    try {
      load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/disc_drop.toml", {"accuracy=fast"});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(dem.find("accuracy: only for a scene with both [[bodies]] and discs"), std::string::npos)
      << dem;
}

TEST(accuracy, PresetThatDoesNotFitTheDurationIsRefused) {
  // fast on the beam: DT = 0.2 x 1.17e-4 s = 2.3e-5 s, longer than a 1e-5 s run.
  const Scene scene = load_text(beam_without_dt(), {"accuracy=fast", "analysis.transient.duration=1e-5",
                                                    "output.snapshots=[0.0]"});
  try {
    resolve_accuracy(scene, mesh_scene_body(scene), scene_discs(scene));
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit analysis.transient.duration"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace iw
