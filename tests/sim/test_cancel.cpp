// A run stopped by its cancel flag: the pipeline returns normally, says it was cancelled, and
// leaves a results file that opens and ends at the time reached (its last snapshot is there),
// and a summary.json that says so. One case per driver: FE transient, DEM, FE-DEM coupled.
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <vector>

namespace {

std::vector<double> read_series(const std::string& h5, const std::string& dataset) {
  const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0) << h5 << " does not open";
  std::vector<double> v;
  if (file < 0) return v;
  const hid_t d = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << dataset;
  if (d >= 0) {
    const hid_t space = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    v.resize(static_cast<std::size_t>(n));
    if (n > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(file);
  return v;
}

struct Case {
  const char* sample;
  std::vector<std::string> overrides;
  const char* time_series;   // dataset whose last entry is the last snapshot time
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.sample; }

class Cancel : public ::testing::TestWithParam<Case> {};

TEST_P(Cancel, StopsWhereAskedWithValidResults) {
  const Case& c = GetParam();
  const iw::Scene scene =
      iw::load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/" + c.sample, c.overrides);
  const std::string out = std::string(IW_BINARY_DIR) + "/tests/sim/out_cancel_" +
                          std::filesystem::path(c.sample).stem().string();
  std::filesystem::remove_all(out);
  std::atomic<bool> cancel{false};
  iw::RunOptions options;
  options.out_dir = out;
  options.cancel = &cancel;
  // Asked to stop at 30 % of the run, from the progress callback (as a GUI thread would).
  options.progress = [&](double f) {
    if (f >= 0.3) cancel = true;
  };
  const iw::RunOutcome r = iw::run_scene(scene, options);
  ASSERT_TRUE(r.cancelled);

  std::ifstream in(r.summary_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["run"]["cancelled"].get<bool>());
  const double reached = j["run"]["time_reached_s"].get<double>();
  const double duration = scene.transient.duration;
  // Stopped within a progress report (1/200 of the run) of the 30 % mark.
  EXPECT_GT(reached, 0.29 * duration);
  EXPECT_LT(reached, 0.32 * duration);

  // The results file opens and its last snapshot is the state reached.
  const std::vector<double> t = read_series(r.results_path, c.time_series);
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.back(), reached, 1e-12 * duration);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_LT(t[k - 1], t[k]) << "snapshot " << k;
}

INSTANTIATE_TEST_SUITE_P(
    Drivers, Cancel,
    ::testing::Values(Case{"beam_modes.toml", {}, "/time"},
                      Case{"disc_drop.toml", {}, "/disc_time"},
                      Case{"beam_impact.toml", {}, "/disc_time"}),
    [](const ::testing::TestParamInfo<Case>& p) {
      return std::filesystem::path(p.param.sample).stem().string();
    });

}  // namespace
