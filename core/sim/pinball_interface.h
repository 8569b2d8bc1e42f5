// The rock-wall interface solved within each lockstep coupled step (docs/design.md, "FE-DEM
// coupling", "Interface solve").
//
// The FE step is linear: under the scene's loads alone it would end at u_free, and a
// step-averaged extra load f moves that end by dt^2/2 S^-1 f. The pinballs' end positions
// (and rotations) are therefore x = x_free + H F, where F holds the forces and moments on the
// pinballs and H is the pinball-to-pinball compliance of the step. The DEM's pinball forces
// F(x) are evaluated at the discs' end-of-step positions (velocity Verlet has them before the
// forces), so the interface is the small system x = x_free + H F(x), solved by Newton's method
// with the normal spring-dashpot slopes of the contacts. The pinballs then move on the path the
// FE really takes over the step, and the work the discs do on them equals the work the FE
// receives (to the solve's tolerance): nothing is predicted, nothing is created or lost at the
// interface.
//
// H is built lazily: the response columns of a pinball (three FE solves: unit force in x, in y,
// unit moment) are computed the first time it is touched and kept.
#pragma once

#include "core/coupling/pinballs.h"
#include "core/dem/dem_system.h"
#include "core/sim/checkpoint.h"
#include "core/sim/fe_analysis.h"

#include <Eigen/Core>
#include <vector>

namespace iw {

struct InterfaceSolveStats {
  long solves = 0;            ///< steps with at least one disc-pinball contact
  long iterations = 0;        ///< trial evaluations over those steps
  int max_iterations = 0;     ///< in one step
  long unconverged = 0;       ///< steps that ended at the iteration cap
  double max_residual = 0.0;  ///< largest |x_end - (x_free + H F)| left [m or rad]
  long columns = 0;           ///< pinballs whose response columns were computed
  long deferred = 0;          ///< contacts left to the next step (no fixed point this step)
};

class PinballInterface {
 public:
  PinballInterface(const FeAnalysis& fe, const PinballLayout& layout);
  /// Between DemSystem::begin_step() and end_step(): sets sim.pinballs() to the end-of-step
  /// positions of the FE step that the forces they produce will give, on straight paths from
  /// where the DEM had them (velocity: the path's rate; rotation rate: the mean over the step
  /// of the element rotation). `u_n`: the FE's full displacement at the step's start.
  void solve(DemSystem& sim, const Eigen::VectorXd& u_n, double dt);
  [[nodiscard]] const InterfaceSolveStats& stats() const { return stats_; }
  /// What one step hands the next (the last loads, the first estimate of the next step), and
  /// the counts, for a checkpoint; restore() into an interface of the same scene.
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

 private:
  struct Column {   // end-of-step change of every pinball's x, y, theta per unit load on one
    std::vector<double> x[3], y[3], theta[3];   // [load: Fx, Fy, M]
  };
  const Column& column(std::size_t p);
  void set_kinematics(DemSystem& sim, double dt);
  void target_from(const std::vector<DemSystem::PinballTrial>& trial);
  /// The start and free end of this step, and the first estimate ex_ (the last step's loads).
  void start_step(const DemSystem& sim, const Eigen::VectorXd& u_n);
  /// The trial forces at the estimate, without the contacts that left and came back this step.
  const std::vector<DemSystem::PinballTrial>& trial_without_recurring(DemSystem& sim);
  /// Largest |estimate - free end| in x and y.
  double distance_to_free_end() const;
  /// Largest |target - estimate| in x, y and theta (the residual of x = x_free + H F(x)).
  double distance_to_target() const;
  /// The Newton step's rows_ and terms_: each contact's normal (and sticking tangent) row.
  void newton_rows(const std::vector<DemSystem::PinballTrial>& trial);
  /// Keeps the residual target - estimate in rx_, ry_, rt_ and moves the estimate onto it.
  void move_to_target();
  /// resp_: every pinball's response to each row's unit load.
  void row_responses();
  /// Solves (K^-1 + E' H E) z = E' R for the rows' loads z, into row_loads_.
  void solve_row_loads();
  /// Takes the response to the rows' loads z off the estimate.
  void subtract_row_responses();

  const FeAnalysis& fe_;
  const PinballLayout& layout_;
  std::size_t n_ = 0;                      // pinballs
  std::vector<double> ref_x_, ref_y_;      // undeformed centres
  std::vector<Column> columns_;
  std::vector<char> has_column_;
  InterfaceSolveStats stats_;
  // Per step (sized once).
  Eigen::VectorXd u_free_, f_unit_, du_;
  Pinballs free_, start_, scratch_;
  std::vector<double> start_x_, start_y_;
  std::vector<double> ex_, ey_, et_;       // end-of-step estimate: x, y, theta
  std::vector<double> tx_, ty_, tt_;       // x_free + H F for the last trial's F
  std::vector<double> load_[3];            // last trial's Fx, Fy, M per pinball
  std::vector<std::size_t> loaded_;        // pinballs with a load in the last trial
  std::vector<char> is_loaded_;
  struct Seen {   // a disc-pinball contact met by this step's trials
    std::uint64_t key;
    bool now, left;   // in the current trial; absent from a trial after being in one
  };
  std::vector<Seen> seen_;
  struct Row {   // one row of the Newton step's E: a contact's direction at its pinballs
    std::size_t first, count;   // its terms in terms_
    Eigen::Vector2d dir;
    double slope;
  };
  struct Term {
    std::size_t pinball;
    double share;
    double moment;   // share (arm x dir): the moment of the row's unit load on the pinball
  };
  std::vector<Row> rows_;
  std::vector<Term> terms_;
  std::vector<double> resp_;   // per row: the x, y, theta response of every pinball
  std::vector<double> rx_, ry_, rt_;       // residual target - estimate of the Newton step
  std::vector<double> row_matrix_;         // K^-1 + E' H E, row-major (m x m)
  std::vector<double> row_loads_;          // E' R, then the rows' loads z
};

}  // namespace iw
