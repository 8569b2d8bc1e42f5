// Unit tests of the element routines and the material: quadrature exactness, shape-function
// partition of unity, rigid-body modes of the stiffness, element mass, von Mises by hand.
#include "core/fem/elements.h"
#include "core/fem/material.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>

namespace iw {
namespace {

Eigen::MatrixXd t6_coordinates() {
  Eigen::MatrixXd xy(6, 2);
  xy << 0.1, 0.2, 1.3, 0.1, 0.4, 1.1, 0, 0, 0, 0, 0, 0;
  xy.row(3) = 0.5 * (xy.row(0) + xy.row(1));
  xy.row(4) = 0.5 * (xy.row(1) + xy.row(2));
  xy.row(5) = 0.5 * (xy.row(2) + xy.row(0));
  return xy;
}

TEST(TriangleRule, IntegratesMonomialsExactlyUpToItsDegree) {
  // int_T xi^p eta^q = p! q! / (p + q + 2)!  on the reference triangle.
  auto exact = [](int p, int q) {
    return std::tgamma(p + 1) * std::tgamma(q + 1) / std::tgamma(p + q + 3);
  };
  for (int degree : {1, 2, 4})
    for (int p = 0; p <= degree; ++p)
      for (int q = 0; p + q <= degree; ++q) {
        double sum = 0.0;
        for (const auto& pt : triangle_rule(degree))
          sum += pt.weight * std::pow(pt.xi, p) * std::pow(pt.eta, q);
        EXPECT_NEAR(sum, exact(p, q), 1e-14) << "degree " << degree << " p " << p << " q " << q;
      }
}

TEST(ShapeFunctions, PartitionOfUnityAndKroneckerAtNodes) {
  for (int order : {1, 2}) {
    const int n_nodes = order == 1 ? 3 : 6;
    Eigen::VectorXd n;
    Eigen::MatrixXd dn;
    shape_functions(order, 0.23, 0.41, n, dn);
    EXPECT_NEAR(n.sum(), 1.0, 1e-14);
    EXPECT_NEAR(dn.col(0).sum(), 0.0, 1e-14);
    EXPECT_NEAR(dn.col(1).sum(), 0.0, 1e-14);
    for (int k = 0; k < n_nodes; ++k) {
      const auto r = node_natural_coordinates(order, k);
      shape_functions(order, r[0], r[1], n, dn);
      for (int j = 0; j < n_nodes; ++j) EXPECT_NEAR(n(j), j == k ? 1.0 : 0.0, 1e-14);
    }
    // Derivatives against central differences.
    const double h = 1e-6;
    Eigen::VectorXd np, nm;
    Eigen::MatrixXd unused;
    shape_functions(order, 0.23, 0.41, n, dn);
    shape_functions(order, 0.23 + h, 0.41, np, unused);
    shape_functions(order, 0.23 - h, 0.41, nm, unused);
    EXPECT_LT(((np - nm) / (2 * h) - dn.col(0)).norm(), 1e-8);
    shape_functions(order, 0.23, 0.41 + h, np, unused);
    shape_functions(order, 0.23, 0.41 - h, nm, unused);
    EXPECT_LT(((np - nm) / (2 * h) - dn.col(1)).norm(), 1e-8);
  }
}

TEST(ElementStiffness, SymmetricWithExactlyThreeRigidBodyModes) {
  Elastic2D mat{30e9, 0.2, 2400, 0.5, PlaneModel::stress};
  Eigen::MatrixXd t3 = t6_coordinates().topRows(3);
  for (const Eigen::MatrixXd& xy : {t3, t6_coordinates()}) {
    const Eigen::MatrixXd k = element_stiffness(xy, mat.elasticity_matrix(), mat.thickness);
    EXPECT_LT((k - k.transpose()).norm(), 1e-9 * k.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
    const Eigen::VectorXd ev = eig.eigenvalues();
    const double top = ev.maxCoeff();
    int zeros = 0;
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      EXPECT_GT(ev(i), -1e-10 * top);
      if (std::abs(ev(i)) < 1e-10 * top) ++zeros;
    }
    EXPECT_EQ(zeros, 3) << "nodes " << xy.rows();
    // Rigid rotation about the origin gives no force.
    Eigen::VectorXd rot(2 * xy.rows());
    for (Eigen::Index i = 0; i < xy.rows(); ++i) rot.segment<2>(2 * i) << -xy(i, 1), xy(i, 0);
    EXPECT_LT((k * rot).norm(), 1e-9 * k.norm() * rot.norm());
  }
}

TEST(ElementMass, ConsistentAndLumpedKeepTheMassAndLumpedT6IsPositive) {
  const Eigen::MatrixXd xy = t6_coordinates();
  const double area = 0.5 * std::abs((xy(1, 0) - xy(0, 0)) * (xy(2, 1) - xy(0, 1)) -
                                     (xy(2, 0) - xy(0, 0)) * (xy(1, 1) - xy(0, 1)));
  const double rho = 2400, t = 0.3, m_expected = rho * area * t;
  for (int nodes : {3, 6})
    for (bool lumped : {false, true}) {
      const Eigen::MatrixXd m = element_mass(xy.topRows(nodes), rho, t, lumped);
      Eigen::VectorXd ux = Eigen::VectorXd::Zero(2 * nodes);
      for (int i = 0; i < nodes; ++i) ux(2 * i) = 1.0;
      EXPECT_NEAR(ux.dot(m * ux), m_expected, 1e-12 * m_expected);
      if (lumped) { EXPECT_GT(m.diagonal().minCoeff(), 0.0); }
    }
  // T3 consistent mass: rho t A / 12 [2 1 1; 1 2 1; 1 1 2] per direction.
  const Eigen::MatrixXd m3 = element_mass(xy.topRows(3), rho, t, false);
  EXPECT_NEAR(m3(0, 0), m_expected / 6.0, 1e-12 * m_expected);
  EXPECT_NEAR(m3(0, 2), m_expected / 12.0, 1e-12 * m_expected);
  EXPECT_NEAR(m3(0, 1), 0.0, 1e-15);
}

TEST(EdgeTraction, ConsistentNodalForcesSumToTheResultant) {
  Eigen::MatrixXd xy(3, 2);
  xy << 0, 0, 2, 0, 1, 0;
  const Eigen::VectorXd f = edge_traction_force(xy, Eigen::Vector2d(0, -1000), 0.5);
  EXPECT_NEAR(f(1) + f(3) + f(5), -1000 * 2 * 0.5, 1e-9);
  EXPECT_NEAR(f(5), 4.0 * f(1), 1e-9);  // 2/3 at the middle, 1/6 at the ends
}

TEST(Material, VonMisesPlaneStressAndStrainByHand) {
  Elastic2D mat{30e9, 0.2, 2400, 1.0, PlaneModel::stress};
  // Uniaxial: vm = |sxx|; pure shear: vm = sqrt(3) |sxy|.
  EXPECT_NEAR(mat.von_mises(-5e6, 0, 0), 5e6, 1e-6);
  EXPECT_NEAR(mat.von_mises(0, 0, 2e6), std::sqrt(3.0) * 2e6, 1e-6);
  // (sxx, syy, sxy) = (10, 4, 3) MPa: sqrt(100 - 40 + 16 + 27) = sqrt(103) MPa.
  EXPECT_NEAR(mat.von_mises(10e6, 4e6, 3e6), std::sqrt(103.0) * 1e6, 1e-3);
  mat.plane = PlaneModel::strain;
  // szz = 0.2 (10 + 4) = 2.8 MPa: sqrt(((6)^2 + (1.2)^2 + (7.2)^2)/2 + 27) MPa
  const double expected = std::sqrt((36.0 + 1.44 + 51.84) / 2.0 + 27.0) * 1e6;
  EXPECT_NEAR(mat.von_mises(10e6, 4e6, 3e6), expected, 1e-3);
  // Plane strain D: D11 = E (1 - nu) / ((1 + nu)(1 - 2 nu)).
  EXPECT_NEAR(mat.elasticity_matrix()(0, 0), 30e9 * 0.8 / (1.2 * 0.6), 1.0);
}

}  // namespace
}  // namespace iw
