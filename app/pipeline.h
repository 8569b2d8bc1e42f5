// The run pipeline shared by the command-line tool, the validation suite and the tests:
// scene -> mesh (Gmsh) -> analyses -> results.h5 + results.xdmf + summary.json.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/fe_analysis.h"

#include <string>

namespace iw {

/// Meshes the scene's single FE body with Gmsh (generator or .msh file).
FeMesh mesh_scene_body(const Scene& scene);

struct RunOptions {
  std::string out_dir;           ///< created if missing; empty = write nothing
  ProgressCallback progress;     ///< may be empty
};

struct RunOutcome {
  FeMesh mesh;
  FeRunResult result;
  std::string results_path;      ///< results.h5 (empty when nothing was written)
  std::string summary_path;      ///< summary.json
};

RunOutcome run_scene(const Scene& scene, const RunOptions& options);

}  // namespace iw
