// StressRecovery (core/fem/stress.h), which recover_stress() is built on: one object reused for
// a second field into the same output (sizes kept, values replaced) gives the bits of a fresh
// recovery, on T3 and T6 and distorted meshes. (The recovered values themselves are checked
// against element_stress() by test_fe_model's probe test.)
#include "core/fem/fe_model.h"
#include "core/fem/stress.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace iw {
namespace {

template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

Eigen::VectorXd field(const FeMesh& mesh, double phase) {
  Eigen::VectorXd u(2 * mesh.n_nodes());
  for (int i = 0; i < mesh.n_nodes(); ++i) {
    const double x = mesh.nodes(i, 0), y = mesh.nodes(i, 1);
    u(2 * i) = 1e-4 * (x * y + 0.3 * std::sin(7.0 * x + phase) * std::cos(5.0 * y));
    u(2 * i + 1) = -1e-4 * (0.5 * x * x + 0.2 * std::cos(3.0 * x + 4.0 * y - phase));
  }
  return u;
}

class stress_recovery : public ::testing::TestWithParam<int> {};

TEST_P(stress_recovery, GivesTheBitsOfRecoverStress) {
  const int order = GetParam();
  const FeMesh mesh = test::structured_rectangle(1.0, 2.0, 12, 20, order, 0.2);
  const FeModel model(mesh, Elastic2D{30e9, 0.2, 2400.0, 1.0, PlaneModel::strain},
                      MassModel::consistent);
  StressRecovery recovery(model);
  StressField out;
  for (double phase : {0.0, 1.3}) {
    const Eigen::VectorXd u = field(mesh, phase);
    const StressField ref = recover_stress(model, u);
    recovery.recover(u, out);
    ASSERT_GT(ref.von_mises_nodal.maxCoeff(), 1e3) << "the test field has no stress";
    EXPECT_TRUE(same_bits(out.element, ref.element)) << "order " << order << ", phase " << phase;
    EXPECT_TRUE(same_bits(out.nodal, ref.nodal)) << "order " << order << ", phase " << phase;
    EXPECT_TRUE(same_bits(out.von_mises_nodal, ref.von_mises_nodal))
        << "order " << order << ", phase " << phase;
  }
}

INSTANTIATE_TEST_SUITE_P(t3_t6, stress_recovery, ::testing::Values(1, 2));

}  // namespace
}  // namespace iw
