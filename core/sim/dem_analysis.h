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
  double normal_stiffness = 0.0;  ///< k_n per contact [N/m] (the stiffest kind's)
  bool stiffness_auto = false;
  bool stiffness_materials = false;
  /// k_n of the rock-FE body contacts [N/m] (their stiffest; 0 without an FE body): sizes the
  /// staggered interface's step.
  double surface_stiffness = 0.0;
  /// dem.stiffness = "materials": each contact kind at the impact speed (the Hertz line
  /// contact's linear equivalent, contact_laws.h line_contact_equivalent).
  struct ContactKind {
    std::string kind;          ///< e.g. "rock-rock rock/rock", "rock-boundary rock/ground"
    double radius = 0.0;       ///< the rock's mean radius it was sized on [m]
    double k_n = 0.0;          ///< [N/m]
    double overlap = 0.0;      ///< largest overlap at the impact speed [m]
    double duration = 0.0;     ///< contact duration [s]
    double force = 0.0;        ///< largest force [N]
  };
  std::vector<ContactKind> contact_kinds;
  double impact_speed = 0.0;      ///< [m/s] the speed the auto and materials rules used
  double dt = 0.0, dt_critical = 0.0;   ///< [s]
  long steps = 0;
  double duration = 0.0;          ///< [s]
  double max_relative_energy_error = 0.0;
  DemEnergy final_energy;
  double initial_energy = 0.0;
  double wall_time_s = 0.0;
  bool cancelled = false;         ///< stopped by the cancel flag before `duration`
  double time_reached = 0.0;      ///< [s] (= duration when complete)
  std::vector<std::string> warnings;
};

/// What the FE-DEM coupling adds to the DEM set-up: the pinballs or FE edges of the FE body
/// (at their initial position) and the contact properties of its surface, the lightest nodal
/// mass behind a contact (it enters the critical step), and the FE step DT the DEM steps must
/// divide.
struct DemCouplingInputs {
  FeContacts fe;
  double node_mass = 0.0;   ///< [kg]
  double fe_dt = 0.0;       ///< DT [s]
  int substeps = 0;         ///< n (dt = DT / n); 0 = the smallest n with dt <= safety dt_crit
  std::string substeps_key = "coupling.substeps";
  /// (1 - nu^2) / E of each FE body's material [1/Pa], for dem.stiffness = "materials".
  std::vector<double> surface_compliance;
};

class DemAnalysis {
 public:
  /// `discs` are the scene's explicit discs followed by the packed sources (the caller packs,
  /// since packing lives in meshing). Throws InputError for an unknown material, a step above
  /// the critical one (unless dem.allow_unstable), an auto stiffness without a speed scale, or
  /// initial overlaps.
  /// `coupling` (may be null) adds the pinballs of an FE body and ties dt to its step.
  DemAnalysis(const Scene& scene, const std::vector<DiscSpec>& discs,
              const DemCouplingInputs* coupling = nullptr);
  ~DemAnalysis();

  /// `resume` (may be null): continue a stopped run from its checkpoint state (read after the
  /// results position); `writer` is then the reopened file, cut back to the checkpoint.
  DemRunResult run(ResultsWriter* writer, const ProgressCallback& progress = {},
                   CheckpointReader* resume = nullptr);
  /// A flag read once per step (null: none); see CancelFlag.
  void set_cancel_flag(const CancelFlag* flag) { cancel_ = flag; }
  /// When the cancel flag stops run(), the checkpoint state (the results position, then the
  /// DEM state and the run's own figures) goes to `*sink` before the stop is written.
  void set_checkpoint_sink(std::string* sink) { checkpoint_ = sink; }
  const DemSystem& system() const { return *system_; }
  DemSystem& system() { return *system_; }
  const std::vector<std::string>& material_names() const { return material_names_; }
  /// The set-up figures (stiffness, dt, dt_crit, effects, warnings) before any step.
  const DemRunResult& setup() const { return setup_; }
  int substeps() const { return substeps_; }

  // Pieces of run() for drivers that step the system themselves (the coupling).
  void write_initial(ResultsWriter& writer) const;
  void write_snapshot(ResultsWriter& writer) const;
  void write_energy(ResultsWriter& writer, double coupled_balance_error = -1.0) const;
  /// Reads the ledger: throws SolverError on NaN or on energy created beyond the tolerance;
  /// updates r.max_relative_energy_error and r.max_speed.
  void check(DemRunResult& r) const;

 private:
  /// dem.stiffness = "materials" (k_given = 0): each contact kind's k_n into p's tables, and
  /// setup_.contact_kinds; with k_given > 0 (the auto rule's or a given k_n) the kinds' linear
  /// overlap and duration at v only, the tables left empty.
  void materials_stiffness(const Scene& scene, const Discs& discs,
                           const DemCouplingInputs* coupling, double v, DemParameters& p,
                           double k_given);
  /// The contact stiffness by the scene's rule (given, auto or materials) into p and setup_.
  void size_stiffness(const Scene& scene, const Discs& discs,
                      const std::vector<RigidPolyline>& lines, const DemCouplingInputs* coupling,
                      DemParameters& p);
  /// p.dt and substeps_ from the scene or the FE step, checked against setup_.dt_critical.
  void choose_time_step(const DemSpec& dem, const DemCouplingInputs* coupling,
                        const std::string& where, DemParameters& p);
  const Scene& scene_;
  const CancelFlag* cancel_ = nullptr;
  std::string* checkpoint_ = nullptr;
  std::unique_ptr<DemSystem> system_;
  std::vector<std::string> material_names_;
  DemRunResult setup_;
  int substeps_ = 0;
  bool coupled_ = false;
};

}  // namespace iw
