// Modal analysis: the shift-invert Lanczos eigenpairs agree with a dense generalized solver,
// shapes are mass-normalized, and a free body shows three rigid-body modes at zero frequency.
#include "core/fem/fe_model.h"
#include "core/modal/modal.h"
#include "tests/fem/test_meshes.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace iw {
namespace {

TEST(Modal, AgreesWithDenseSolverOnASupportedPlate) {
  for (int order : {1, 2}) {
    FeModel model(test::structured_rectangle(4.0, 1.0, 8, 2, order),
                  Elastic2D{200e9, 0.3, 1000.0, 1.0, PlaneModel::stress}, MassModel::consistent);
    model.fix_nodes(model.node_set("left"), true, true);
    const SparseMatrix k = model.restrict_to_free(model.stiffness());
    const SparseMatrix m = model.restrict_to_free(model.mass());
    const ModalResult modes = lowest_modes(k, m, 5);
    const Eigen::MatrixXd k_dense(k), m_dense(m);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(k_dense, m_dense);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(modes.omega[i] * modes.omega[i], dense.eigenvalues()(i),
                  1e-8 * dense.eigenvalues()(i));
      const Eigen::VectorXd phi = modes.shapes.col(i);
      EXPECT_NEAR(phi.dot(m * phi), 1.0, 1e-10);
      EXPECT_LT((k * phi - modes.omega[i] * modes.omega[i] * (m * phi)).norm(),
                1e-6 * (k * phi).norm());
    }
  }
}

TEST(Modal, FreeBodyHasThreeRigidModes) {
  FeModel model(test::structured_rectangle(2.0, 1.0, 4, 2, 1),
                Elastic2D{30e9, 0.2, 2400.0, 1.0, PlaneModel::strain}, MassModel::lumped);
  const ModalResult modes = lowest_modes(model.stiffness(), model.mass(), 4);
  for (int i = 0; i < 3; ++i) EXPECT_LT(modes.omega[i], 1e-4 * modes.omega[3]);
  EXPECT_GT(modes.omega[3], 1.0);
}

}  // namespace
}  // namespace iw
