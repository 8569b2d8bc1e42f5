// The validation suite as tests: the analytic references reproduce the figures quoted in
// docs/design.md, Richardson extrapolation and the spectral peak finder recover known
// answers, and the quick beam-mode validation passes every row (T6 within 0.5 % of the
// mesh-converged 2D value, transient spectrum within 0.5 % of the modal frequencies).
#include "workflows/validation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace iw {
namespace {

TEST(BeamReferences, EulerBernoulliAndTimoshenkoMatchThePublishedFigures) {
  // L = 10, h = b = 1, E = 200 GPa, rho = 1000, nu = 0.3 (docs/validation.md case 3).
  EXPECT_NEAR(euler_bernoulli_frequency(1, 10, 1, 200e9, 1000), 64.13, 0.005);
  EXPECT_NEAR(euler_bernoulli_frequency(2, 10, 1, 200e9, 1000), 256.51, 0.005);
  EXPECT_NEAR(timoshenko_frequency(1, 10, 1, 200e9, 0.3, 1000, 5.0 / 6.0), 63.07, 0.005);
  EXPECT_NEAR(timoshenko_frequency(2, 10, 1, 200e9, 0.3, 1000, 5.0 / 6.0), 241.03, 0.005);
}

TEST(Richardson, RecoversTheLimitOfAnAlgebraicSequence) {
  const double limit = 63.0, c = 0.7;
  std::vector<double> v;
  for (double h : {0.4, 0.2, 0.1}) v.push_back(limit + c * std::pow(h, 4));
  double order = 0.0;
  EXPECT_NEAR(richardson(v, 2.0, &order), limit, 1e-10);
  EXPECT_NEAR(order, 4.0, 1e-8);
}

TEST(SpectralPeaks, FindsTwoTonesToAFractionOfTheBinWidth) {
  const double dt = 2e-5, f1 = 63.3, f2 = 241.7;
  std::vector<double> x;
  for (int i = 0; i < 10000; ++i) {
    const double t = i * dt;
    x.push_back(1.0 - std::cos(2 * std::numbers::pi * f1 * t) +
                0.12 * std::sin(2 * std::numbers::pi * f2 * t));
  }
  const auto peaks = spectral_peaks(x, dt, 10, 400, 0.03);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0], f1, 0.05);   // bin width 1/T = 5 Hz
  EXPECT_NEAR(peaks[1], f2, 0.05);
}

TEST(Validation, QuickBeamModesPassEveryRow) {
  ValidationOptions options;
  options.quick = true;
  options.samples_dir = IW_SOURCE_DIR "/samples";
  const ValidationReport report = run_validation(options);
  std::printf("%s", report.table().c_str());
  ASSERT_GE(report.rows.size(), 10u);
  for (const auto& row : report.rows) EXPECT_TRUE(row.pass) << row.quantity << " " << row.element << " " << row.mesh << ": " << row.note;
  // With face supports the 2D problem is regular and, for this slender beam (L / h = 10), its
  // converged value lies within 0.5 % of Timoshenko with kappa = 5/6.
  int converged_rows = 0, transient_rows = 0, point_rows = 0;
  for (const auto& row : report.rows) {
    if (row.converged > 0.0) {
      ++converged_rows;
      EXPECT_NEAR(row.converged, row.timoshenko, 0.005 * row.timoshenko) << row.quantity;
    }
    if (row.quantity.find("transient") != std::string::npos) ++transient_rows;
    if (row.case_name == "beam_point") ++point_rows;
  }
  EXPECT_GE(converged_rows, 12);
  EXPECT_EQ(transient_rows, 2);
  EXPECT_GE(point_rows, 6);
  const auto dem_rows = std::count_if(report.rows.begin(), report.rows.end(),
                                      [](const ValidationRow& r) { return r.element == "DEM"; });
  // Restitution 6 at 0.005 dt_crit, 6 at the user's step, the worst phase, disc_drop's
  // rebound; incline 2, rolling resistance 1; R_t 4 sticking, 4 of them at the user's step
  // (indicative), 2 at the Coulomb limit.
  EXPECT_EQ(dem_rows, 27);
}

}  // namespace
}  // namespace iw
