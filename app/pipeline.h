// The run pipeline shared by the command-line tool, the validation suite and the tests:
// scene -> mesh (Gmsh) -> analyses -> results.h5 + results.xdmf + summary.json.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/dem_analysis.h"
#include "core/sim/fe_analysis.h"

#include <optional>

#include <string>

namespace iw {

/// Meshes the scene's single FE body with Gmsh (generator or .msh file).
FeMesh mesh_scene_body(const Scene& scene);

struct RunOptions {
  std::string out_dir;           ///< created if missing; empty = write nothing
  ProgressCallback progress;     ///< may be empty
  /// Read once per step (null: none). When set the run stops where it is, closes results.h5
  /// (valid, ending at the state reached) and writes summary.json with run.cancelled = true.
  const CancelFlag* cancel = nullptr;
};

struct RunOutcome {
  FeMesh mesh;
  FeRunResult result;            ///< FE analyses (empty for a DEM-only scene)
  std::optional<DemRunResult> dem;   ///< the DEM run, when the scene has discs
  std::optional<CoupledRunResult> coupled;   ///< FE-DEM run (result and dem are copies of its parts)
  std::string results_path;      ///< results.h5 (empty when nothing was written)
  std::string summary_path;      ///< summary.json
  bool cancelled = false;        ///< stopped by RunOptions::cancel before the scene's duration
};

RunOutcome run_scene(const Scene& scene, const RunOptions& options);

/// The scene's discs: the explicit ones, then each source zone packed (meshing/packing).
std::vector<DiscSpec> scene_discs(const Scene& scene);

}  // namespace iw
