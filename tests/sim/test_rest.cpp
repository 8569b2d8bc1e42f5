// The FE solve skipped at rest: a body that starts in equilibrium (static start) keeps its state
// exactly, unsolved, while its loads stay the same and no extra load (the rocks) comes in; the
// first extra load ends the rest, and the response from then on is the one of a run that solved
// every step (the same to round-off). summary.json reports the steps not solved. Both SS22
// implementations (blocked, reference) give the same response to round-off.
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"
#include "core/sim/fe_analysis.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

namespace iw {
namespace {

// The beam of beam_modes.toml in T3 under its own weight (constant), starting in equilibrium.
Scene beam_under_self_weight() {
  Scene scene = load_scene_file(std::string(IW_SOURCE_DIR) + "/samples/beam_modes.toml",
                                {"output.snapshots=[0.0]", "bodies[0].order=1",
                                 "analysis.transient.initial=\"static\""});
  scene.loads[0].type = LoadType::gravity;
  scene.loads[0].at.reset();
  scene.loads[0].acceleration = Eigen::Vector2d(0.0, -9.81);
  scene.loads[0].time = TimeFunctionSpec{};   // constant
  return scene;
}

// Runs `steps` steps; from step `hit` on (1-based) a downward nodal force on the top mid-span
// node comes in as the extra load; before it the extra load is zero, or carries `nudge` (a
// value too small to move anything, but not zero) when `nudge` is set.
struct Trace {
  std::vector<Eigen::VectorXd> u;
  long at_rest = 0;
};
Trace run(const Scene& scene, long steps, long hit, double nudge,
          Ss22::Path path = Ss22::Path::blocked) {
  FeAnalysis a(scene, mesh_scene_body(scene));
  a.set_ss22_path(path);
  FeRunResult r;
  a.begin_transient(r, nullptr);
  const FeMesh& mesh = a.model().mesh();
  int top = 0;   // the node nearest the top mid-span point (5, 1)
  for (int n = 0; n < mesh.n_nodes(); ++n)
    if ((mesh.nodes.row(n) - Eigen::RowVector2d(5.0, 1.0)).norm() <
        (mesh.nodes.row(top) - Eigen::RowVector2d(5.0, 1.0)).norm())
      top = n;
  Eigen::VectorXd extra = Eigen::VectorXd::Zero(a.model().n_dofs());
  Trace t;
  t.u.push_back(a.displacement());
  for (long k = 1; k <= steps; ++k) {
    extra.setZero();
    if (k >= hit) extra(2 * top + 1) = -1.0e5;
    else if (nudge != 0.0) extra(2 * top + 1) = nudge;
    a.step_transient(&extra, r, nullptr);
    t.u.push_back(a.displacement());
  }
  t.at_rest = r.steps_at_rest;
  return t;
}

TEST(fe_rest, AStaticStartUnderConstantLoadsIsNotSolvedAndStaysExactlyInEquilibrium) {
  const Scene scene = beam_under_self_weight();
  const Trace t = run(scene, 200, 1000, 0.0);
  EXPECT_EQ(t.at_rest, 200);
  ASSERT_GT(t.u.front().norm(), 0.0);   // the self-weight deflection
  for (const Eigen::VectorXd& u : t.u) EXPECT_EQ((u - t.u.front()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(fe_rest, TheFirstExtraLoadEndsTheRestAndTheResponseIsThatOfEverySolvedStep) {
  const Scene scene = beam_under_self_weight();
  const long steps = 400, hit = 101;
  const Trace skipped = run(scene, steps, hit, 0.0);
  // The reference solves every step: its extra load is 1e-300 N before the hit.
  const Trace solved = run(scene, steps, hit, -1.0e-300);
  EXPECT_EQ(skipped.at_rest, hit - 1);
  EXPECT_EQ(solved.at_rest, 0);
  double response = 0.0, diff = 0.0;
  for (long k = 0; k <= steps; ++k) {
    response = std::max(response, (solved.u[k] - solved.u.front()).cwiseAbs().maxCoeff());
    diff = std::max(diff, (skipped.u[k] - solved.u[k]).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(response, 1e-6);   // the hit moves the beam (m)
  EXPECT_LT(diff, 1e-9 * response) << "largest difference " << diff << " m, response " << response;
}

TEST(fe_rest, BothSs22PathsRestAlikeAndGiveTheSameResponseToRoundOff) {
  const Scene scene = beam_under_self_weight();
  const long steps = 400, hit = 101;
  const Trace blocked = run(scene, steps, hit, 0.0, Ss22::Path::blocked);
  const Trace reference = run(scene, steps, hit, 0.0, Ss22::Path::reference);
  EXPECT_EQ(blocked.at_rest, hit - 1);
  EXPECT_EQ(reference.at_rest, hit - 1);
  double response = 0.0, diff = 0.0;
  for (long k = 0; k <= steps; ++k) {
    response = std::max(response, (reference.u[k] - reference.u.front()).cwiseAbs().maxCoeff());
    diff = std::max(diff, (blocked.u[k] - reference.u[k]).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(response, 1e-6);   // m
  EXPECT_LT(diff, 1e-9 * response) << "largest difference " << diff << " m, response " << response;
  // The switch reaches the integrator: the two sum in different orders, so not the same bits.
  EXPECT_GT(diff, 0.0);
}

TEST(fe_rest, AChangingLoadIsNeverSkipped) {
  Scene scene = beam_under_self_weight();
  scene.loads[0].time.type = TimeFunctionType::ramp;   // 0 at t = 0, growing
  scene.loads[0].time.t0 = 0.0;
  scene.loads[0].time.duration = 1.0;
  scene.transient.static_start = false;   // at rest under no load at t = 0
  const Trace t = run(scene, 50, 1000, 0.0);
  EXPECT_EQ(t.at_rest, 0);
  EXPECT_GT((t.u.back() - t.u.front()).norm(), 0.0);
}

}  // namespace
}  // namespace iw
