// summary.json: the short machine-readable account of a run (documented in
// docs/results-format.md, section summary.json).
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/dem_analysis.h"
#include "core/sim/fe_analysis.h"

#include <string>

namespace iw {

struct SummaryInputs {
  const Scene* scene = nullptr;
  const FeMesh* mesh = nullptr;
  const FeRunResult* result = nullptr;   ///< FE analyses (may be null for a DEM-only scene)
  const DemRunResult* dem = nullptr;      ///< DEM run (null when the scene has no discs)
  const CoupledRunResult* coupled = nullptr;   ///< FE-DEM run (then result and dem point into it)
  std::string results_file;   ///< relative name of results.h5 in the output folder
  /// A run continued from a checkpoint (impactwall run --resume): the checkpoint's time [s],
  /// written as run.resumed_from_s; negative for a run that was not resumed (no such key).
  double resumed_from = -1.0;
};

/// Writes summary.json to `path` (atomically: a temporary file, then rename).
void write_summary(const std::string& path, const SummaryInputs& inputs);

/// The program's version string, "impactwall X.Y.Z".
std::string program_version();

}  // namespace iw
