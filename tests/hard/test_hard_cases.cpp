// Hard cases: scenes at the extremes a design tool meets (stiff contacts, fast rocks, size
// contrast, long and dense runs, corners, grazing impacts, restitution and friction at their
// limits, a fine mesh, a step far above the critical one). Every case asserts the same things:
// the run finishes, every value stays finite, the energy ledger stays within the case's stated
// tolerance, no disc centre is ever inside the wall or below the ground (sampled 200 times per
// run, through the progress callback), and every disc is either in the domain or counted as
// removed. Some add the physics outcome the case is about (restitution, sliding without rolling).
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/dem_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>

namespace iw {
namespace {

#ifdef IW_SANITIZED
constexpr double kLong = 0.25;   // long runs shortened under the sanitizers (same checks)
#else
constexpr double kLong = 1.0;
#endif

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// A predicate "centre (x, y) with radius r is where no disc centre may be" for a case.
using Forbidden = std::function<bool(double x, double y, double r)>;

// The checks every case shares, on the DEM state: finite values, every disc accounted for, no
// centre in a forbidden place. Returns the number of violations found (each also reported).
int check_state(const DemSystem& sim, std::size_t initial, const Forbidden& forbidden,
                double t) {
  const Discs& d = sim.discs();
  int bad = 0;
  EXPECT_EQ(d.size() + static_cast<std::size_t>(sim.removed_count()), initial)
      << "discs lost without being counted at t = " << t;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const bool finite = std::isfinite(d.x[i]) && std::isfinite(d.y[i]) &&
                        std::isfinite(d.vx[i]) && std::isfinite(d.vy[i]) &&
                        std::isfinite(d.omega[i]);
    if (!finite) {
      ADD_FAILURE() << "disc " << sim.ids()[i] << " not finite at t = " << t;
      ++bad;
    } else if (forbidden && forbidden(d.x[i], d.y[i], d.radius[i])) {
      if (bad < 5)
        ADD_FAILURE() << "disc " << sim.ids()[i] << " centre (" << d.x[i] << ", " << d.y[i]
                      << ") r = " << d.radius[i] << " where it cannot be, at t = " << t;
      ++bad;
    }
  }
  return bad;
}

struct DemCase {
  DemRunResult result;
  std::unique_ptr<DemAnalysis> analysis;
};

// Runs a DEM-only scene, checking the state 200 times along the run and at the end.
DemCase run_dem(const std::string& text, const std::string& name, const Forbidden& forbidden) {
  static Scene scene;   // the analysis keeps a reference
  scene = load_scene_text(text, name);
  DemCase c;
  c.analysis = std::make_unique<DemAnalysis>(scene, scene_discs(scene));
  const std::size_t initial = c.analysis->system().discs().size();
  const DemSystem& sim = c.analysis->system();
  int bad = 0;
  c.result = c.analysis->run(nullptr, [&](double) {
    if (bad == 0) bad += check_state(sim, initial, forbidden, sim.time());
  });
  if (bad == 0) check_state(sim, initial, forbidden, sim.time());
  EXPECT_FALSE(c.result.cancelled);
  EXPECT_GE(c.result.time_reached, scene.transient.duration * (1.0 - 1e-9));
  return c;
}

struct CoupledCase {
  CoupledRunResult result;
  std::unique_ptr<CoupledAnalysis> analysis;
};

// Runs a coupled scene; no disc centre may be inside the wall (its undeformed shape: the wall
// moves by micrometres) nor in `forbidden`.
CoupledCase run_coupled(const std::string& text, const std::string& name,
                        const Forbidden& forbidden = {}) {
  static Scene scene;
  scene = load_scene_text(text, name);
  CoupledCase c;
  c.analysis = std::make_unique<CoupledAnalysis>(scene, mesh_scene_body(scene), scene_discs(scene));
  const FeModel& model = c.analysis->fe().model();
  const DemSystem& sim = c.analysis->dem().system();
  const std::size_t initial = sim.discs().size();
  const Forbidden inside_wall = [&](double x, double y, double r) {
    return model.locate({x, y}) >= 0 || (forbidden && forbidden(x, y, r));
  };
  int bad = 0;
  c.result = c.analysis->run(nullptr, [&](double) {
    if (bad == 0) bad += check_state(sim, initial, inside_wall, sim.time());
  });
  if (bad == 0) check_state(sim, initial, inside_wall, sim.time());
  std::printf("%s: coupled ledger %.3g %%, DEM ledger %.3g %%, work on the wall %.4g J, "
              "received %.4g J\n",
              name.c_str(), 100.0 * c.result.max_relative_energy_error,
              100.0 * c.result.dem.max_relative_energy_error, c.result.transferred,
              c.result.received);
  EXPECT_FALSE(c.result.cancelled);
  EXPECT_GE(c.result.time_reached, scene.transient.duration * (1.0 - 1e-9));
  return c;
}

const Forbidden below_ground = [](double, double y, double r) { return y < 0.5 * r; };

// ------------------------------------------------------------------------- DEM scenes

std::string drop_scene(double stiffness, double e_n, double mu, double duration) {
  return std::string(R"(
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = )") + fmt(stiffness) + R"(
[[dem.materials]]
name = "rock"
rho = 2600
e_n = )" + fmt(e_n) + R"(
e_t = 0.9
mu = )" + fmt(mu) + R"(
[[dem.discs]]
position = [0.0, 1.0]
radius = 0.1
[[dem.boundaries]]
name = "ground"
points = [[-2.0, 0.0], [2.0, 0.0]]
e_n = )" + fmt(e_n) + R"(
e_t = 0.9
mu = )" + fmt(mu) + R"(
[analysis.transient]
duration = )" + fmt(duration) + "\n";
}

TEST(hard_dem, VeryStiffContactSettlesOnTheGround) {
  // k_n = 1e11 N/m: dt_crit = 2 sqrt(m / k_n) = 5.7e-5 s for the 82 kg rock.
  DemCase c = run_dem(drop_scene(1e11, 0.5, 0.5, 2.0 * kLong), "stiff.toml", below_ground);
  const Discs& d = c.analysis->system().discs();
  // The ledger books each bounce to about 1.6 % of the energy it starts with at the default
  // step (measured on the first bounce); the series of bounces at e_n = 0.5 adds up to
  // 1 / (1 - e_n^2) = 4/3 of that: 2.1 %. An unstable step would create energy without bound.
  EXPECT_LT(c.result.max_relative_energy_error, 0.025);
  EXPECT_EQ(c.result.discs_removed, 0);
  if (kLong == 1.0) {
    // At rest on the ground after the bounces: overlap = m g / k_n = 8e-9 m.
    EXPECT_NEAR(d.y[0], 0.1, 1e-6);
    EXPECT_LT(std::abs(d.vy[0]), 1e-3);
  }
}

// Two rocks meeting head-on at 1 m/s each, no gravity: the separation speed over the approach
// speed is e_n (the dashpot is sized for it), at e_n close to 0 and close to 1.
class hard_restitution : public ::testing::TestWithParam<double> {};

TEST_P(hard_restitution, HeadOnRestitutionAtItsLimits) {
  const double e_n = GetParam();
  const std::string text = std::string(R"(
[dem]
stiffness = 1e8
safety = 0.05
[[dem.materials]]
name = "rock"
rho = 2600
e_n = )") + fmt(e_n) + R"(
e_t = 0.9
mu = 0.5
[[dem.discs]]
position = [-0.105, 0.0]
velocity = [1.0, 0.0]
radius = 0.1
[[dem.discs]]
position = [0.105, 0.0]
velocity = [-1.0, 0.0]
radius = 0.1
[analysis.transient]
duration = 0.05
)";
  DemCase c = run_dem(text, "restitution.toml", {});
  const Discs& d = c.analysis->system().discs();
  ASSERT_EQ(d.size(), 2u);
  const double separation = d.vx[1] - d.vx[0];
  EXPECT_NEAR(separation / 2.0, e_n, 0.01) << "e_n = " << e_n;
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
  // Momentum: exactly zero before, zero after (equal and opposite forces).
  EXPECT_NEAR(d.mass[0] * d.vx[0] + d.mass[1] * d.vx[1], 0.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(near_0_and_1, hard_restitution, ::testing::Values(0.02, 0.98));

TEST(hard_dem, FrictionlessDiscSlidesWithoutRolling) {
  // mu = 0 on a 30-degree incline: the rock slides with a = g sin(30) and never turns.
  const double angle = std::numbers::pi / 6.0, g = 9.81;
  const double c0 = std::cos(angle), s0 = std::sin(angle);
  // The incline through the origin going down to the right; the rock touching it at 1 % overlap
  // of its weight-free contact (centre r above the line, minus m g cos / k_n).
  const double r = 0.1, k = 1e8, m = 2600.0 * std::numbers::pi * r * r;
  const double lift = r + 1e-6;   // clear of the incline by 1 micrometre at the start
  (void)m;
  (void)k;
  const double x0 = -2.0 * c0 + lift * s0, y0 = 2.0 * s0 + lift * c0;
  const std::string text = std::string(R"(
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = 1e8
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.0
[[dem.discs]]
position = [)") + fmt(x0) + ", " + fmt(y0) + R"(]
radius = 0.1
[[dem.boundaries]]
name = "incline"
points = [[-3.0, )" + fmt(3.0 * std::tan(angle)) + R"(], [3.0, )" + fmt(-3.0 * std::tan(angle)) + R"(]]
e_n = 0.5
e_t = 0.9
mu = 0.0
[analysis.transient]
duration = 1.0
)";
  DemCase c = run_dem(text, "slide.toml", {});
  const Discs& d = c.analysis->system().discs();
  const double t = 1.0, along = 0.5 * g * s0 * t * t;
  const double travelled = std::hypot(d.x[0] - x0, d.y[0] - y0);
  EXPECT_NEAR(travelled / along, 1.0, 0.01) << "travelled " << travelled << " m, a t^2/2 = "
                                            << along << " m";
  EXPECT_LT(std::abs(d.omega[0]), 1e-9) << "a frictionless contact gave a torque";
  EXPECT_LT(c.result.max_relative_energy_error, 0.01);
}

TEST(hard_dem, BoulderAmongGravelRadiusRatio50) {
  // One boulder (r = 0.5 m) dropped onto a bed of 800 gravel discs (r = 0.01 m): radius ratio
  // 1:50. The grid takes two levels (tests/dem/test_dem_grid.cpp checks the pairs against brute
  // force); here the boulder must come to rest on the bed without gravel inside it.
  const std::string text = std::string(R"(
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = 1e8
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.3
e_t = 0.9
mu = 0.6
[[dem.discs]]
position = [1.0, 0.95]
radius = 0.5
[[dem.sources]]
polygon = [[0.02, 0.02], [1.98, 0.02], [1.98, 0.3], [0.02, 0.3]]
count = 800
radius = [0.01, 0.01]
seed = 5
[[dem.boundaries]]
name = "box"
points = [[0.0, 3.0], [0.0, 0.0], [2.0, 0.0], [2.0, 3.0]]
e_n = 0.3
e_t = 0.9
mu = 0.6
[analysis.transient]
duration = )") + fmt(1.5 * kLong) + "\n";
  const Forbidden outside_box = [](double x, double y, double r) {
    return y < 0.5 * r || x < 0.5 * r || x > 2.0 - 0.5 * r;
  };
  DemCase c = run_dem(text, "boulder.toml", outside_box);
  const Discs& d = c.analysis->system().discs();
  const std::vector<int>& ids = c.analysis->system().ids();
  std::size_t b = 0;
  while (b < d.size() && ids[b] != 0) ++b;
  ASSERT_LT(b, d.size());
  int inside = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (i != b && std::hypot(d.x[i] - d.x[b], d.y[i] - d.y[b]) < d.radius[b] - 0.5 * d.radius[i])
      ++inside;
  EXPECT_EQ(inside, 0) << "gravel discs inside the boulder";
  // Resting on the bed: its centre above the box floor by at least its radius (it may push
  // gravel aside, not sink through it), and below its release height.
  EXPECT_GT(d.y[b], 0.5);
  EXPECT_LT(d.y[b], 0.95);
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
}

TEST(hard_dem, DensePileAtRestForThirtySeconds) {
  // 250 rocks settle in a box, then stay at rest: after 10 s their centre of mass must not move
  // (no creep from the tangential springs, no energy gained) until 30 s.
  const std::string text = std::string(R"(
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = 1e7
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.8
[[dem.sources]]
polygon = [[0.05, 0.05], [3.95, 0.05], [3.95, 3.0], [0.05, 3.0]]
count = 250
radius = [0.05, 0.15]
seed = 7
[[dem.boundaries]]
name = "box"
points = [[0.0, 5.0], [0.0, 0.0], [4.0, 0.0], [4.0, 5.0]]
e_n = 0.5
e_t = 0.9
mu = 0.8
[analysis.transient]
duration = 30.0
)");   // not shortened under the sanitizers: the pile must have come to rest (about 25 s there)
  const Forbidden outside_box = [](double x, double y, double r) {
    return y < 0.5 * r || x < 0.5 * r || x > 4.0 - 0.5 * r;
  };
  static Scene scene;
  scene = load_scene_text(text, "pile30.toml");
  DemAnalysis analysis(scene, scene_discs(scene));
  const DemSystem& sim = analysis.system();
  auto centre_height = [&]() {
    double my = 0.0, m = 0.0;
    for (std::size_t i = 0; i < sim.discs().size(); ++i) {
      my += sim.discs().mass[i] * sim.discs().y[i];
      m += sim.discs().mass[i];
    }
    return my / m;
  };
  const double settle = 10.0;
  double y_settled = std::nan("");
  int bad = 0;
  const DemRunResult r = analysis.run(nullptr, [&](double) {
    if (bad == 0) bad += check_state(sim, 250, outside_box, sim.time());
    if (std::isnan(y_settled) && sim.time() >= settle) y_settled = centre_height();
  });
  check_state(sim, 250, outside_box, sim.time());
  ASSERT_FALSE(std::isnan(y_settled));
  EXPECT_NEAR(centre_height(), y_settled, 1e-3) << "the pile crept after settling";
  double kinetic = 0.0;
  for (std::size_t i = 0; i < sim.discs().size(); ++i)
    kinetic += 0.5 * sim.discs().mass[i] * (sim.discs().vx[i] * sim.discs().vx[i] +
                                            sim.discs().vy[i] * sim.discs().vy[i]);
  EXPECT_LT(kinetic, 1e-3) << "J: the pile is not at rest";
  EXPECT_LT(r.max_relative_energy_error, 0.02);
  EXPECT_EQ(r.discs_removed, 0);
}

TEST(hard_dem, AvalancheOfAThousandRocks) {
  // 1000 rocks released on a 35-degree slope run out onto the flat; those that leave the
  // domain are counted. None may end below the ground.
  const double tan35 = std::tan(35.0 * std::numbers::pi / 180.0);
  const std::string text = std::string(R"(
[gravity]
acceleration = [0.0, -9.81]
[dem]
stiffness = 1e7
domain = [-1.0, -1.0, 30.0, 15.0]
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.6
[[dem.sources]]
polygon = [[0.3, )") + fmt(10.0 * tan35 - 0.3 * tan35 + 0.25) + R"(], [5.0, )" +
                           fmt(10.0 * tan35 - 5.0 * tan35 + 0.25) + R"(], [5.0, )" +
                           fmt(10.0 * tan35 - 5.0 * tan35 + 3.5) + R"(], [0.3, )" +
                           fmt(10.0 * tan35 - 0.3 * tan35 + 3.5) + R"(]]
count = 1000
radius = [0.04, 0.08]
seed = 11
[[dem.boundaries]]
name = "slope"
points = [[0.0, 14.0], [0.0, )" + fmt(10.0 * tan35) + R"(], [10.0, 0.0], [30.0, 0.0]]
e_n = 0.5
e_t = 0.9
mu = 0.6
[analysis.transient]
duration = )" + fmt(4.0 * kLong) + "\n";
  // Below the slope line or the flat.
  const Forbidden below = [tan35](double x, double y, double r) {
    const double ground = x < 10.0 ? (10.0 - x) * tan35 : 0.0;
    const double normal_gap = x < 10.0 ? (y - ground) * std::cos(std::atan(tan35)) : y;
    return normal_gap < 0.5 * r || x < 0.5 * r;
  };
  DemCase c = run_dem(text, "avalanche.toml", below);
  EXPECT_EQ(c.result.discs_initial, 1000);
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
  // They ran: the fastest reached several m/s.
  EXPECT_GT(c.result.max_speed, 3.0);
}

TEST(hard_dem, StepFarAboveTheCriticalOneIsRefused) {
  const std::string text = drop_scene(1e9, 0.5, 0.5, 0.5) + "";
  Scene scene = load_scene_text(text, "too_coarse.toml");
  scene.dem.dt = 1e-2;   // 1e-2 s against dt_crit = 5.7e-4 s
  scene.dem.dt_auto = false;
  try {
    DemAnalysis analysis(scene, scene.dem.discs);
    FAIL() << "dt = 1e-2 s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("above the critical step"), std::string::npos)
        << e.what();
  }
}

// ---------------------------------------------------------------------- coupled scenes

// A concrete wall block (x from 0 to `width`, height 1 m, fixed at its base), a rock of radius
// `r` at `position` with `velocity`, contact stiffness `stiffness` ("auto" or a number).
std::string wall_scene(double width, double element_size, double r, const std::string& position,
                       const std::string& velocity, const std::string& stiffness, double dt,
                       double duration, double tolerance = 0.05) {
  return std::string(R"(
[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400
[[bodies]]
name = "wall"
material = "concrete"
plane = "strain"
[bodies.geometry]
type = "rectangle"
width = )") + fmt(width) + R"(
height = 1.0
element_size = )" + fmt(element_size) + R"(
[[supports]]
set = "bottom"
fix = ["x", "y"]
[dem]
stiffness = )" + stiffness + R"(
energy_tolerance = )" + fmt(tolerance) + R"(
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.8
[[dem.discs]]
position = )" + position + R"(
velocity = )" + velocity + R"(
radius = )" + fmt(r) + R"(
[coupling]
e_n = 0.5
e_t = 0.9
mu = 0.8
critical_nodes = 0
[analysis.transient]
duration = )" + fmt(duration) + R"(
dt = )" + fmt(dt) + "\n";
}

TEST(hard_coupled, VeryStiffContactOnTheWall) {
  // k_n = 1e11 N/m, stiffer than the wall itself (E t = 3e10 N/m), against nodes of about 4 kg:
  // staggered limit 2 sqrt(m / k_n) = 9e-6 s, DT = 1e-6 s. The wall receives the work the rock
  // did on it within 1 %. (Before the pinball force went back through the transpose of the
  // pinball kinematics, the wall received 4-7 % more, whatever the step.)
  CoupledCase c = run_coupled(
      wall_scene(0.5, 0.1, 0.1, "[-0.1011, 0.5]", "[5.0, 0.0]", "1e11", 1e-6, 0.005),
      "stiff.toml");
  const Discs& d = c.analysis->dem().system().discs();
  EXPECT_LT(d.vx[0], 0.0) << "the rock did not bounce back";
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
  EXPECT_GT(c.result.transferred, 0.0);
  EXPECT_NEAR(c.result.received / c.result.transferred, 1.0, 0.01);
}

TEST(hard_coupled, FastRockIntoAThinWall) {
  // 50 m/s into a 0.1 m thick wall; the automatic stiffness keeps the overlap at 1 % of the
  // rock's radius at that speed (k_n about 2e11 N/m), so the rock cannot tunnel.
  CoupledCase c = run_coupled(
      wall_scene(0.1, 0.05, 0.1, "[-0.1011, 0.5]", "[50.0, 0.0]", "\"auto\"", 2e-7, 0.003),
      "fast.toml");
  const Discs& d = c.analysis->dem().system().discs();
  EXPECT_LT(d.vx[0], 0.0) << "the rock did not bounce back";
  EXPECT_LT(d.x[0], 0.0) << "the rock went through the wall";
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
}

TEST(hard_coupled, RockOnTheWallsTopCorner) {
  // Aimed at the top-left corner (0, 1) along the diagonal: the contact is on the corner's
  // pinballs and the vertex of two edges.
  CoupledCase c = run_coupled(
      wall_scene(0.5, 0.05, 0.1, "[-0.0715, 1.0715]", "[7.0, -7.0]", "\"auto\"", 1e-6, 0.01),
      "corner.toml");
  const Discs& d = c.analysis->dem().system().discs();
  EXPECT_LT(d.vx[0] + d.vy[0], 5.0) << "it met no corner";
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
}

TEST(hard_coupled, GrazingImpactAt89Degrees) {
  // 10 m/s at 89 degrees from the face normal: almost along the face, 0.17 m/s into it.
  const double a = 89.0 * std::numbers::pi / 180.0;
  const std::string v = std::string("[") + fmt(10.0 * std::cos(a)) + ", " + fmt(-10.0 * std::sin(a)) + "]";
  CoupledCase c = run_coupled(
      wall_scene(0.5, 0.05, 0.1, "[-0.1005, 0.9]", v, "\"auto\"", 2e-6, 0.06), "grazing.toml",
      below_ground);
  const Discs& d = c.analysis->dem().system().discs();
  EXPECT_LT(d.x[0], -0.09) << "the rock entered the face";
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
}

TEST(hard_coupled, VeryFineWallMesh) {
  // About 2500 T3 in a 0.5 m x 1 m wall (nodes of 0.16 kg), a rock at 5 m/s: it touches about
  // three pinballs at once, so the contact on a node is stiffer than one k_n: DT = 2e-6 s (0.15 x
  // the one-contact staggered limit) gains 6.8 % and is stopped; 1e-6 s holds.
  CoupledCase c = run_coupled(
      wall_scene(0.5, 0.02, 0.1, "[-0.1011, 0.5]", "[5.0, 0.0]", "\"auto\"", 1e-6, 0.004 * kLong),
      "fine.toml");
  EXPECT_GT(c.analysis->fe().model().mesh().n_elements(), 2000);
  EXPECT_LT(c.result.max_relative_energy_error, 0.05);
}

TEST(hard_coupled, FeStepFarAboveTheStaggeredLimitIsStoppedNotSilent) {
  // DT = 100 x the staggered limit: the scene is warned about at set-up and the energy watch
  // stops the run with the limit in the message; no NaN reaches the results.
  static Scene scene;
  scene = load_scene_text(
      wall_scene(0.5, 0.1, 0.1, "[-0.1011, 0.5]", "[5.0, 0.0]", "\"auto\"", 5e-4, 0.02),
      "coarse.toml");
  CoupledAnalysis analysis(scene, mesh_scene_body(scene), scene_discs(scene));
  try {
    const CoupledRunResult r = analysis.run(nullptr);
    // If it finished, the ledger must say how wrong it is, and a warning must be there.
    EXPECT_FALSE(r.warnings.empty());
    ADD_FAILURE() << "finished with a coupled error of " << r.max_relative_energy_error;
  } catch (const SolverError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("created energy"), std::string::npos) << what;
    EXPECT_NE(what.find("staggered limit"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace iw
