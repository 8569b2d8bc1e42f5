// Runs a DEM scene: builds the discs, materials, boundaries, stiffness and time step from the
// scene (refusing a step above the critical one unless allowed), steps to the end of the
// transient with snapshots, the energy ledger and a stability watch, and reports the figures.
#pragma once

#include "core/dem/dem_system.h"
#include "core/scene/scene.h"
#include "core/sim/fe_analysis.h"

#include <memory>
#include <string>
#include <vector>

namespace iw {

class ResultsWriter;

struct DemRunResult {
  std::vector<std::string> effects;
  int discs_initial = 0;
  int discs_removed = 0;          ///< left the domain (counted, then removed)
  double max_speed = 0.0;         ///< [m/s] over the run
  double normal_stiffness = 0.0;  ///< k_n per contact [N/m]
  bool stiffness_auto = false;
  double dt = 0.0, dt_critical = 0.0;   ///< [s]
  long steps = 0;
  double duration = 0.0;          ///< [s]
  double max_relative_energy_error = 0.0;
  DemEnergy final_energy;
  double initial_energy = 0.0;
  double wall_time_s = 0.0;
  std::vector<std::string> warnings;
};

class DemAnalysis {
 public:
  /// `discs` are the scene's explicit discs followed by the packed sources (the caller packs,
  /// since packing lives in meshing). Throws InputError for an unknown material, a step above
  /// the critical one (unless dem.allow_unstable), an auto stiffness without a speed scale, or
  /// initial overlaps.
  DemAnalysis(const Scene& scene, const std::vector<DiscSpec>& discs);
  ~DemAnalysis();

  DemRunResult run(ResultsWriter* writer, const ProgressCallback& progress = {});
  const DemSystem& system() const { return *system_; }
  const std::vector<std::string>& material_names() const { return material_names_; }

 private:
  const Scene& scene_;
  std::unique_ptr<DemSystem> system_;
  std::vector<std::string> material_names_;
  DemRunResult setup_;
};

}  // namespace iw
