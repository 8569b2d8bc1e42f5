// One linear-elastic FE body: global sparse stiffness and mass, DOF constraints (supports and
// prescribed displacements), nodal load vectors (point, edge pressure, gravity), static solve
// and support reactions. Global DOF 2i is u_x of node i, 2i+1 is u_y.
#pragma once

#include "core/fem/material.h"
#include "core/fem/mesh.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace iw {

using SparseMatrix = Eigen::SparseMatrix<double>;

class FeModel {
 public:
  FeModel(FeMesh mesh, Elastic2D material, MassModel mass_model);

  const FeMesh& mesh() const { return mesh_; }
  const Elastic2D& material() const { return material_; }
  int n_dofs() const { return 2 * mesh_.n_nodes(); }

  const SparseMatrix& stiffness() const { return stiffness_; }   ///< [N/m], full
  const SparseMatrix& mass() const { return mass_; }             ///< [kg], full
  double total_mass() const;                                     ///< [kg]

  /// Node -> element map (CSR): the slots e * nodes_per_element + k of the elements sharing
  /// node i are node_element_slots()[start[i] .. start[i + 1]), in ascending element order.
  const std::vector<int>& node_element_start() const { return node_element_start_; }
  const std::vector<int>& node_element_slots() const { return node_element_slots_; }

  Eigen::MatrixXd element_coordinates(int e) const;   ///< [n x 2]
  std::vector<int> element_dofs(int e) const;         ///< [2n]

  /// Nodes of a named set: a node set, or the nodes of an edge set. Throws InputError listing
  /// the available names when `name` is neither.
  const std::vector<int>& node_set(const std::string& name) const;

  /// Adds `k` (n_dofs x n_dofs) to the stiffness: springs to the ground (a frictional base).
  void add_stiffness(const SparseMatrix& k) { stiffness_ += k; }

  // --- constraints -------------------------------------------------------------------------
  void fix_dof(int dof, double value = 0.0);
  void fix_nodes(const std::vector<int>& nodes, bool fix_x, bool fix_y);
  int n_free() const { return static_cast<int>(free_dofs_.size()); }
  const std::vector<int>& free_dofs() const { return free_dofs_; }
  const std::vector<int>& fixed_dofs() const { return fixed_dofs_; }
  /// Full vector from free values, with prescribed values at fixed DOFs (zero when `homogeneous`).
  Eigen::VectorXd expand(const Eigen::VectorXd& free_values, bool homogeneous = false) const;
  Eigen::VectorXd restrict_to_free(const Eigen::VectorXd& full) const;
  /// The same into `out` (resized only when its size differs: no allocation in a loop).
  void expand_into(const Eigen::VectorXd& free_values, bool homogeneous, Eigen::VectorXd& out) const;
  void restrict_into(const Eigen::VectorXd& full, Eigen::VectorXd& out) const;
  SparseMatrix restrict_to_free(const SparseMatrix& full) const;   ///< free-free block

  // --- loads (full-size nodal force vectors) -----------------------------------------------
  Eigen::VectorXd point_load_at_node(int node, const Eigen::Vector2d& force) const;
  /// Shares the force among the nodes of the element containing p by the shape functions.
  Eigen::VectorXd point_load_at(const Eigen::Vector2d& p, const Eigen::Vector2d& force) const;
  /// Uniform pressure [Pa] on an edge set, positive pushing into the body.
  Eigen::VectorXd edge_pressure(const std::string& edge_set, double pressure) const;
  Eigen::VectorXd gravity(const Eigen::Vector2d& acceleration) const;

  /// Element containing p (tolerance 1e-9 in natural coordinates) and its natural coordinates;
  /// -1 when p is outside the body.
  int locate(const Eigen::Vector2d& p, std::array<double, 2>* natural = nullptr) const;

  // --- solves ------------------------------------------------------------------------------
  /// K u = f with the constraints; throws SolverError when the supports leave a mechanism.
  Eigen::VectorXd solve_static(const Eigen::VectorXd& force) const;
  /// r = K u + C v + M a - f at the fixed DOFs (zero elsewhere): the force the supports apply
  /// to the body [N]. Pass empty v / a (size 0) to drop those terms.
  Eigen::VectorXd reactions(const Eigen::VectorXd& u, const Eigen::VectorXd& force,
                            const Eigen::VectorXd& velocity = {},
                            const Eigen::VectorXd& acceleration = {},
                            const SparseMatrix* damping = nullptr) const;

 private:
  void refresh_free_dofs();

  FeMesh mesh_;
  Elastic2D material_;
  SparseMatrix stiffness_;
  SparseMatrix mass_;
  std::vector<double> prescribed_;       ///< per DOF, value when fixed
  std::vector<char> is_fixed_;           ///< per DOF
  std::vector<int> free_index_;          ///< per DOF: index among free DOFs, or -1
  std::vector<int> free_dofs_;
  std::vector<int> fixed_dofs_;
  std::map<std::string, std::vector<int>> edge_set_nodes_;
  std::vector<int> node_element_start_, node_element_slots_;
};

/// Resultants of the support reactions on a set of nodes, about the set's centroid (xc, yc):
/// N = sum Ry, V = sum Rx, M = sum ((x - xc) Ry - (y - yc) Rx) [N], [N], [N m].
struct SectionResultants {
  double normal = 0.0, shear = 0.0, moment = 0.0;
};
SectionResultants section_resultants(const FeMesh& mesh, const std::vector<int>& nodes,
                                     const Eigen::VectorXd& reactions);

}  // namespace iw
