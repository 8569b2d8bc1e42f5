// The validation suite: analytic and mesh-converged references for the paper's beam (section
// 5.1), run by `impactwall validate` and by the tests, which read the same table.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace iw {

struct ValidationRow {
  std::string case_name;     ///< e.g. "beam_modes"
  std::string quantity;      ///< e.g. "f1 modal"
  std::string element;       ///< "T3" | "T6"
  std::string mesh;          ///< e.g. "h = 0.125 m, 5442 DOFs"
  double value = 0.0;
  std::string unit;
  double euler_bernoulli = 0.0, timoshenko = 0.0, converged = 0.0;  ///< references (0 = none)
  double analytic = 0.0;   ///< closed-form reference of a DEM case (0 = none)
  double error_percent = 0.0;       ///< against the governing reference (`versus`)
  std::string versus;               ///< which reference the pass/fail compares with
  double tolerance_percent = 0.0;
  bool pass = false;
  /// Shown for information and kept out of the verdict (all_pass): a row without a reference it
  /// can be held to within its tolerance (e.g. point supports, which have no mesh-converged
  /// limit). Its `pass` then only tells whether the row's own condition (in `note`) holds.
  bool indicative = false;
  std::string note;
};

struct ValidationReport {
  std::vector<ValidationRow> rows;
  bool all_pass() const;
  std::string table() const;   ///< aligned plain text
  std::string json() const;
};

/// Euler-Bernoulli and Timoshenko (kappa) natural frequencies of a simply supported beam,
/// mode n, in Hz (docs/validation.md, "Beam modes").
double euler_bernoulli_frequency(int n, double length, double depth, double e, double rho);
double timoshenko_frequency(int n, double length, double depth, double e, double nu, double rho,
                            double kappa);

/// Richardson extrapolation of values on meshes h, h/2, h/4 (finest last): returns the limit,
/// with the observed order in *order (the theoretical `expected_order` is used when the
/// sequence is not monotone).
double richardson(const std::vector<double>& values, double expected_order, double* order);

/// Frequency [Hz] of the spectral peaks of a uniformly sampled signal (Hann window, mean
/// removed), ascending, keeping peaks above `threshold` of the highest.
std::vector<double> spectral_peaks(const std::vector<double>& signal, double dt, double f_min,
                                   double f_max, double threshold);

struct ValidationOptions {
  bool quick = false;
  std::string samples_dir;   ///< folder holding beam_modes.toml
  std::function<void(const std::string&)> log;   ///< progress lines; may be empty
};

ValidationReport run_validation(const ValidationOptions& options);

/// The rigid-block rows (docs/design-checks.md): a Coulomb block's slide after an impulse and a
/// rocking block's overturning threshold (Housner 1963), against their closed forms.
void append_rigid_block_validation(ValidationReport& report);

}  // namespace iw
