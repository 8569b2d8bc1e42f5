// Contact between two FE bodies through their pinballs (Teixeira et al., section 4: pinball-pinball
// contact between bodies). Each connected part of the mesh is a body. A block pushed into a free
// block keeps the total momentum through the contact and the coupled energy ledger; a block set
// on a supported block sends the weight of both to the supports once at rest; the two bodies
// never pass into each other.
#include "core/coupling/pinballs.h"
#include "core/fem/fe_model.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace iw {
namespace {

// `second` appended to `first`, its sets renamed "second.NAME".
FeMesh two_parts(const FeMesh& first, const FeMesh& second) {
  FeMesh m = first;
  const int offset = first.n_nodes();
  m.nodes.conservativeResize(first.n_nodes() + second.n_nodes(), 2);
  m.nodes.bottomRows(second.n_nodes()) = second.nodes;
  m.elements.conservativeResize(first.n_elements() + second.n_elements(), first.elements.cols());
  m.elements.bottomRows(second.n_elements()) = second.elements.array() + offset;
  for (const auto& [name, nodes] : second.node_sets) {
    std::vector<int>& out = m.node_sets["second." + name];
    for (int n : nodes) out.push_back(n + offset);
  }
  for (const auto& [name, edges] : second.edge_sets)
    m.edge_sets["second." + name] = edges.array() + offset;
  return m;
}

// Total momentum sum_ij M_ij v_j per direction [kg m/s].
Eigen::Vector2d momentum(const FeModel& model, const Eigen::VectorXd& v) {
  const Eigen::VectorXd p = model.mass() * v;
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < p.size(); ++i) out(i % 2) += p(i);
  return out;
}

std::string scene_text(const std::string& extra) {
  // The FE body is given as a rectangle for the loader; the test hands the analysis its own
  // two-part mesh. One disc far from the blocks (a coupled scene has discs), at rest without
  // gravity on the discs.
  return R"(
title = "two FE bodies"
[[materials]]
name = "concrete"
E = 1e9
nu = 0.2
rho = 2400
[[bodies]]
name = "blocks"
material = "concrete"
[bodies.geometry]
type = "rectangle"
width = 0.4
height = 0.2
structured = true
element_size = 0.05
[dem]
stiffness = 1e7
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.5
[[dem.discs]]
position = [5.0, 5.0]
radius = 0.05
[coupling]
e_n = 0.5
e_t = 0.9
mu = 0.5
)" + extra;
}

TEST(mesh_parts, NumbersTheConnectedPartsByTheirFirstElement) {
  const FeMesh a = test::structured_rectangle(0.4, 0.2, 4, 2, 2);
  FeMesh b = test::structured_rectangle(0.4, 0.2, 2, 2, 2);
  b.nodes.col(0).array() += 1.0;
  const FeMesh m = two_parts(a, b);
  const std::vector<int> part = mesh_parts(m);
  ASSERT_EQ(part.size(), static_cast<std::size_t>(m.n_elements()));
  for (int e = 0; e < m.n_elements(); ++e) EXPECT_EQ(part[static_cast<std::size_t>(e)], e < a.n_elements() ? 0 : 1);
  const PinballLayout layout(m, 2);
  EXPECT_EQ(layout.n_bodies(), 2);
  for (std::size_t k = 0; k < layout.size(); ++k)
    EXPECT_EQ(layout.body(k), layout.element(k) < a.n_elements() ? 0 : 1);
  EXPECT_EQ(PinballLayout(a, 1).n_bodies(), 1);
}

// Block A on [0, 0.4] x [0, 0.2], block B 1 cm to its right; no supports, no gravity. A pressure
// pulse of 192 kPa for 5 ms on A's left edge gives A 192 N s (A: 192 kg, 1 m/s); A then strikes
// B through their pinballs (e_n = 0.5).
struct Push {
  CoupledRunResult r;
  Eigen::Vector2d momentum;
  double va = 0.0, vb = 0.0;   ///< mean x velocity of A's and B's nodes at the end [m/s]
  double min_gap = 1e9;        ///< B's left edge less A's right edge at the end [m]
};

Push push(double dt) {
  const Scene scene = load_scene_text(scene_text(R"(
[[loads]]
type = "edge_pressure"
set = "left"
pressure = 192e3
time = { type = "pulse", t0 = 0.0, duration = 5e-3 }
[analysis.transient]
duration = 0.04
dt = )" + std::to_string(dt) + "\n"),
                                      "push.toml");
  const FeMesh a = test::structured_rectangle(0.4, 0.2, 8, 4, 1);
  FeMesh b = a;
  b.nodes.col(0).array() += 0.41;
  CoupledAnalysis analysis(scene, two_parts(a, b), scene.dem.discs);
  EXPECT_EQ(analysis.pinballs().n_bodies(), 2);
  Push out;
  out.r = analysis.run(nullptr);
  const Eigen::VectorXd v = analysis.fe().velocity();
  out.momentum = momentum(analysis.fe().model(), v);
  for (int i = 0; i < a.n_nodes(); ++i) {
    out.va += v(2 * i) / a.n_nodes();
    out.vb += v(2 * (i + a.n_nodes())) / a.n_nodes();
  }
  const Eigen::VectorXd u = analysis.fe().displacement();
  double a_right = -1e9, b_left = 1e9;
  for (int i : a.node_sets.at("right")) a_right = std::max(a_right, a.nodes(i, 0) + u(2 * i));
  for (int i : a.node_sets.at("left"))
    b_left = std::min(b_left, b.nodes(i, 0) + u(2 * (i + a.n_nodes())));
  out.min_gap = b_left - a_right;
  return out;
}

TEST(body_contact, ABlockPushedIntoAFreeBlockKeepsMomentumAndTheLedger) {
  // References: the contact forces on the two pinballs are equal and opposite and the transfer
  // keeps force, so the total momentum stays at the pulse's impulse to round-off. The coupled
  // ledger: the staggered step applies the force found at the step's end over the whole step,
  // which books the contact springs to first order in DT: measured 3.5 % at DT = 5e-5 s
  // (DT omega = 0.22 for two 1 kg nodes on k_n = 1e7 N/m) and 1.8 % at DT / 2.
  const Push p = push(5e-5);
  EXPECT_NE(std::find(p.r.effects.begin(), p.r.effects.end(), "fe_body_contacts"), p.r.effects.end());
  const double impulse = 192e3 * 0.2 * 1.0 * 5e-3;
  EXPECT_NEAR(p.momentum.x() / impulse, 1.0, 1e-9) << "p = " << p.momentum.transpose();
  EXPECT_NEAR(p.momentum.y() / impulse, 0.0, 1e-9);
  // B took momentum from A (a perfectly plastic impact leaves both at 0.5 m/s, e_n = 0.5 splits
  // them to 0.25 and 0.75 m/s).
  EXPECT_GT(p.vb, 0.5) << "B did not move: no contact between the bodies";
  EXPECT_LT(p.va, 0.5);
  // The contact dissipated: the work of the pinball forces on the bodies is negative.
  EXPECT_LT(p.r.transferred, 0.0);
  // No tunnelling: the bodies overlap by less than half a pinball radius (0.025 m).
  EXPECT_GT(p.min_gap, -0.0125) << "A passed into B";
  EXPECT_LT(p.r.max_relative_energy_error, 0.05);
  const Push half = push(2.5e-5);
  EXPECT_NEAR(half.momentum.x() / impulse, 1.0, 1e-9);
  const double ratio = half.r.max_relative_energy_error / p.r.max_relative_energy_error;
  EXPECT_GT(ratio, 0.35) << "errors " << p.r.max_relative_energy_error << ", "
                         << half.r.max_relative_energy_error;
  EXPECT_LT(ratio, 0.65) << "not first order in DT: errors " << p.r.max_relative_energy_error
                         << ", " << half.r.max_relative_energy_error;
}

TEST(body_contact, ABlockAtRestOnASupportedBlockSendsBothWeightsToTheSupports) {
  // B (lower, base fixed) on [0, 0.4] x [0, 0.2], A (upper, free, 0.2 x 0.1) 1 mm above its
  // top, both under gravity, Rayleigh damped. Reference: at rest the base carries the weight of
  // both, (m_A + m_B) g, within 1e-6.
  const Scene scene = load_scene_text(scene_text(R"(
[[supports]]
set = "bottom"
fix = ["x", "y"]
[[loads]]
type = "gravity"
[damping]
type = "rayleigh"
targets = [[50.0, 0.9], [2000.0, 0.9]]
[output]
[[output.sections]]
name = "base"
set = "bottom"
[analysis.transient]
duration = 1.5
dt = 1e-4
)"),
                                      "stack.toml");
  const FeMesh lower = test::structured_rectangle(0.4, 0.2, 8, 4, 1);
  FeMesh upper = test::structured_rectangle(0.2, 0.1, 4, 2, 1, 0.0, 0.201);
  upper.nodes.col(0).array() += 0.1;
  CoupledAnalysis analysis(scene, two_parts(lower, upper), scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  const double weight = 2400.0 * (0.4 * 0.2 + 0.2 * 0.1) * 9.81;
  ASSERT_EQ(r.fe.sections.size(), 1u);
  EXPECT_NEAR(r.fe.sections[0].normal.back() / weight, 1.0, 1e-6)
      << "N = " << r.fe.sections[0].normal.back() << " N, (m_A + m_B) g = " << weight << " N";
  EXPECT_NEAR(r.fe.sections[0].shear.back() / weight, 0.0, 1e-6);
  // A rests on B: its bottom sits at B's top less the static pinball overlap (well under a
  // millimetre here), and it did not fall through.
  const Eigen::VectorXd u = analysis.fe().displacement();
  const int off = lower.n_nodes();
  for (int i : upper.node_sets.at("bottom")) {
    const double y = upper.nodes(i, 1) + u(2 * (i + off) + 1);
    const int top = lower.node_sets.at("top").front();
    const double y_top = lower.nodes(top, 1) + u(2 * top + 1);
    EXPECT_NEAR(y, y_top, 1e-3);
  }
}

}  // namespace
}  // namespace iw
