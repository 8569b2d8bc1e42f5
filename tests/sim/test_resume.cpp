// Checkpoint and resume at the driver level: a run stopped at about 30 % writes its state to
// the checkpoint sink; a freshly built driver of the same scene restores it and runs to the
// end. The final state must be bitwise the uninterrupted run's: the whole DEM system (compared
// through its own checkpoint bytes), the FE vectors, and the figures each driver reports
// (histories, peaks, ledgers, rocks passed). No results file: the CLI test
// (tests/app/check_resume.py) compares those.
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/checkpoint.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

iw::Scene sample(const char* name, const std::vector<std::string>& overrides) {
  return iw::load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/" + name, overrides);
}

std::string dem_bytes(const iw::DemSystem& sim) {
  iw::CheckpointWriter out;
  sim.save_state(out);
  return out.take();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 8) == 0);
}
bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const auto n = static_cast<std::size_t>(a.size());
  return a.size() == b.size() && (n == 0 || std::memcmp(a.data(), b.data(), n * 8) == 0);
}

/// Stops at 30 % of the run through the progress callback and returns the checkpoint state,
/// positioned after the (absent) results position.
template <class Driver>
iw::CheckpointReader stop_at_30_percent(Driver& driver) {
  std::atomic<bool> cancel{false};
  std::string state;
  driver.set_cancel_flag(&cancel);
  driver.set_checkpoint_sink(&state);
  const auto stopped = driver.run(nullptr, [&](double f) {
    if (f >= 0.3) cancel = true;
  });
  EXPECT_TRUE(stopped.cancelled);
  EXPECT_FALSE(state.empty());
  iw::CheckpointReader in(std::move(state), "test checkpoint");
  iw::ResultsPosition unused;
  EXPECT_FALSE(iw::get_position(in, unused));
  return in;
}

TEST(Resume, DemRunContinuesBitwise) {
  const iw::Scene scene =
      sample("pile.toml", {"analysis.transient.duration=0.6", "output.snapshots=[0.0, 0.3, 0.6]"});
  const std::vector<iw::DiscSpec> discs = iw::scene_discs(scene);
  iw::DemAnalysis whole(scene, discs);
  const iw::DemRunResult a = whole.run(nullptr);

  iw::DemAnalysis first(scene, discs);
  iw::CheckpointReader state = stop_at_30_percent(first);
  EXPECT_LT(first.system().time(), 0.35 * scene.transient.duration);

  iw::DemAnalysis second(scene, discs);   // built afresh, as a resumed process builds it
  const iw::DemRunResult b = second.run(nullptr, {}, &state);
  EXPECT_TRUE(state.at_end());
  EXPECT_FALSE(b.cancelled);
  EXPECT_EQ(dem_bytes(whole.system()), dem_bytes(second.system()));
  EXPECT_EQ(whole.system().steps(), second.system().steps());
  EXPECT_TRUE(same_bits(a.max_speed, b.max_speed));
  EXPECT_TRUE(same_bits(a.max_relative_energy_error, b.max_relative_energy_error));
  EXPECT_TRUE(same_bits(a.final_energy.total(), b.final_energy.total()));
  EXPECT_EQ(a.discs_removed, b.discs_removed);
}

iw::Scene beam_impact(bool edges) {
  // The balls touch the beam's faces (2 mm away at 5 m/s; on the pinballs' polyline, the
  // default surface, as on the edges) from 0.0004 s on: stopped at 30 % of the run, the
  // checkpoint falls inside the contact (contact histories and forces in use).
  const std::vector<std::string> overrides = {"analysis.transient.duration=0.002",
                                              "output.snapshots=[0.0, 0.001, 0.002]"};
  if (!edges) return sample("beam_impact.toml", overrides);
  // The edge mode: the beam's boundary as FE edges instead of pinballs.
  const std::string path = std::string(IW_SOURCE_DIR) + "/samples/beam_impact.toml";
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  text.replace(text.find("mode = \"pinballs\""), 17, "mode = \"edges\"");
  const std::size_t per_edge = text.find("pinballs_per_edge");
  text.erase(per_edge, text.find('\n', per_edge) - per_edge);
  return iw::load_scene_text(text, path, overrides, std::string(IW_SOURCE_DIR) + "/samples");
}

class ResumeCoupled : public ::testing::TestWithParam<bool> {};

TEST_P(ResumeCoupled, ContinuesBitwise) {
  const iw::Scene scene = beam_impact(GetParam());
  const iw::FeMesh mesh = iw::mesh_scene_body(scene);
  const std::vector<iw::DiscSpec> discs = iw::scene_discs(scene);
  iw::CoupledAnalysis whole(scene, mesh, discs);
  const iw::CoupledRunResult a = whole.run(nullptr);

  iw::CoupledAnalysis first(scene, mesh, discs);
  iw::CheckpointReader state = stop_at_30_percent(first);
  EXPECT_GT(first.dem().system().energy().spring_normal, 0.0) << "stopped outside the contact";

  iw::CoupledAnalysis second(scene, mesh, discs);
  const iw::CoupledRunResult b = second.run(nullptr, {}, &state);
  EXPECT_TRUE(state.at_end());
  EXPECT_FALSE(b.cancelled);
  EXPECT_EQ(dem_bytes(whole.dem().system()), dem_bytes(second.dem().system()));
  EXPECT_TRUE(same_bits(whole.fe().displacement(), second.fe().displacement()));
  EXPECT_TRUE(same_bits(whole.fe().velocity(), second.fe().velocity()));
  EXPECT_TRUE(same_bits(a.max_relative_energy_error, b.max_relative_energy_error));
  EXPECT_TRUE(same_bits(a.max_tension, b.max_tension));
  EXPECT_TRUE(same_bits(a.max_compression, b.max_compression));
  EXPECT_TRUE(same_bits(a.transferred, b.transferred));
  EXPECT_TRUE(same_bits(a.received, b.received));
  EXPECT_TRUE(same_bits(a.speed_95_at_wall, b.speed_95_at_wall));
  EXPECT_EQ(a.passed, b.passed);
  EXPECT_EQ(a.rocks_at_wall, b.rocks_at_wall);
  ASSERT_EQ(a.critical.size(), b.critical.size());
  for (std::size_t q = 0; q < a.critical.size(); ++q) {
    EXPECT_EQ(a.critical[q].node, b.critical[q].node);
    EXPECT_TRUE(same_bits(a.critical[q].max_von_mises, b.critical[q].max_von_mises));
    EXPECT_TRUE(same_bits(a.critical[q].time_of_max, b.critical[q].time_of_max));
    EXPECT_TRUE(same_bits(a.critical[q].von_mises, b.critical[q].von_mises)) << "critical " << q;
  }
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (std::size_t k = 0; k < a.snapshots.size(); ++k)
    EXPECT_TRUE(same_bits(a.snapshots[k].x, b.snapshots[k].x)) << "snapshot " << k;
  ASSERT_EQ(a.fe.probes.size(), b.fe.probes.size());
  for (std::size_t p = 0; p < a.fe.probes.size(); ++p)
    EXPECT_TRUE(same_bits(a.fe.probes[p].von_mises, b.fe.probes[p].von_mises)) << "probe " << p;
}

INSTANTIATE_TEST_SUITE_P(Modes, ResumeCoupled, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "edges" : "pinballs";
                         });

TEST(Resume, FeRunContinuesBitwise) {
  const iw::Scene scene = sample("beam_modes.toml", {"analysis.transient.duration=0.01",
                                               "output.snapshots=[0.0, 0.01]"});
  const iw::FeMesh mesh = iw::mesh_scene_body(scene);
  iw::FeAnalysis whole(scene, mesh);
  const iw::FeRunResult a = whole.run(nullptr);

  iw::FeAnalysis first(scene, mesh);
  iw::CheckpointReader state = stop_at_30_percent(first);

  iw::FeAnalysis second(scene, mesh);
  const iw::FeRunResult b = second.run(nullptr, {}, &state);
  EXPECT_TRUE(state.at_end());
  EXPECT_TRUE(same_bits(whole.displacement(), second.displacement()));
  EXPECT_TRUE(same_bits(whole.velocity(), second.velocity()));
  EXPECT_TRUE(same_bits(a.max_relative_energy_error, b.max_relative_energy_error));
  ASSERT_EQ(a.probes.size(), b.probes.size());
  for (std::size_t p = 0; p < a.probes.size(); ++p) {
    EXPECT_TRUE(same_bits(a.probes[p].t, b.probes[p].t));
    EXPECT_TRUE(same_bits(a.probes[p].von_mises, b.probes[p].von_mises)) << "probe " << p;
  }
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (std::size_t s = 0; s < a.sections.size(); ++s)
    EXPECT_TRUE(same_bits(a.sections[s].moment, b.sections[s].moment)) << "section " << s;
}

// A state cut short or of another scene is refused with InputError naming the checkpoint.
TEST(Resume, ShortOrForeignStateIsRefused) {
  const iw::Scene scene =
      sample("pile.toml", {"analysis.transient.duration=0.2", "output.snapshots=[0.0]"});
  const std::vector<iw::DiscSpec> discs = iw::scene_discs(scene);
  iw::DemAnalysis first(scene, discs);
  iw::CheckpointReader state = stop_at_30_percent(first);
  // Re-read the bytes: a CheckpointReader cannot be copied, so save again from the stopped system.
  iw::CheckpointWriter out;
  iw::put_position(out, nullptr);
  out.tag("dem_run");
  first.system().save_state(out);
  const std::string bytes = out.take();
  {
    iw::CheckpointReader cut(bytes.substr(0, bytes.size() / 2), "cut.iwck");
    iw::ResultsPosition unused;
    iw::get_position(cut, unused);
    iw::DemAnalysis fresh(scene, discs);
    try {
      fresh.run(nullptr, {}, &cut);
      ADD_FAILURE() << "a truncated state was accepted";
    } catch (const iw::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.iwck"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
    }
  }
  {
    // The DEM state of the pile fed to the coupled beam (other discs, pinballs).
    const iw::Scene other = sample("beam_impact.toml", {"analysis.transient.duration=0.02",
                                                "output.snapshots=[0.0, 0.005, 0.02]"});
    iw::CoupledAnalysis coupled(other, iw::mesh_scene_body(other), iw::scene_discs(other));
    iw::CheckpointReader foreign(bytes, "foreign.iwck");
    iw::ResultsPosition unused;
    iw::get_position(foreign, unused);
    EXPECT_THROW(coupled.run(nullptr, {}, &foreign), iw::InputError);
  }
}

}  // namespace
