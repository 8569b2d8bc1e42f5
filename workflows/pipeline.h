// The run pipeline shared by the command-line tool, the validation suite and the tests:
// scene -> mesh (Gmsh) -> analyses -> results.h5 + results.xdmf + summary.json.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/dem_analysis.h"
#include "core/sim/checkpoint.h"
#include "core/io/results_writer.h"
#include "core/sim/fe_analysis.h"

#include <memory>

#include <optional>

#include <string>

namespace iw {

/// Meshes the scene's single FE body with Gmsh (generator or .msh file).
FeMesh mesh_scene_body(const Scene& scene);

/// The absolute folder of the scene file (the working folder for a scene given as a bare file
/// name): stored with the results and in a checkpoint, the base of the scene's relative paths
/// when the run is read back or resumed from another working folder.
std::string scene_folder(const Scene& scene);

struct RunOptions {
  std::string out_dir;           ///< created if missing; empty = write nothing
  ProgressCallback progress;     ///< may be empty
  /// Read once per step (null: none). When set the run stops where it is, closes results.h5
  /// (valid, ending at the state reached) and writes summary.json with run.cancelled = true.
  const CancelFlag* cancel = nullptr;
  /// When the cancel flag stops the run, also write the checkpoint out_dir/checkpoint.iwck
  /// (temporary name, then rename), from which resume_point() and run_scene() continue.
  bool checkpoint = false;
};

/// A stopped run's folder, checked and ready to continue: the checkpoint, the scene it names
/// (its text and --set overrides, loaded again), and the results file's position.
struct ResumePoint {
  std::string dir;
  std::string checkpoint_path;
  CheckpointHeader header;
  std::unique_ptr<CheckpointReader> state;   ///< positioned after the results position
  bool has_results = false;
  ResultsPosition position;
  Scene scene;
};

/// Reads and checks DIR/checkpoint.iwck: present, complete (length and SHA-256), of this build
/// and of a scene that loads to the same hash. Throws InputError naming the file and the reason;
/// changes nothing in DIR.
ResumePoint resume_point(const std::string& dir);

struct RunOutcome {
  FeMesh mesh;
  FeRunResult result;            ///< FE analyses (empty for a DEM-only scene)
  std::optional<DemRunResult> dem;   ///< the DEM run, when the scene has discs
  std::optional<CoupledRunResult> coupled;   ///< FE-DEM run (result and dem are copies of its parts)
  std::string results_path;      ///< results.h5 (empty when nothing was written)
  std::string summary_path;      ///< summary.json
  bool cancelled = false;        ///< stopped by RunOptions::cancel before the scene's duration
  std::string checkpoint_path;   ///< written when stopped with RunOptions::checkpoint
};

/// Runs the scene. With `resume` (from resume_point(), whose scene must be `scene`), continues
/// the stopped run in resume->dir instead: results.h5 is reopened and cut back to the
/// checkpoint, the state restored, and the run goes on to the scene's end; options.out_dir must
/// be resume->dir. A completed run removes a checkpoint left in its folder.
RunOutcome run_scene(const Scene& scene, const RunOptions& options,
                     ResumePoint* resume = nullptr);

/// The scene's discs: the explicit ones, then each source zone packed (meshing/packing).
std::vector<DiscSpec> scene_discs(const Scene& scene);

}  // namespace iw
