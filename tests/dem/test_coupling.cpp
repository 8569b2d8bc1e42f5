// FE-DEM coupling through pinballs (Teixeira et al., section 4): placement, kinematics of a rigid motion,
// force transfer that keeps force, moment and virtual work, a disc at rest on an FE block
// sending exactly its weight to the supports, and the coupled energy ledger of an impact.
#include "core/coupling/pinballs.h"
#include "core/error.h"
#include "core/fem/fe_model.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

namespace iw {
namespace {

// Distance from p to the line through a and b.
double line_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d q = p - a;
  return std::abs(d.x() * q.y() - d.y() * q.x());
}

class pinballs_order : public ::testing::TestWithParam<int> {};

TEST_P(pinballs_order, SitOnEveryBoundaryEdgeInsideTheBodyTouchingTheEdgeLine) {
  const FeMesh mesh = test::structured_rectangle(1.0, 0.5, 4, 2, GetParam(), 0.2);
  const int per_edge = 3;
  const PinballLayout layout(mesh, per_edge);
  const Eigen::MatrixXi edges = boundary_edges(mesh);
  ASSERT_EQ(layout.size(), static_cast<std::size_t>(edges.rows() * per_edge));
  Elastic2D mat;
  mat.youngs_modulus = 1e9;
  mat.poisson_ratio = 0.2;
  mat.density = 2400.0;
  const FeModel model(mesh, mat, MassModel::consistent);
  for (std::size_t k = 0; k < layout.size(); ++k) {
    const Eigen::Index e = static_cast<Eigen::Index>(k) / per_edge;
    const Eigen::Vector2d a = mesh.nodes.row(edges(e, 0)).transpose();
    const Eigen::Vector2d b = mesh.nodes.row(edges(e, 1)).transpose();
    const Eigen::Vector2d c = layout.reference_centre(k);
    EXPECT_NEAR(line_distance(c, a, b), layout.radius(k), 1e-12);
    EXPECT_NEAR(layout.radius(k), (b - a).norm() / (2.0 * per_edge), 1e-12);
    EXPECT_GE(model.locate(c), 0) << "pinball " << k << " outside the body";
  }
}

TEST_P(pinballs_order, FollowARigidMotionExactly) {
  const FeMesh mesh = test::structured_rectangle(1.0, 0.5, 4, 2, GetParam(), 0.2);
  const PinballLayout layout(mesh, 2);
  // Velocity field of a rigid motion: V + w x (x - c); displacement: a small translation.
  const Eigen::Vector2d vel(0.3, -0.7), centre(0.4, 0.1), shift(1e-3, -2e-3);
  const double w = 1.7;
  Eigen::VectorXd u(2 * mesh.n_nodes()), v(2 * mesh.n_nodes());
  for (int i = 0; i < mesh.n_nodes(); ++i) {
    const Eigen::Vector2d r = mesh.nodes.row(i).transpose() - centre;
    v(2 * i) = vel.x() - w * r.y();
    v(2 * i + 1) = vel.y() + w * r.x();
    u(2 * i) = shift.x();
    u(2 * i + 1) = shift.y();
  }
  Pinballs p = layout.initial();
  layout.kinematics(u, v, p);
  for (std::size_t k = 0; k < layout.size(); ++k) {
    const Eigen::Vector2d c = layout.reference_centre(k);
    const Eigen::Vector2d r = c - centre;
    EXPECT_NEAR(p.x[k], c.x() + shift.x(), 1e-12);
    EXPECT_NEAR(p.y[k], c.y() + shift.y(), 1e-12);
    EXPECT_NEAR(p.vx[k], vel.x() - w * r.y(), 1e-12);
    EXPECT_NEAR(p.vy[k], vel.y() + w * r.x(), 1e-12);
    EXPECT_NEAR(p.omega[k], w, 1e-11);
  }
}

TEST_P(pinballs_order, ForceTransferKeepsForceMomentAndTheWorkTheDemBooks) {
  const FeMesh mesh = test::structured_rectangle(1.0, 0.5, 4, 2, GetParam(), 0.2);
  const PinballLayout layout(mesh, 2);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(2 * mesh.n_nodes());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (std::size_t k = 0; k < layout.size(); ++k) {
    // Contact point on the pinball's surface, in a random direction; a random force, and a
    // random rolling torque on top of the force's own moment about the centre.
    const double angle = std::numbers::pi * uni(rng);
    const Eigen::Vector2d centre = layout.reference_centre(k);
    const Eigen::Vector2d arm = layout.radius(k) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const Eigen::Vector2d point = centre + arm;
    const Eigen::Vector2d force(1e3 * uni(rng), 1e3 * uni(rng));
    const double rolling = 50.0 * uni(rng);
    const double moment = arm.x() * force.y() - arm.y() * force.x() + rolling;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * mesh.n_nodes());
    layout.scatter_force(k, force, moment, f);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double about_origin = 0.0;
    for (int i = 0; i < mesh.n_nodes(); ++i) {
      sum += Eigen::Vector2d(f(2 * i), f(2 * i + 1));
      about_origin += mesh.nodes(i, 0) * f(2 * i + 1) - mesh.nodes(i, 1) * f(2 * i);
    }
    EXPECT_NEAR((sum - force).norm(), 0.0, 1e-9 * force.norm());
    EXPECT_NEAR(about_origin, point.x() * force.y() - point.y() * force.x() + rolling,
                1e-9 * force.norm());
    // In any nodal velocity field (not only a linear one) the nodal forces do the work the DEM
    // books on the pinball it moves by kinematics(): force . v_centre + moment omega. This is
    // what keeps the coupled ledger closed.
    Eigen::VectorXd v(2 * mesh.n_nodes());
    for (Eigen::Index q = 0; q < v.size(); ++q) v(q) = uni(rng);
    Pinballs p = layout.initial();
    layout.kinematics(u, v, p);
    const double dem_power = force.x() * p.vx[k] + force.y() * p.vy[k] + moment * p.omega[k];
    EXPECT_NEAR(f.dot(v), dem_power, 1e-9 * (force.norm() + std::abs(moment)));
  }
}

INSTANTIATE_TEST_SUITE_P(t3_t6, pinballs_order, ::testing::Values(1, 2));

// A block 1 m x 0.5 m fixed at its base, a rock disc dropped onto its top from 1 mm.
std::string block_scene(const std::string& extra) {
  return R"(
title = "disc on an FE block"
[[materials]]
name = "soft_concrete"
E = 1e9
nu = 0.2
rho = 2400
[[bodies]]
name = "block"
material = "soft_concrete"
[bodies.geometry]
type = "rectangle"
width = 1.0
height = 0.5
structured = true
element_size = 0.125
[[supports]]
set = "bottom"
fix = ["x", "y"]
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = 1e7
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.2
e_t = 0.5
mu = 0.5
[[dem.discs]]
position = [0.5, 0.601]
radius = 0.1
[coupling]
e_n = 0.2
e_t = 0.5
mu = 0.5
[output]
[[output.sections]]
name = "base"
set = "bottom"
)" + extra;
}

TEST(coupled_analysis, DiscAtRestOnABlockSendsExactlyItsWeightToTheSupports) {
  const Scene scene = load_scene_text(block_scene(R"(
[damping]
type = "rayleigh"
targets = [[50.0, 0.9], [2000.0, 0.9]]
[analysis.transient]
duration = 1.5
dt = 2e-4
)"), "block.toml");
  CoupledAnalysis analysis(scene, test::structured_rectangle(1.0, 0.5, 8, 4, 1),
                           scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  const double weight = 2600.0 * std::numbers::pi * 0.01 * 1.0 * 9.81;
  ASSERT_EQ(r.fe.sections.size(), 1u);
  const double n_end = r.fe.sections[0].normal.back();
  EXPECT_NEAR(n_end / weight, 1.0, 1e-6) << "N = " << n_end << " N, m g = " << weight << " N";
  EXPECT_NEAR(r.fe.sections[0].shear.back() / weight, 0.0, 1e-6);
  EXPECT_LT(r.dem.final_energy.kinetic, 1e-9 * weight * 0.1);
  EXPECT_EQ(r.retained, 1);
  EXPECT_EQ(r.passed, 0);
}

TEST(coupled_analysis, ImpactOnABlockKeepsTheCoupledEnergyLedger) {
  // Undamped block, rock (e_n = 0.5) dropped from 0.3 m, lockstep (n = 1). Measured: coupled
  // ledger within 3.7 %, the DEM's own within 3.2 % (both peak during the contact, when the
  // dashpot force jumps; first order in dt), and the work the rock did on the pinballs, 2.1 J,
  // against 2.6 J the block received: a mismatch of 0.2 % of the drop energy.
  std::string text = block_scene(R"(
[analysis.transient]
duration = 0.3
dt = 1e-4
)");
  text.replace(text.find("[0.5, 0.601]"), 12, "[0.5, 0.900]");
  for (std::size_t at = text.find("e_n = 0.2"); at != std::string::npos; at = text.find("e_n = 0.2"))
    text.replace(at, 9, "e_n = 0.5");
  const Scene scene = load_scene_text(text, "block_impact.toml");
  CoupledAnalysis analysis(scene, test::structured_rectangle(1.0, 0.5, 8, 4, 1),
                           scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  EXPECT_EQ(r.substeps, 1);
  const double drop_energy = 2600.0 * std::numbers::pi * 0.01 * 9.81 * 0.3;
  EXPECT_GT(r.transferred, 1e-3 * drop_energy) << "the rock never loaded the block";
  EXPECT_GT(r.received, 1e-3 * drop_energy);
  EXPECT_LT(std::abs(r.received - r.transferred), 0.005 * drop_energy)
      << "transferred " << r.transferred << " J, received " << r.received << " J";
  EXPECT_LT(r.max_relative_energy_error, 0.05);
  EXPECT_LT(r.dem.max_relative_energy_error, 0.05);
  // It bounced: the rock rose again after the impact.
  EXPECT_GT(r.dem.final_energy.damping_normal, 0.1 * drop_energy);
}

TEST(coupled_analysis, PhaseTimesAccountForTheSteppingLoop) {
  // The wall time by phase (CoupledPhases): every FE step timed, each part non-negative, the
  // DEM's detection, forces and integration, the FE solve and the coupling all seen, and their
  // sum within the run's wall time (which adds the set-up: static start, modal, packing).
  const Scene scene = load_scene_text(block_scene(R"(
[analysis.transient]
duration = 0.05
dt = 1e-4
)"), "block_phases.toml");
  CoupledAnalysis analysis(scene, test::structured_rectangle(1.0, 0.5, 8, 4, 1),
                           scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  const CoupledPhases& p = r.phases;
  EXPECT_EQ(p.steps, 500);
  for (double t : {p.detection, p.contact_forces, p.dem_integration, p.fe_solve, p.coupling,
                   p.output})
    EXPECT_GE(t, 0.0);
  EXPECT_GT(p.detection, 0.0);
  EXPECT_GT(p.contact_forces, 0.0);
  EXPECT_GT(p.dem_integration, 0.0);
  EXPECT_GT(p.fe_solve, 0.0);
  EXPECT_GT(p.coupling, 0.0);
  EXPECT_LE(p.total(), r.wall_time_s);
}

// A frictionless disc sliding at 1 m/s along the top of the block, 1 mm above it at the start:
// the pinballs' spheres, a row of bumps, take speed from it (the known drawback of the paper's
// pinballs); the polyline through the pinballs' face points (the default surface) and the edge
// mode, both the flat top itself, take none beyond round-off and the block's tilt.
double sliding_speed_after(const std::string& coupling) {
  std::string text = block_scene(R"(
[analysis.transient]
duration = 0.5
dt = 2e-4
)");
  text.replace(text.find("[0.5, 0.601]"), 12, "[0.2, 0.601]\nvelocity = [1.0, 0.0]");
  text.replace(text.find("[coupling]"), 10, "[coupling]\n" + coupling);
  for (std::size_t at = text.find("mu = 0.5"); at != std::string::npos; at = text.find("mu = 0.5"))
    text.replace(at, 8, "mu = 0.0");
  const Scene scene = load_scene_text(text, "sliding.toml");
  CoupledAnalysis analysis(scene, test::structured_rectangle(1.0, 0.5, 8, 4, 1),
                           scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  EXPECT_LT(r.max_relative_energy_error, 0.05) << coupling;
  return analysis.dem().system().discs().vx[0];
}

TEST(coupled_analysis, PinballSpheresResistSlidingAndFlatSurfacesDoNot) {
  const double v_spheres = sliding_speed_after(
      "mode = \"pinballs\"\npinballs_per_edge = 2\npinball_surface = \"spheres\"");
  const double v_polyline = sliding_speed_after("mode = \"pinballs\"\npinballs_per_edge = 2");
  const double v_edges = sliding_speed_after("mode = \"edges\"");
  std::printf("frictionless slide over 0.5 s from 1 m/s: pinball spheres %.6f m/s, pinball "
              "polyline %.6f m/s, edges %.6f m/s\n",
              v_spheres, v_polyline, v_edges);
  EXPECT_NEAR(v_edges, 1.0, 1e-3);
  EXPECT_NEAR(v_polyline, 1.0, 1e-3);
  EXPECT_LT(v_spheres, 1.0 - 1e-2) << "the pinballs' bumps should cost speed";
}

// The edge mode puts a resting disc's whole force on one node, so it needs a shorter FE step
// than the pinballs (which spread it over an element): measured here, DT = 2e-4 and 1e-4 s
// chatter (DT sqrt(k_n / m_node) = 0.25 and 0.13), 5e-5 s settles.
TEST(coupled_analysis, EdgeModeDiscAtRestSendsItsWeightToTheSupports) {
  std::string text = block_scene(R"(
[damping]
type = "rayleigh"
targets = [[50.0, 0.9], [2000.0, 0.9]]
[analysis.transient]
duration = 1.5
dt = 5e-5
)");
  text.replace(text.find("[coupling]"), 10, "[coupling]\nmode = \"edges\"");
  const Scene scene = load_scene_text(text, "block_edges.toml");
  CoupledAnalysis analysis(scene, test::structured_rectangle(1.0, 0.5, 8, 4, 1),
                           scene.dem.discs);
  const CoupledRunResult r = analysis.run(nullptr);
  const double weight = 2600.0 * std::numbers::pi * 0.01 * 1.0 * 9.81;
  EXPECT_NEAR(r.fe.sections[0].normal.back() / weight, 1.0, 1e-6);
  EXPECT_NEAR(r.fe.sections[0].shear.back() / weight, 0.0, 1e-6);
  EXPECT_EQ(r.mode, "edges");
  EXPECT_EQ(r.pinballs, 0);
}

TEST(coupled_analysis, ADemStepAboveTheCriticalOneIsRefused) {
  const Scene scene = load_scene_text(block_scene(R"(
[analysis.transient]
duration = 0.1
dt = 1e-2
)"), "block.toml");
  Scene s = scene;
  s.coupling.substeps = 1;
  try {
    CoupledAnalysis analysis(s, test::structured_rectangle(1.0, 0.5, 8, 4, 1), s.dem.discs);
    FAIL() << "a substep of 1e-2 s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coupling.substeps >="), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace iw
