// A wall standing on a frictional base instead of fixed supports (docs/design.md, "Frictional
// base"): each node of a horizontal base edge set rests on a unilateral Winkler spring with a
// dashpot, and on a tangential spring capped by Coulomb friction. The base forces are explicit:
// the transient driver evaluates them once per step at the step's predicted midpoint
// u_n + dt/2 v_n and applies them as a load over the step, so the FE step stays linear.
#pragma once

#include "core/fem/fe_model.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <string>
#include <vector>

namespace iw {

/// The base's motion at one state: what the stability checks read from a run.
struct BaseMotion {
  double slide = 0.0;      ///< mean horizontal displacement of the base nodes [m]
  double rotation = 0.0;   ///< rigid tilt of the base, > 0 tipping toward +x [rad]
  double uplift = 0.0;     ///< share of the base length whose nodes have lifted off [-]
};

/// The motion of a frictional base at each recorded instant (/base_motion in results.h5).
struct BaseMotionHistory {
  std::vector<double> t, slide, rotation, uplift;   ///< [s], [m], [rad], [-]
};

/// A frictional base's parameters (a scene's [[supports]] with type = "frictional").
struct FrictionalBaseSpec {
  std::string set;                       ///< the base's edge set
  double friction = 0.0;                 ///< mu [-]
  double subgrade_modulus = 0.0;         ///< k_v: base pressure per settlement [Pa/m]
  double shear_subgrade_modulus = 0.0;   ///< k_h [Pa/m]; 0 = k_v
  double damping_ratio = 0.05;           ///< of each base spring on its node's mass [-]
};

class FrictionalBase {
 public:
  /// The base of `model` on the node set or edge set `spec.set` (an edge set: the tributary
  /// lengths come from its edges). Throws InputError when the set is not a flat horizontal edge
  /// set of the body's boundary or the parameters are out of range.
  FrictionalBase(const FeModel& model, const FrictionalBaseSpec& spec);

  const std::vector<int>& nodes() const { return nodes_; }
  double level() const { return y0_; }                   ///< y of the base [m]
  double x_min() const { return x_min_; }
  double x_max() const { return x_max_; }
  double friction() const { return mu_; }

  /// The bonded base (normal and tangential springs both active, no friction limit): a
  /// diagonal stiffness [N/m] over the body's DOFs, for the static start and the modes.
  SparseMatrix linear_stiffness(int n_dofs) const;
  /// The largest sqrt(k / m) of a base node's springs on its lumped mass [rad/s]: an explicit
  /// step needs dt well below 2 / omega.
  double max_omega() const;

  /// The base forces on the body [N] (full DOF vector `f`, overwritten) at the displacement
  /// `u` and velocity `v` (full vectors), and the tangential springs' anchors moved where a
  /// node slides or has lifted off (the friction's history).
  void evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& f);
  /// The same forces without moving the anchors.
  void forces(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& f) const;

  BaseMotion motion(const Eigen::VectorXd& u) const;

  /// The friction's history, for a checkpoint: the tangential springs' anchors [m], in the
  /// order of nodes(); set_anchors throws std::invalid_argument on a size that does not fit.
  const std::vector<double>& anchors() const { return anchor_; }
  void set_anchors(std::vector<double> anchors);

 private:
  void law(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& f,
           std::vector<double>* anchors) const;
  std::vector<int> nodes_;
  std::vector<double> weight_;        ///< integral of the node's shape function over the base x thickness [m^2]
  std::vector<double> k_n_, k_t_, c_n_;   ///< per node [N/m], [N/m], [N s/m]
  std::vector<double> mass_;          ///< per node, the body's mass diagonal scaled to its total [kg]
  std::vector<double> anchor_;        ///< tangential springs' anchors [m] (u_x at zero force)
  std::vector<double> model_x_;       ///< the nodes' x [m]
  double mu_ = 0.0, y0_ = 0.0, x_min_ = 0.0, x_max_ = 0.0, length_ = 0.0;
  double zeta_ = 0.0;
};

}  // namespace iw
