// Pinballs (Teixeira et al., section 4; docs/design.md, coupling/): massless discs embedded in the boundary
// elements of an FE body. Their centres and velocities are interpolated from the element's nodes
// with the shape functions at the centre; the rotation they need for the tangential relative
// velocity is the element's rigid rotation rate (1/2 curl v). The contact force on a pinball goes
// back to the element's nodes with the shape functions evaluated at the contact point, so the
// nodal forces sum to the force, have its moment and do its virtual work.
//
// Placement rule: each boundary edge (length L) carries `per_edge` pinballs of radius
// r = L / (2 per_edge), centred at the points (k + 1/2) L / per_edge along the edge, moved by r
// into the body along the inward normal: they touch the edge line from inside and their neighbours
// on the same edge. As spheres, the surface a rock meets is the edge itself at the tangent points
// and a shallow dip between them (the known bumpiness of pinballs); by default a rock meets the
// polyline through those tangent points instead (add_faces(); Pinballs, docs/design.md).
#pragma once

#include "core/dem/dem_system.h"
#include "core/fem/mesh.h"

#include <Eigen/Core>

#include <vector>

namespace iw {

class PinballLayout {
 public:
  /// Places `per_edge` >= 1 pinballs on every boundary edge of `mesh`. Each connected part of
  /// the mesh (mesh_parts) is an FE body: a pinball of part p has body index `body` + p.
  PinballLayout(const FeMesh& mesh, int per_edge, int body = 0);

  [[nodiscard]] std::size_t size() const { return element_.size(); }
  [[nodiscard]] int element(std::size_t k) const { return element_[k]; }
  /// FE body of pinball k (`body` + its element's part).
  [[nodiscard]] int body(std::size_t k) const { return body_ + part_[static_cast<std::size_t>(element_[k])]; }
  /// Number of parts (FE bodies) of the mesh.
  [[nodiscard]] int n_bodies() const { return n_parts_; }
  [[nodiscard]] double radius(std::size_t k) const { return radius_[k]; }
  /// Centre of pinball k in the undeformed body [m].
  [[nodiscard]] Eigen::Vector2d reference_centre(std::size_t k) const;

  /// Pinballs at rest in the undeformed body (the DEM's initial state).
  [[nodiscard]] Pinballs initial() const;
  /// Fills the polyline surface's arrays of `p` (Pinballs::face_nx and the others) for this
  /// layout.
  void add_faces(Pinballs& p) const;
  /// Sets positions, velocities and rotation rates of `out` from the full nodal displacement and
  /// velocity vectors u, v [2 #nodes] (DOF 2i = x of node i).
  void kinematics(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Pinballs& out) const;
  /// Adds to the full nodal force vector f [2 #nodes] the nodal forces of a force [N] and a
  /// moment about the centre [N m] on pinball k, by the transpose of kinematics(): f_i =
  /// N_i(c) force + moment d(omega)/d(v_i), omega = 1/2 curl v at the centre. So the nodal
  /// forces do, in any nodal velocity field, exactly the work the DEM books on the pinball
  /// (force . v_centre + moment omega), sum to the force, and have its moment plus `moment`
  /// about any point (for a force through the contact point p: moment = (p - c) x force).
  void scatter_force(std::size_t k, const Eigen::Vector2d& force, double moment,
                     Eigen::VectorXd& f) const;
  /// Nodal forces of one pinball force into `f` (the element's nodes and the weights used), for
  /// tests: returns the shape functions at the point.
  [[nodiscard]] Eigen::VectorXd weights_at(std::size_t k, const Eigen::Vector2d& point) const;
  /// Node indices of pinball k's element.
  [[nodiscard]] std::vector<int> nodes(std::size_t k) const;

 private:
  const FeMesh& mesh_;
  int body_ = 0;
  std::vector<int> part_;   ///< per element
  int n_parts_ = 0;
  std::vector<int> element_;
  std::vector<double> radius_;
  std::vector<Eigen::Vector2d> face_normal_;   ///< outward, of the pinball's edge
  std::vector<int> left_, right_;              ///< neighbours along the boundary loop
  std::vector<Eigen::VectorXd> n_centre_;    ///< shape functions at the centre
  std::vector<Eigen::MatrixXd> dn_centre_;   ///< their x, y derivatives [n x 2]
};

/// The edge mode: the boundary of the body as closed polylines through its boundary
/// nodes (corners, and for T6 the mid-edge nodes between them), body on the left. A vertex is a
/// node: it moves with the node's displacement and velocity, and a force at parameter s of a
/// segment goes to its two end nodes as (1 - s) and s (force and moment kept). A loop's body
/// index is `body` + the mesh part it bounds; the loops of two parts do not touch each other
/// (edge-edge contact is not built: the pinball mode is the one for several bodies).
class EdgeLayout {
 public:
  explicit EdgeLayout(const FeMesh& mesh, int body = 0);
  [[nodiscard]] const std::vector<std::vector<int>>& nodes() const { return loops_; }
  [[nodiscard]] FeEdges initial() const;
  /// Vertex positions and velocities of `out` from the full u, v vectors.
  void kinematics(const Eigen::VectorXd& u, const Eigen::VectorXd& v, FeEdges& out) const;
  /// Adds the nodal forces of `f` (scaled by `factor`) to the full force vector.
  void scatter_force(const EdgeForce& f, double factor, Eigen::VectorXd& out) const;

 private:
  const FeMesh& mesh_;
  int body_ = 0;
  std::vector<std::vector<int>> loops_;
  std::vector<int> loop_part_;
};

}  // namespace iw
