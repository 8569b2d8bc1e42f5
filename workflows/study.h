// `impactwall study`: what accuracy costs in time. Runs every combination of a few scene keys
// (mesh size, element order, DT, substeps, ...) through run_scene, measures the quantities of
// interest the scene has in each variant, and compares them with a reference: the finest
// variant (every varied key at its last value) or, for the paper's beam, the analytic
// (Timoshenko) frequencies the validation suite computes.
#pragma once

#include "core/sim/fe_analysis.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace iw {

/// One `--vary KEY=v1,v2,...`: the key as `--set` takes it and its values as TOML text.
struct StudyAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Parses `KEY=v1,v2,...`. Values are split at commas outside brackets, braces and quotes, so
/// `at=[1, 2],[3, 4]` gives two arrays. Throws InputError on a missing `=` or an empty value.
StudyAxis parse_study_axis(const std::string& text);

enum class StudyReference { finest, analytic };

struct StudyOptions {
  std::string scene_path;
  std::vector<StudyAxis> axes;          ///< the cartesian product, first axis outermost
  std::vector<std::string> overrides;   ///< `--set` applied to every variant, before the axes
  std::string out_dir;                  ///< variants go to out_dir/variant_NN/
  StudyReference reference = StudyReference::finest;
  const CancelFlag* cancel = nullptr;   ///< stops the running variant and the study
  /// One line per variant as it starts and ends (may be empty).
  std::function<void(const std::string&)> log;
};

/// A measured quantity of one variant ("f1 [Hz]", "peak VM quarter_span [Pa]", ...).
struct StudyQuantity {
  std::string name;   ///< e.g. "f1", "vm_quarter_span", "M_left_support", "rocks_passed"
  std::string unit;
  double value = 0.0;
};

struct StudyVariant {
  int index = 0;                          ///< 1-based, as in variant_NN
  std::vector<std::string> values;        ///< one per axis, as given
  std::string dir;
  std::string status = "ok";              ///< "ok" | "failed" | "cancelled"
  std::string message;                    ///< why it failed
  std::vector<StudyQuantity> quantities;  ///< those the scene has
  double energy_error = 0.0;              ///< max relative energy balance error of the run
  long steps = 0;                         ///< FE steps (DEM steps for a DEM-only scene)
  double wall_time_s = 0.0;               ///< meshing + analyses + writing
  /// Relative error |q - q_ref| / |q_ref| of each quantity (same order; nullopt = no reference
  /// value, or the reference is 0).
  std::vector<std::optional<double>> errors;
};

struct StudyResult {
  std::vector<StudyAxis> axes;
  std::vector<StudyVariant> variants;     ///< those run (a cancelled study stops early)
  std::vector<std::string> quantity_names;   ///< union over the variants, first seen first
  std::vector<std::string> quantity_units;
  int reference_index = -1;               ///< variant the errors are against (-1: analytic/none)
  std::string reference_note;             ///< what the reference is, in words
  std::vector<StudyQuantity> reference;   ///< the reference values
  int total_variants = 0;
  bool cancelled = false;

  /// The table as aligned text: the varied values, each quantity and its error, steps, wall
  /// time and its ratio to the reference run.
  std::string table() const;
  /// Writes the CSV (one row per variant). Throws std::runtime_error if it cannot.
  void write_csv(const std::string& path) const;
};

/// Loads every variant first (a bad key or value throws InputError naming the variant, before
/// anything runs), then runs them in order. A variant whose computation fails (SolverError) is
/// kept as a failed row; the cancel flag stops the study after the running variant.
StudyResult run_study(const StudyOptions& options);

}  // namespace iw
