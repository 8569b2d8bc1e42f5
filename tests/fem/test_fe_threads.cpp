// FE assembly and stress recovery on threads give the same numbers, bit for bit, as on one
// thread: a fine distorted wall mesh (T3: 19,200 elements, more than one assembly chunk and
// above the size where the loops go parallel; T6: 4,800 elements), its stiffness and mass
// assembled and a displacement field's stresses recovered on 1 and on 2 threads. The nodal
// stresses are also checked against their definition: the plain mean of the stresses at the
// node of the elements sharing it (element_stress), to round-off.
#include "core/fem/elements.h"
#include "core/fem/fe_model.h"
#include "core/fem/stress.h"
#include "core/parallel.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

namespace iw {
namespace {

template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool same_bits(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  const auto nnz = static_cast<std::size_t>(a.nonZeros());
  const auto outer = static_cast<std::size_t>(a.outerSize()) + 1;
  return std::memcmp(a.valuePtr(), b.valuePtr(), nnz * sizeof(double)) == 0 &&
         std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), nnz * sizeof(int)) == 0 &&
         std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), outer * sizeof(int)) == 0;
}

struct Assembled {
  std::unique_ptr<FeModel> model;
  StressField stress;
};

// A bending-and-shear field with a wavy part, so that every element has its own stress.
Eigen::VectorXd field(const FeMesh& mesh) {
  Eigen::VectorXd u(2 * mesh.n_nodes());
  for (int i = 0; i < mesh.n_nodes(); ++i) {
    const double x = mesh.nodes(i, 0), y = mesh.nodes(i, 1);
    u(2 * i) = 1e-4 * (x * y + 0.3 * std::sin(7.0 * x) * std::cos(5.0 * y));
    u(2 * i + 1) = -1e-4 * (0.5 * x * x + 0.2 * std::cos(3.0 * x + 4.0 * y));
  }
  return u;
}

Assembled assemble(const FeMesh& mesh, int threads) {
  set_thread_count(threads);
  Assembled r;
  r.model = std::make_unique<FeModel>(mesh, Elastic2D{30e9, 0.2, 2400.0, 1.0, PlaneModel::strain},
                                      MassModel::consistent);
  r.stress = recover_stress(*r.model, field(mesh));
  return r;
}

class FeThreads : public ::testing::TestWithParam<int> {};

TEST_P(FeThreads, TwoThreadsGiveTheBitsOfOne) {
  // Built only with OpenMP (tests/fem/CMakeLists.txt); without it there is one thread.
  ASSERT_TRUE(parallel_available());
  const int order = GetParam();
  // 1 m x 2 m wall; T3: 80 x 120 cells (19,200 elements), T6: 40 x 60 (4,800).
  const int nx = order == 1 ? 80 : 40, ny = order == 1 ? 120 : 60;
  const FeMesh mesh = test::structured_rectangle(1.0, 2.0, nx, ny, order, 0.3);
  ASSERT_GT(mesh.n_elements(), 4096);   // above the serial threshold: the loops do split
  const int before = thread_count();
  const Assembled one = assemble(mesh, 1);
  const Assembled two = assemble(mesh, 2);
  ASSERT_EQ(thread_count(), 2);
  set_thread_count(before);

  EXPECT_TRUE(same_bits(one.model->stiffness(), two.model->stiffness()));
  EXPECT_TRUE(same_bits(one.model->mass(), two.model->mass()));
  EXPECT_TRUE(same_bits(one.stress.element, two.stress.element));
  EXPECT_TRUE(same_bits(one.stress.nodal, two.stress.nodal));
  EXPECT_TRUE(same_bits(one.stress.von_mises_nodal, two.stress.von_mises_nodal));

  // The nodal stress is the mean of the sharing elements' stresses at the node, and the field
  // is not trivial (the comparison above is not between two zero arrays).
  const Eigen::VectorXd u = field(mesh);
  const double scale = one.stress.nodal.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e5);   // [Pa]
  for (int node = 0; node < mesh.n_nodes(); node += 97) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (int e = 0; e < mesh.n_elements(); ++e)
      for (int k = 0; k < mesh.nodes_per_element(); ++k)
        if (mesh.elements(e, k) == node) {
          const auto r = node_natural_coordinates(order, k);
          sum += element_stress(*one.model, u, e, r[0], r[1]);
          ++count;
        }
    ASSERT_GT(count, 0);
    const Eigen::Vector3d mean = sum / count;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(two.stress.nodal(node, c), mean(c), 1e-12 * scale) << "node " << node;
  }
}

INSTANTIATE_TEST_SUITE_P(Orders, FeThreads, ::testing::Values(1, 2));

}  // namespace
}  // namespace iw
