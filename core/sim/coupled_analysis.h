// FE-DEM coupled run (Teixeira et al., section 4; docs/design.md, sim/): one FE body (SS22 at DT) and the
// discs (velocity Verlet at dt = DT / n) meet through pinballs.
//
// Lockstep with pinballs (one DEM step per FE step, the default coupling.interface = "solved"):
// the DEM kicks and drifts, the pinballs' end positions are solved so that they are where the FE
// step under their forces ends (pinball_interface.h), then the DEM evaluates its forces there and
// the FE takes its step with their impulse: the rocks' work on the wall is the wall's.
//
// Otherwise, multi-rate step over [t, t + DT]:
//   1. the FE state (u_n, v_n) at t predicts the pinballs at t + DT, x_n + DT v_n (the FE
//      velocity over the step is not known before the FE solve: the explicit predictor of a
//      staggered scheme); each pinball goes there on a straight path from where the DEM last had
//      it, at constant velocity over the substeps (continuous path, no jumps);
//   2. the DEM takes n steps of dt; the contact forces on the pinballs after each substep are
//      sent to the element nodes by the shape functions at the contact point and summed times dt
//      (the impulse);
//   3. the FE takes one SS22 step with its own loads plus impulse / DT as the step-averaged load.
// n = 1 is lockstep. The coupled energy ledger is the DEM ledger (with the work done on the body,
// `transferred`) plus the FE one; the mismatch between the work the discs did on the pinballs
// and the work the averaged load did on the body is the coupling error it reports.
#pragma once

#include "core/coupling/pinballs.h"
#include "core/stability/wall_load.h"
#include "core/sim/dem_analysis.h"
#include "core/sim/fe_analysis.h"
#include "core/sim/pinball_interface.h"

#include <memory>
#include <vector>

namespace iw {

/// Stress history at one node, for the nodes found critical after the run.
struct NodeHistory {
  int node = -1;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();   ///< [m]
  double max_von_mises = 0.0, time_of_max = 0.0;        ///< [Pa], [s]
  std::vector<double> t, sigma_xx, sigma_yy, sigma_xy, von_mises;   ///< [s], [Pa]
};

/// The state at a snapshot time, kept for reports (figures): rocks and the wall.
struct CoupledSnapshot {
  double t = 0.0;                          ///< [s]
  std::vector<double> x, y, radius;        ///< rocks in the domain [m]
  Eigen::VectorXd displacement;            ///< full nodal vector [m]
  Eigen::VectorXd von_mises;               ///< nodal [Pa]
};

/// Wall time of a coupled run by phase [s], summed over the FE steps this process ran.
struct CoupledPhases {
  double detection = 0.0;        ///< DEM contact detection: list checks, NBS grid rebuilds
  double contact_forces = 0.0;   ///< DEM contact laws, force sums, ledger terms
  double dem_integration = 0.0;  ///< DEM kick-drift, removal, energies, sleep rule
  double fe_solve = 0.0;         ///< FeAnalysis::step_transient (SS22, loads, FE ledger)
  double coupling = 0.0;         ///< pinball or edge paths from the FE state, forces to nodes
  double output = 0.0;           ///< rock watch, stress records, snapshots, coupled ledger
  long steps = 0;                ///< FE steps timed
  [[nodiscard]] double total() const {
    return detection + contact_forces + dem_integration + fe_solve + coupling + output;
  }
};

struct CoupledRunResult {
  FeRunResult fe;
  DemRunResult dem;
  std::vector<std::string> effects;   ///< FE, DEM and coupling contributors, each once
  int substeps = 1;                   ///< n
  double fe_dt = 0.0, dem_dt = 0.0;   ///< DT, dt [s]
  std::string mode = "pinballs";     ///< "pinballs" | "edges"
  int pinballs = 0;                   ///< 0 in the edge mode
  double pinball_radius_min = 0.0, pinball_radius_max = 0.0;   ///< [m]
  double node_mass_min = 0.0;         ///< lightest nodal mass behind a pinball [kg]
  double staggered_limit = 0.0;       ///< 2 sqrt(m_node / k_n) [s]
  double max_relative_energy_error = 0.0;   ///< coupled ledger
  CoupledPhases phases;               ///< wall time by phase (this process's steps)
  double transferred = 0.0;           ///< work of the discs on the body [J]
  double received = 0.0;              ///< work of the averaged coupling load on the body [J]
  /// |transferred - received| over the wall's own energy (its largest kinetic + strain energy
  /// above a static start, plus the largest work it had received): at the end, and the largest
  /// at the ledger's evaluations.
  double wall_relative_energy_error = 0.0, wall_relative_energy_error_max = 0.0;
  double fe_numerical_dissipation = 0.0;   ///< SS22's (theta > 1/2) [J]
  bool interface_solved = false;   ///< the lockstep interface solve ran (pinball_interface.h)
  InterfaceSolveStats interface;
  /// The rocks' load on the wall as a resultant, the mean over rows of about 0.1 ms (whole FE
  /// steps; also /wall_load in the results file): what the rigid-block checks read.
  WallLoadHistory wall_load;
  std::vector<NodeHistory> critical;  ///< K nodes with the highest peak von Mises
  std::vector<CoupledSnapshot> snapshots;   ///< at the scene's snapshot times
  // Principal stresses over every node and record (nodal averaged stresses, at probe steps).
  double max_tension = 0.0, max_tension_time = 0.0;           ///< largest sigma_1 [Pa], [s]
  double max_compression = 0.0, max_compression_time = 0.0;   ///< largest -sigma_2 [Pa], [s]
  int max_tension_node = -1, max_compression_node = -1;
  // Rocks against the wall: the wall line is the body's x-extent; the uphill side is where the
  // discs start.
  int retained = 0;             ///< in the domain at the end and never beyond the wall
  int passed = 0;               ///< centre went beyond the far side of the wall
  double highest_at_wall = 0.0; ///< highest rock point over the wall's x-extent [m] (y)
  double retained_volume = 0.0; ///< of the retained rocks [m^3] (per thickness of the scene)
  int rocks_at_wall = 0;        ///< rocks whose centre came within a radius of the wall's extent
  double speed_95_at_wall = 0.0;   ///< 95th percentile (nearest rank) of their largest speed there
  double max_speed_at_wall = 0.0;  ///< [m/s]
  /// Largest kinetic energy (translation + rotation) of one rock while its centre is within a
  /// radius of the wall's x-extent [J] (per thickness of the scene).
  double max_energy_at_wall = 0.0;
  double wall_time_s = 0.0;
  bool cancelled = false;       ///< stopped by the cancel flag before the scene's duration
  double time_reached = 0.0;    ///< [s] (= the duration when complete)
  std::vector<std::string> warnings;
};

class CoupledAnalysis {
 public:
  /// Builds the FE body on `mesh`, its pinballs and the DEM. Throws InputError as FeAnalysis and
  /// DemAnalysis do, and when the scene has no transient analysis.
  CoupledAnalysis(const Scene& scene, FeMesh mesh, const std::vector<DiscSpec>& discs);
  ~CoupledAnalysis();
  /// `resume` (may be null): continue a stopped run from its checkpoint state (read after the
  /// results position); `writer` is then the reopened file, cut back to the checkpoint.
  CoupledRunResult run(ResultsWriter* writer, const ProgressCallback& progress = {},
                       CheckpointReader* resume = nullptr);
  /// A flag read once per FE step (null: none); see CancelFlag.
  void set_cancel_flag(const CancelFlag* flag) { cancel_ = flag; }
  /// When the cancel flag stops run(), the checkpoint state (the results position, the FE and
  /// DEM states and the run's accumulators) goes to `*sink` before the stop is written.
  void set_checkpoint_sink(std::string* sink) { checkpoint_ = sink; }
  /// Called after every FE step with the step's number (1-based) and the rocks' load on the
  /// wall over it (the step-averaged nodal force the FE took, full DOF vector [N]): the design's
  /// sensitivity replays it on other walls, one way (workflows/sensitivity.h).
  using FeLoadObserver = std::function<void(long step, const Eigen::VectorXd& load)>;
  void set_fe_load_observer(FeLoadObserver observer) { fe_load_observer_ = std::move(observer); }

  const FeAnalysis& fe() const { return *fe_; }
  const DemAnalysis& dem() const { return *dem_; }
  const PinballLayout& pinballs() const { return *layout_; }
  /// 2 sqrt(m_node / k_n) [s] (times 0.25 in the edge mode), known after construction.
  double staggered_limit() const { return staggered_limit_; }

 private:
  class Run;   // one run's loop state and its begin / step / stop / finish (coupled_analysis.cpp)
  const Scene& scene_;
  const CancelFlag* cancel_ = nullptr;
  FeLoadObserver fe_load_observer_;
  std::string* checkpoint_ = nullptr;
  std::unique_ptr<FeAnalysis> fe_;
  std::unique_ptr<PinballLayout> layout_;
  std::unique_ptr<EdgeLayout> edge_layout_;   ///< edge mode only
  std::unique_ptr<DemAnalysis> dem_;
  double node_mass_min_ = 0.0;
  double staggered_limit_ = 0.0;
  std::vector<std::string> warnings_;
};

}  // namespace iw
