// Element routines for straight-sided T3 and T6 triangles as free functions of plain Eigen
// matrices: shape functions, strain-displacement matrix, stiffness, mass, body-force and
// edge-traction vectors. DOF order within an element: (u0, v0, u1, v1, ...).
// Natural coordinates (xi, eta): node 0 at (0,0), 1 at (1,0), 2 at (0,1); T6 mid-edge nodes
// 3 = (1/2,0), 4 = (1/2,1/2), 5 = (0,1/2). Zienkiewicz & Taylor vol. 1, ch. 8-9.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace iw {

/// Quadrature point on the reference triangle: (xi, eta) and weight (weights sum to 1/2).
struct TrianglePoint {
  double xi, eta, weight;
};
/// Exact for polynomials of degree 1, 2 and 4: 1, 3 and 6 points (Strang & Fix / Dunavant).
const std::vector<TrianglePoint>& triangle_rule(int degree);

/// Shape functions N [n] and their natural derivatives dN [n x 2] for n = 3 (order 1) or 6.
void shape_functions(int order, double xi, double eta, Eigen::VectorXd& n, Eigen::MatrixXd& dn);

/// Natural coordinates of node k of an element of `order`.
std::array<double, 2> node_natural_coordinates(int order, int k);

/// B [3 x 2n] at (xi, eta) for element nodes `xy` [n x 2]; returns det(J) (2 x area for T3).
double strain_displacement(const Eigen::MatrixXd& xy, double xi, double eta, Eigen::MatrixXd& b);

/// Element stiffness [2n x 2n] = int B' D B t dA.
Eigen::MatrixXd element_stiffness(const Eigen::MatrixXd& xy, const Eigen::Matrix3d& d,
                                  double thickness);

/// Element mass [2n x 2n]: consistent int rho t N'N dA, or lumped by HRZ diagonal scaling
/// (Hinton, Rock & Zienkiewicz 1976), which keeps the element mass and, unlike row sums, gives
/// positive corner masses for T6.
Eigen::MatrixXd element_mass(const Eigen::MatrixXd& xy, double density, double thickness,
                             bool lumped);

/// Consistent nodal forces [2n] of a uniform body acceleration g: int rho t N' g dA.
Eigen::VectorXd element_body_force(const Eigen::MatrixXd& xy, double density, double thickness,
                                   const Eigen::Vector2d& acceleration);

/// Consistent nodal forces on a straight edge with `nodes_xy` [2 x 2] (a, b) or [3 x 2]
/// (a, b, mid) under a uniform traction [Pa]: int N' traction t ds. Returns [2 x 2|3] forces
/// per node (column k = node k) flattened as (fx_a, fy_a, fx_b, fy_b[, fx_m, fy_m]).
Eigen::VectorXd edge_traction_force(const Eigen::MatrixXd& nodes_xy,
                                    const Eigen::Vector2d& traction, double thickness);

/// Natural coordinates of point p in a straight-sided element with corners xy.row(0..2).
std::array<double, 2> natural_coordinates(const Eigen::MatrixXd& xy, const Eigen::Vector2d& p);

}  // namespace iw
