// Verification of the assembled FE model: patch test (docs/validation.md, "Verification tests"), cantilever
// convergence against the 2D elasticity solution (case 2), equilibrium of reactions and loads,
// total mass, stress recovery.
#include "core/error.h"
#include "core/fem/elements.h"
#include "core/fem/fe_model.h"
#include "core/fem/stress.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace iw {
namespace {

Elastic2D concrete(PlaneModel plane = PlaneModel::stress) {
  return Elastic2D{30e9, 0.2, 2400.0, 0.5, plane};
}

class PatchTest : public ::testing::TestWithParam<std::tuple<int, PlaneModel>> {};

TEST_P(PatchTest, LinearDisplacementGivesExactConstantStress) {
  // Any mesh reproduces a linear field exactly: impose it on the boundary, solve, compare the
  // interior displacement and the stress everywhere to round-off.
  const auto [order, plane] = GetParam();
  FeModel model(test::structured_rectangle(2.0, 1.0, 5, 4, order, 0.35), concrete(plane),
                MassModel::consistent);
  auto exact = [](double x, double y) {
    return Eigen::Vector2d(1e-4 + 2e-4 * x - 1e-4 * y, -3e-4 + 0.5e-4 * x + 1.5e-4 * y);
  };
  std::set<int> boundary;
  for (const char* side : {"left", "right", "bottom", "top"})
    for (int n : model.node_set(side)) boundary.insert(n);
  const FeMesh& mesh = model.mesh();
  for (int n : boundary) {
    const Eigen::Vector2d u = exact(mesh.nodes(n, 0), mesh.nodes(n, 1));
    model.fix_dof(2 * n, u(0));
    model.fix_dof(2 * n + 1, u(1));
  }
  const Eigen::VectorXd u = model.solve_static(Eigen::VectorXd::Zero(model.n_dofs()));
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    const Eigen::Vector2d ue = exact(mesh.nodes(n, 0), mesh.nodes(n, 1));
    EXPECT_NEAR(u(2 * n), ue(0), 1e-15);
    EXPECT_NEAR(u(2 * n + 1), ue(1), 1e-15);
  }
  const Eigen::Vector3d strain(2e-4, 1.5e-4, -1e-4 + 0.5e-4);
  const Eigen::Vector3d stress = model.material().elasticity_matrix() * strain;
  const StressField field = recover_stress(model, u);
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(field.element(e, c), stress(c), 1e-9 * stress.norm());
  for (int n = 0; n < mesh.n_nodes(); ++n)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(field.nodal(n, c), stress(c), 1e-9 * stress.norm());
}

INSTANTIATE_TEST_SUITE_P(T3AndT6, PatchTest,
                         ::testing::Combine(::testing::Values(1, 2),
                                            ::testing::Values(PlaneModel::stress,
                                                              PlaneModel::strain)));

// Cantilever 0 <= x <= L, -D/2 <= y <= D/2, parabolic shear P at x = L, plane stress. The exact
// 2D solution (Timoshenko & Goodier, sec. 21; in the form of Augarde & Deeks 2008):
//   ux = -P y / (6 E I) [(6 L - 3 x) x + (2 + nu) (y^2 - D^2 / 4)]
//   uy =  P / (6 E I) [3 nu y^2 (L - x) + (4 + 5 nu) D^2 x / 4 + (3 L - x) x^2]
// Clamp model: this exact displacement is imposed on every node of x = 0, so the FE error is
// the discretization error alone.
struct Cantilever {
  double length = 8.0, depth = 1.0, load = 1e5;
  Elastic2D mat = Elastic2D{200e9, 0.3, 7800.0, 0.1, PlaneModel::stress};
  double inertia() const { return mat.thickness * std::pow(depth, 3) / 12.0; }
  Eigen::Vector2d exact(double x, double y) const {
    const double e = mat.youngs_modulus, nu = mat.poisson_ratio, i = inertia(), l = length,
                 d = depth, p = load;
    return {-p * y / (6 * e * i) * ((6 * l - 3 * x) * x + (2 + nu) * (y * y - d * d / 4)),
            p / (6 * e * i) * (3 * nu * y * y * (l - x) + (4 + 5 * nu) * d * d * x / 4 +
                               (3 * l - x) * x * x)};
  }
  double shear_stress(double y) const {
    return load / (2 * inertia()) * (depth * depth / 4 - y * y);
  }
  /// FE tip deflection at (L, 0) on an nx by ny mesh; ny even so (L, 0) is a node.
  double tip_deflection(int nx, int ny, int order) const {
    FeModel model(test::structured_rectangle(length, depth, nx, ny, order, 0.0, -depth / 2),
                  mat, MassModel::consistent);
    const FeMesh& mesh = model.mesh();
    for (int n : model.node_set("left")) {
      const Eigen::Vector2d u = exact(mesh.nodes(n, 0), mesh.nodes(n, 1));
      model.fix_dof(2 * n, u(0));
      model.fix_dof(2 * n + 1, u(1));
    }
    // Consistent nodal forces of the parabolic traction t_y = tau_xy(y) on x = L (3-point
    // Gauss along each edge: exact for the quadratic traction times linear/quadratic N).
    Eigen::VectorXd f = Eigen::VectorXd::Zero(model.n_dofs());
    const Eigen::MatrixXi& edges = mesh.edge_sets.at("right");
    const double gp[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
    const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    for (Eigen::Index k = 0; k < edges.rows(); ++k) {
      const double ya = mesh.nodes(edges(k, 0), 1), yb = mesh.nodes(edges(k, 1), 1);
      for (int q = 0; q < 3; ++q) {
        const double s = gp[q], y = 0.5 * (ya + yb) + 0.5 * (yb - ya) * s;
        const double w = gw[q] * 0.5 * std::abs(yb - ya) * shear_stress(y) * mat.thickness;
        if (order == 1) {
          f(2 * edges(k, 0) + 1) += w * 0.5 * (1 - s);
          f(2 * edges(k, 1) + 1) += w * 0.5 * (1 + s);
        } else {
          f(2 * edges(k, 0) + 1) += w * 0.5 * s * (s - 1);
          f(2 * edges(k, 1) + 1) += w * 0.5 * s * (s + 1);
          f(2 * edges(k, 2) + 1) += w * (1 - s * s);
        }
      }
    }
    const Eigen::VectorXd u = model.solve_static(f);
    const std::array<double, 2> tip = {length, 0.0};
    for (int n = 0; n < mesh.n_nodes(); ++n)
      if (std::abs(mesh.nodes(n, 0) - tip[0]) < 1e-12 && std::abs(mesh.nodes(n, 1)) < 1e-12)
        return u(2 * n + 1);
    ADD_FAILURE() << "no node at the tip";
    return 0.0;
  }
};

TEST(Cantilever, TipDeflectionConvergesAtTheExpectedRates) {
  // Pointwise displacement converges at twice the energy-norm rate: O(h^2) for T3, O(h^4) for
  // T6 (docs/validation.md case 2). Accept the observed order within 0.3 of the theory over
  // the last two refinements.
  const Cantilever beam;
  const double exact = beam.exact(beam.length, 0.0)(1);
  for (int order : {1, 2}) {
    std::vector<double> errors;
    for (int level = 0; level < 4; ++level) {
      const int ny = 2 << level, nx = 8 * ny;
      errors.push_back(std::abs(beam.tip_deflection(nx, ny, order) - exact) / exact);
    }
    const double rate = std::log2(errors[2] / errors[3]);
    const double expected = order == 1 ? 2.0 : 4.0;
    EXPECT_NEAR(rate, expected, 0.3) << "order " << order << " errors " << errors[0] << " "
                                     << errors[1] << " " << errors[2] << " " << errors[3];
    EXPECT_LT(errors[3], order == 1 ? 2e-2 : 1e-6);  // T3 is stiff in bending: ~1.3 % at 16 rows
  }
}

TEST(Cantilever, ExactSolutionSatisfiesTheBeamFormulaForItsClamp) {
  // Sanity of the reference itself: uy(L, 0) = P L^3 / (3 E I) + (4 + 5 nu) P D^2 L / (24 E I).
  const Cantilever b;
  const double e = b.mat.youngs_modulus, i = b.inertia();
  const double expected = b.load * std::pow(b.length, 3) / (3 * e * i) +
                          (4 + 5 * b.mat.poisson_ratio) * b.load * b.depth * b.depth * b.length /
                              (24 * e * i);
  EXPECT_NEAR(b.exact(b.length, 0)(1), expected, 1e-12 * expected);
}

TEST(FeModel, ReactionsBalanceTheLoadsAndTheMassIsRhoAt) {
  for (int order : {1, 2})
    for (MassModel mass : {MassModel::consistent, MassModel::lumped}) {
      FeModel model(test::structured_rectangle(3.0, 1.0, 6, 3, order, 0.2), concrete(), mass);
      const double expected_mass = 2400.0 * 3.0 * 1.0 * 0.5;
      EXPECT_NEAR(model.total_mass(), expected_mass, 1e-10 * expected_mass);
      model.fix_nodes(model.node_set("bottom"), true, true);
      const Eigen::VectorXd f = model.gravity({0.0, -9.81}) +
                                model.point_load_at({1.7, 0.6}, {2e4, -5e4}) +
                                model.edge_pressure("right", 1e5);
      // Gravity resultant = m g; pressure on the right face pushes in -x: 1e5 * 1 m * 0.5 m.
      double fx = 0, fy = 0;
      for (int n = 0; n < model.mesh().n_nodes(); ++n) {
        fx += f(2 * n);
        fy += f(2 * n + 1);
      }
      EXPECT_NEAR(fy, -expected_mass * 9.81 - 5e4, 1e-6);
      EXPECT_NEAR(fx, 2e4 - 1e5 * 0.5, 1e-6);
      const Eigen::VectorXd u = model.solve_static(f);
      const Eigen::VectorXd r = model.reactions(u, f);
      double rx = 0, ry = 0;
      for (int n = 0; n < model.mesh().n_nodes(); ++n) {
        rx += r(2 * n);
        ry += r(2 * n + 1);
      }
      EXPECT_NEAR(rx, -fx, 1e-6 * std::abs(fy));
      EXPECT_NEAR(ry, -fy, 1e-6 * std::abs(fy));
      const SectionResultants s = section_resultants(model.mesh(), model.node_set("bottom"), r);
      EXPECT_NEAR(s.normal, -fy, 1e-6 * std::abs(fy));
      EXPECT_NEAR(s.shear, -fx, 1e-6 * std::abs(fy));
    }
}

TEST(StressProbe, NodeProbeEqualsTheRecoveredNodalStressAndPointProbeTheElementStress) {
  for (int order : {1, 2}) {
    FeModel model(test::structured_rectangle(2.0, 1.0, 4, 3, order, 0.3), concrete(),
                  MassModel::consistent);
    Eigen::VectorXd u(model.n_dofs());
    for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = 1e-5 * std::sin(0.37 * i + 0.1 * i * i);
    const StressField field = recover_stress(model, u);
    for (int n : {0, 7, model.mesh().n_nodes() / 2}) {
      const Eigen::Vector3d s = StressProbe::at_node(model, n).evaluate(model, u);
      EXPECT_LT((s - field.nodal.row(n).transpose()).norm(), 1e-9 * field.nodal.norm()) << n;
    }
    const Eigen::Vector2d p(0.77, 0.41);
    std::array<double, 2> r{};
    const int e = model.locate(p, &r);
    ASSERT_GE(e, 0);
    const Eigen::Vector3d s = StressProbe::at_point(model, p).evaluate(model, u);
    EXPECT_LT((s - element_stress(model, u, e, r[0], r[1])).norm(), 1e-9 * s.norm());
  }
}

TEST(FeModel, MechanismIsReportedNotSolved) {
  FeModel model(test::structured_rectangle(1.0, 1.0, 2, 2, 1), concrete(), MassModel::consistent);
  model.fix_nodes(model.node_set("bottom"), false, true);  // free to slide in x
  EXPECT_THROW(model.solve_static(model.gravity({0.0, -9.81})), SolverError);
}

TEST(FeModel, PointOutsideTheBodyIsAnInputError) {
  FeModel model(test::structured_rectangle(1.0, 1.0, 2, 2, 2), concrete(), MassModel::consistent);
  EXPECT_THROW(model.point_load_at({1.5, 0.5}, {0, 1}), InputError);
  EXPECT_THROW(model.node_set("nope"), InputError);
}

}  // namespace
}  // namespace iw
