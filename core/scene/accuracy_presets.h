// Accuracy presets (`accuracy = "fast" | "standard" | "fine"`, docs/accuracy.md): the one table
// of presets, each a fraction of the scene's own staggered contact limit 2 sqrt(m_node / k_n)
// for the FE step DT (applied by core/sim/accuracy.h once the wall is meshed) and a DEM safety
// factor, with the error and cost measured for it by `impactwall study` on the paper's two
// coupled scenes.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace iw {

/// What a preset gave on one paper scene against the fine preset (`impactwall study`,
/// docs/accuracy.md has the commands and the full tables).
struct AccuracyMeasurement {
  double ledger_error = 0.0;   ///< coupled energy ledger error of the run [-]
  double peak_change = 0.0;    ///< largest relative change of a peak against fine [-]
  double cost_ratio = 0.0;     ///< wall time / the fine preset's wall time [-]
};

struct AccuracyPreset {
  std::string_view name;
  double dt_factor = 0.0;    ///< DT = dt_factor x the staggered contact limit [-]
  double dem_safety = 0.0;   ///< dem.safety (DEM dt <= safety x its critical step) [-]
  /// samples/impact_wall.toml (paper 5.2), its first 1.2 s (the rocks reach the wall at 0.65 s).
  AccuracyMeasurement impact_wall;
  /// samples/beam_impact.toml (paper 5.1), its 0.1 s.
  AccuracyMeasurement beam_impact;
  /// The impact wall's nodal von Mises peak over that time [Pa] and the run's wall time per
  /// simulated second [s/s] (the wizard shows them).
  double impact_wall_peak_von_mises = 0.0;
  double impact_wall_seconds_per_simulated_second = 0.0;
};

/// fast, standard, fine, in that order (coarse to fine).
std::span<const AccuracyPreset> accuracy_presets();
/// The preset called `name`, or null.
const AccuracyPreset* find_accuracy_preset(std::string_view name);
/// "fast", "standard", "fine" (for messages and the loader's choice list).
std::vector<std::string> accuracy_preset_names();

}  // namespace iw
