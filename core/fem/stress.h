// Stress recovery from a displacement field: element stresses (at the centroid), stresses at
// element nodes averaged over the elements sharing each node, and von Mises from the averaged
// components. Probes ask for the same quantities at one node or one point.
#pragma once

#include "core/fem/fe_model.h"

#include <Eigen/Core>

#include <vector>

namespace iw {

/// Stress (sxx, syy, sxy) [Pa] in element e at natural coordinates (xi, eta).
Eigen::Vector3d element_stress(const FeModel& model, const Eigen::VectorXd& u, int e, double xi,
                               double eta);

struct StressField {
  Eigen::MatrixX3d element;        ///< #elements by 3, at the centroid [Pa]
  Eigen::MatrixX3d nodal;          ///< #nodes by 3, unweighted average over sharing elements
  Eigen::VectorXd von_mises_nodal; ///< #nodes, from the averaged components [Pa]
};
StressField recover_stress(const FeModel& model, const Eigen::VectorXd& u);

/// recover_stress() over and over on one model (a run's stress records): each element's
/// strain-displacement matrices and DOFs computed once, and nothing allocated per call once
/// `out` has its sizes. recover_stress() is one construction and one recover().
class StressRecovery {
 public:
  explicit StressRecovery(const FeModel& model);
  void recover(const Eigen::VectorXd& u, StressField& out);

 private:
  const FeModel& model_;
  Eigen::Matrix3d d_;
  int per_ = 3;
  bool t3_ = true;
  /// Per element: B at the centroid, then (T6) at each of its nodes.
  std::vector<Eigen::MatrixXd> b_;
  std::vector<int> dofs_;       ///< per element, 2 per node
  Eigen::MatrixX3d at_nodes_;   ///< T6: row e per + k = node k of e
};

/// A precomputed stress probe: the same averaged value as StressField::nodal at a node, or the
/// containing element's stress at a point, evaluated without recovering the whole field.
class StressProbe {
 public:
  static StressProbe at_node(const FeModel& model, int node);
  static StressProbe at_point(const FeModel& model, const Eigen::Vector2d& p);  ///< throws outside
  Eigen::Vector3d evaluate(const FeModel& model, const Eigen::VectorXd& u) const;
  Eigen::Vector2d position;
  int node = -1;   ///< -1 for a point probe

 private:
  /// One element's contribution: sigma = (D B) u_e, with D B evaluated once at set-up so that
  /// a probe costs a small matrix-vector product per record.
  struct Sample {
    Eigen::MatrixXd stress_matrix;   ///< D B [3 x 2n]
    std::vector<int> dofs;           ///< [2n]
  };
  void add_sample(const FeModel& model, int element, double xi, double eta);
  std::vector<Sample> samples_;
};

}  // namespace iw
