// T3 and T6 element matrices by Gauss quadrature on the reference triangle.
#include "core/fem/elements.h"

#include <Eigen/LU>

#include <cmath>
#include <stdexcept>

namespace iw {

const std::vector<TrianglePoint>& triangle_rule(int degree) {
  static const std::vector<TrianglePoint> one = {{1.0 / 3.0, 1.0 / 3.0, 0.5}};
  static const std::vector<TrianglePoint> three = {
      {1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0},
      {2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0},
      {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0}};
  // Six-point degree-4 rule: two orbits of three points (Dunavant 1985, table for p = 4).
  static const std::vector<TrianglePoint> six = [] {
    const double a = 0.445948490915965, wa = 0.223381589678011 / 2.0;
    const double b = 0.091576213509771, wb = 0.109951743655322 / 2.0;
    return std::vector<TrianglePoint>{{a, a, wa}, {1.0 - 2.0 * a, a, wa}, {a, 1.0 - 2.0 * a, wa},
                                      {b, b, wb}, {1.0 - 2.0 * b, b, wb}, {b, 1.0 - 2.0 * b, wb}};
  }();
  if (degree <= 1) return one;
  if (degree == 2) return three;
  if (degree <= 4) return six;
  throw std::invalid_argument("triangle_rule: degree above 4 not available");
}

void shape_functions(int order, double xi, double eta, Eigen::VectorXd& n, Eigen::MatrixXd& dn) {
  const double l1 = 1.0 - xi - eta;
  if (order == 1) {
    n.resize(3);
    dn.resize(3, 2);
    n << l1, xi, eta;
    dn << -1.0, -1.0, 1.0, 0.0, 0.0, 1.0;
    return;
  }
  n.resize(6);
  dn.resize(6, 2);
  n << l1 * (2.0 * l1 - 1.0), xi * (2.0 * xi - 1.0), eta * (2.0 * eta - 1.0), 4.0 * l1 * xi,
      4.0 * xi * eta, 4.0 * eta * l1;
  // d/dxi and d/deta, with dl1/dxi = dl1/deta = -1
  dn << -(4.0 * l1 - 1.0), -(4.0 * l1 - 1.0),  //
      4.0 * xi - 1.0, 0.0,                     //
      0.0, 4.0 * eta - 1.0,                    //
      4.0 * (l1 - xi), -4.0 * xi,              //
      4.0 * eta, 4.0 * xi,                     //
      -4.0 * eta, 4.0 * (l1 - eta);
}

std::array<double, 2> node_natural_coordinates(int order, int k) {
  static constexpr double coords[6][2] = {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}};
  if (k < 0 || k >= (order == 1 ? 3 : 6)) throw std::out_of_range("node_natural_coordinates");
  return {coords[k][0], coords[k][1]};
}

double strain_displacement(const Eigen::MatrixXd& xy, double xi, double eta, Eigen::MatrixXd& b) {
  const int n_nodes = static_cast<int>(xy.rows());
  const int order = n_nodes == 3 ? 1 : 2;
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  shape_functions(order, xi, eta, n, dn);
  const Eigen::Matrix2d jac = dn.transpose() * xy;  // [dx/dxi dy/dxi; dx/deta dy/deta]
  const double det = jac.determinant();
  const Eigen::MatrixXd dxy = dn * jac.inverse().transpose();  // [n x 2]: dN/dx, dN/dy
  b.setZero(3, 2 * n_nodes);
  for (int i = 0; i < n_nodes; ++i) {
    b(0, 2 * i) = dxy(i, 0);
    b(1, 2 * i + 1) = dxy(i, 1);
    b(2, 2 * i) = dxy(i, 1);
    b(2, 2 * i + 1) = dxy(i, 0);
  }
  return det;
}

Eigen::MatrixXd element_stiffness(const Eigen::MatrixXd& xy, const Eigen::Matrix3d& d,
                                  double thickness) {
  const int n_dofs = 2 * static_cast<int>(xy.rows());
  // B is constant for T3 and linear for straight-sided T6: the integrand B'DB has degree
  // 2(order - 1), integrated exactly by the rule of that degree.
  const int degree = xy.rows() == 3 ? 1 : 2;
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n_dofs, n_dofs);
  Eigen::MatrixXd b;
  for (const auto& q : triangle_rule(degree)) {
    const double det = strain_displacement(xy, q.xi, q.eta, b);
    k.noalias() += (q.weight * det * thickness) * (b.transpose() * d * b);
  }
  return k;
}

Eigen::MatrixXd element_mass(const Eigen::MatrixXd& xy, double density, double thickness,
                             bool lumped) {
  const int n_nodes = static_cast<int>(xy.rows());
  const int order = n_nodes == 3 ? 1 : 2;
  const int degree = 2 * order;  // N'N
  Eigen::MatrixXd scalar = Eigen::MatrixXd::Zero(n_nodes, n_nodes);
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  double mass = 0.0;
  for (const auto& q : triangle_rule(degree)) {
    shape_functions(order, q.xi, q.eta, n, dn);
    const Eigen::Matrix2d jac = dn.transpose() * xy;
    const double w = q.weight * jac.determinant() * density * thickness;
    scalar.noalias() += w * (n * n.transpose());
    mass += w;
  }
  if (lumped) {
    const double diag_sum = scalar.diagonal().sum();
    const Eigen::VectorXd diag = scalar.diagonal() * (mass / diag_sum);
    scalar = diag.asDiagonal();
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * n_nodes, 2 * n_nodes);
  for (int i = 0; i < n_nodes; ++i)
    for (int j = 0; j < n_nodes; ++j) {
      m(2 * i, 2 * j) = scalar(i, j);
      m(2 * i + 1, 2 * j + 1) = scalar(i, j);
    }
  return m;
}

Eigen::VectorXd element_body_force(const Eigen::MatrixXd& xy, double density, double thickness,
                                   const Eigen::Vector2d& acceleration) {
  const int n_nodes = static_cast<int>(xy.rows());
  const int order = n_nodes == 3 ? 1 : 2;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * n_nodes);
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  for (const auto& q : triangle_rule(order)) {
    shape_functions(order, q.xi, q.eta, n, dn);
    const Eigen::Matrix2d jac = dn.transpose() * xy;
    const double w = q.weight * jac.determinant() * density * thickness;
    for (int i = 0; i < n_nodes; ++i) {
      f(2 * i) += w * n(i) * acceleration(0);
      f(2 * i + 1) += w * n(i) * acceleration(1);
    }
  }
  return f;
}

Eigen::VectorXd edge_traction_force(const Eigen::MatrixXd& nodes_xy,
                                    const Eigen::Vector2d& traction, double thickness) {
  const double length = (nodes_xy.row(1) - nodes_xy.row(0)).norm();
  const double total = length * thickness;
  Eigen::VectorXd weights(nodes_xy.rows());
  if (nodes_xy.rows() == 2)
    weights << 0.5, 0.5;
  else
    weights << 1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0;  // int of quadratic 1D shape functions / length
  Eigen::VectorXd f(2 * nodes_xy.rows());
  for (Eigen::Index i = 0; i < nodes_xy.rows(); ++i) {
    f(2 * i) = weights(i) * total * traction(0);
    f(2 * i + 1) = weights(i) * total * traction(1);
  }
  return f;
}

std::array<double, 2> natural_coordinates(const Eigen::MatrixXd& xy, const Eigen::Vector2d& p) {
  Eigen::Matrix2d a;
  a.col(0) = (xy.row(1) - xy.row(0)).transpose();
  a.col(1) = (xy.row(2) - xy.row(0)).transpose();
  const Eigen::Vector2d r = a.inverse() * (p - xy.row(0).transpose());
  return {r(0), r(1)};
}

}  // namespace iw
