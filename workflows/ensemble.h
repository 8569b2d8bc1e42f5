// `impactwall ensemble`: Monte Carlo over a coupled scene. Each sample draws its values of the
// varied keys from a generator seeded by (seed, sample index, variable index) only, applies them
// like `--set`, runs the coupled analysis and keeps a small record (its values and the
// quantities the design reads). The samples run in threads on one machine and, with MPI, spread
// over ranks (sample i on rank i mod size); the records are then gathered in index order, so the
// outputs do not depend on the thread count, the rank count or the order the samples finish in.
// Percentiles are by nearest rank; the 95th-percentile actions go through the design code.
#pragma once

#include "workflows/design.h"
#include "core/sim/fe_analysis.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace iw {

/// One `--vary KEY=TEXT`, TEXT holding one distribution call, e.g. `uniform(0.05,0.15)` or
/// `[0.05, uniform(0.1,0.2)]` (the drawn number replaces the call; the rest is kept as given).
struct EnsembleVariable {
  enum class Kind { uniform, normal, integer, choice };
  std::string key;
  std::string text;              ///< TEXT as given
  Kind kind = Kind::uniform;
  double a = 0.0, b = 0.0;       ///< uniform [a, b); normal mu, sigma; integer [a, b]
  std::optional<double> lo, hi;  ///< normal truncated to [lo, hi]
  std::vector<std::string> choices;   ///< choice: the values as TOML text
  std::string prefix, suffix;    ///< TEXT around the call
};

/// Parses `KEY=TEXT`. Throws InputError (naming the argument and the allowed forms) for a
/// missing `=`, no or an unknown distribution, a wrong number of arguments, a non-number, a >= b,
/// sigma <= 0, lo >= hi, a non-integer bound of integer() or an empty choice.
EnsembleVariable parse_ensemble_variable(const std::string& text);

/// The value of variable `variable` in sample `sample` (0-based) as TOML text, from a generator
/// seeded by (seed, sample, variable) only (splitmix64, below). Throws InputError when a
/// truncated normal finds no value in [lo, hi] in 10000 draws.
std::string ensemble_value(const EnsembleVariable& v, std::uint64_t seed, int sample,
                           int variable);

/// The p-th percentile (0 < p <= 100) by nearest rank: the value of rank ceil(p/100 n) among the
/// n values sorted ascending (Hyndman and Fan 1996, definition 1: the inverse of the empirical
/// distribution function). NaN when `values` is empty.
double percentile_nearest_rank(std::vector<double> values, double p);

/// What a sample measured (SI units, per metre of wall). The names are the CSV columns.
struct EnsembleQuantity {
  const char* name;
  const char* unit;
  const char* what;
};
/// The quantities each sample records, in CSV order.
const std::vector<EnsembleQuantity>& ensemble_quantities();

struct EnsembleSample {
  int index = 0;                       ///< 0-based
  std::vector<std::string> values;     ///< one per variable, as applied
  std::string status = "ok";           ///< "ok" | "failed" | "cancelled" | "not run"
  std::string message;
  std::vector<double> q;               ///< ensemble_quantities() order
  bool tension_at_corner = false;      ///< the peak tension sits at a singular corner
  bool compression_at_corner = false;  ///< the peak compression sits at a singular corner
  double base_width = 0.0, wall_height = 0.0, wall_base_level = 0.0;   ///< [m]
  double tipping_angle = 0.0;          ///< of the wall as a rigid block [rad]
  bool impact_computed = false;        ///< the run had a wall load history
  std::string section_name;            ///< the base section the concrete checks read
  double energy_error = 0.0;           ///< coupled ledger
  long steps = 0;                      ///< FE steps
  double wall_time_s = 0.0;            ///< not in the outputs (they must not depend on timing)
};

struct EnsembleOptions {
  std::string scene_path;
  std::vector<EnsembleVariable> variables;
  std::vector<std::string> overrides;   ///< `--set`, applied before the drawn values
  int samples = 0;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out_dir;
  bool keep_runs = false;               ///< each sample a `run` output in DIR/runs/sample_NNNN
  int rank = 0, ranks = 1;              ///< this process takes samples rank, rank + ranks, ...
  const CancelFlag* cancel = nullptr;
  std::function<void(const std::string&)> log;   ///< one line per sample (may be empty)
  /// > 0: every sample's FE step DT [s], set after an accuracy preset has set its own from the
  /// mesh (the design's sensitivity reruns at half the run's step); not with keep_runs.
  double fe_dt = 0.0;
};

/// Draws and loads every sample's scene (a bad key or value throws InputError naming the sample,
/// before anything runs), then runs this rank's samples on `threads` threads and returns their
/// records in index order. Gmsh and the packer run on the calling thread before the workers
/// start (Gmsh works on global state; the wall is meshed once unless a `bodies` key is varied);
/// with keep_runs the samples run one at a time (HDF5 is not built thread-safe on Debian).
std::vector<EnsembleSample> run_ensemble_samples(const EnsembleOptions& options);

/// Records to and from text, exactly (for gathering them from MPI ranks).
std::string ensemble_samples_to_text(const std::vector<EnsembleSample>& samples);
std::vector<EnsembleSample> ensemble_samples_from_text(const std::string& text);

struct EnsemblePercentiles {
  std::string name, unit;
  int n = 0;                           ///< samples with status ok
  double p50 = 0, p90 = 0, p95 = 0, p99 = 0, min = 0, max = 0, mean = 0;
  std::vector<double> values;          ///< of the ok samples, in index order
};

struct EnsembleResult {
  std::vector<EnsembleSample> samples;   ///< all, in index order
  std::vector<EnsemblePercentiles> stats;   ///< ensemble_quantities() order
  int ok = 0, failed = 0, cancelled = 0;
  /// The design code's checks on the 95th-percentile actions (empty when no sample is ok).
  std::optional<DesignOutcome> design;
  std::string design_note;              ///< how the percentile actions were formed
};

/// The design code's checks on the ok samples' actions at percentile `high` (nearest rank) and
/// what resists (capacities such as the static factors and the retained volume) at `low`, as
/// one design run; nullopt when no sample is ok. summarize_ensemble uses 95 / 5.
std::optional<DesignOutcome> ensemble_design(const Scene& base, const EnsembleResult& r,
                                             double high, double low);

/// A distribution-free confidence interval for the p-quantile of n samples by order statistics
/// (e.g. Hahn and Meeker 1991, Statistical Intervals, 5.2): 1-based ranks lo < hi with
/// P(X_(lo) <= x_p <= X_(hi)) >= confidence, each tail at most (1 - confidence) / 2, where K,
/// the number of samples below x_p, is binomial (n, p). lo = 0 when n is too small for a lower
/// bound, hi = n + 1 for an upper one. `coverage` is the interval's exact probability.
struct RankInterval {
  int lo = 0, hi = 0;
  double coverage = 0.0;
};
RankInterval quantile_rank_interval(int n, double p, double confidence);

/// `impactwall design --ensemble N`: N samples of the scene (with `overrides`), each drawing the
/// seed of every [[dem.sources]] packing (integer(1, 2147483647)): N rock paths. They run on
/// `threads`, their records go to out_dir/ensemble.csv and ensemble.json, and the checks on the
/// 95th-percentile actions come back with the utilizations at the ranks of a 95 % confidence
/// interval of that percentile. Throws InputError for a scene without [[dem.sources]] or
/// samples < 2.
DesignEnsemble run_design_ensemble(const std::string& scene_path,
                                   const std::vector<std::string>& overrides, int samples,
                                   std::uint64_t seed, int threads, const std::string& out_dir,
                                   const CancelFlag* cancel,
                                   const std::function<void(const std::string&)>& log,
                                   double fe_dt = 0.0);

/// Percentiles and the design check over the gathered records (`base` is the scene with the
/// overrides and no drawn values: its [design] table gives the code and the inputs).
EnsembleResult summarize_ensemble(const Scene& base, std::vector<EnsembleSample> samples);

/// DIR/ensemble.csv (one row per sample) and DIR/ensemble.json (settings, percentiles, design).
void write_ensemble_csv(const std::string& path, const EnsembleOptions& o,
                        const EnsembleResult& r);
void write_ensemble_json(const std::string& path, const EnsembleOptions& o,
                         const EnsembleResult& r);
/// The percentile table as aligned text.
std::string ensemble_table(const EnsembleResult& r);

}  // namespace iw
