// SS22 on a single degree of freedom m x'' + c x' + k x = F(t) against the exact solutions
// (docs/validation.md): period error O(dt^2) matching (w dt)^2 / 12, exact energy
// conservation without damping, no growth for any dt, dynamic amplification 2 for a sudden
// load, Rayleigh damping decaying at the requested ratio; time functions' exact averages. The
// blocked implementation (the default) against the reference one (Eigen's sparse LDL') on a
// small damped wall with a lone free DOF, over many steps.
#include "core/fem/fe_model.h"
#include "core/time/ss22.h"
#include "core/time/time_function.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace iw {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

Sparse scalar(double value) {
  Sparse m(1, 1);
  m.insert(0, 0) = value;
  return m;
}

/// Period of free vibration from the zero crossings (interpolated) of x(t) started at x = 1.
double measured_period(double omega, double dt, int periods) {
  const Sparse m = scalar(1.0), k = scalar(omega * omega);
  Ss22 solver(m, nullptr, k, dt);
  Eigen::VectorXd u(1), v(1), f = Eigen::VectorXd::Zero(1);
  u << 1.0;
  v << 0.0;
  std::vector<double> crossings;  // downward crossings
  double t = 0.0;
  while (crossings.size() < static_cast<std::size_t>(periods + 1)) {
    const double u_old = u(0);
    solver.step(u, v, f);
    t += dt;
    if (u_old > 0.0 && u(0) <= 0.0) crossings.push_back(t - dt + dt * u_old / (u_old - u(0)));
  }
  return (crossings.back() - crossings.front()) / periods;
}

TEST(Ss22, PeriodErrorIsSecondOrderAndMatchesTheTheory) {
  const double omega = 2.0 * std::numbers::pi;  // T = 1 s
  double previous = 0.0;
  for (double wdt : {0.2, 0.1, 0.05}) {
    const double dt = wdt / omega;
    const double error = measured_period(omega, dt, 20) - 1.0;
    // Average acceleration: T_h / T = (w dt / 2) / atan(w dt / 2) = 1 + (w dt)^2 / 12 + ...
    const double theory = (wdt / 2) / std::atan(wdt / 2) - 1.0;
    EXPECT_NEAR(error, theory, 0.02 * theory) << "w dt = " << wdt;
    EXPECT_NEAR(error / (wdt * wdt / 12.0), 1.0, 0.02);
    if (previous > 0.0) { EXPECT_NEAR(std::log2(previous / error), 2.0, 0.05); }
    previous = error;
  }
}

TEST(Ss22, UndampedEnergyIsConservedAndNothingGrowsForAnyDt) {
  const double omega = 10.0;
  const Sparse m = scalar(2.0), k = scalar(2.0 * omega * omega);
  for (double wdt : {0.01, 1.0, 10.0, 1000.0}) {
    Ss22 solver(m, nullptr, k, wdt / omega);
    Eigen::VectorXd u(1), v(1), f = Eigen::VectorXd::Zero(1);
    u << 0.3;
    v << -1.0;
    auto energy = [&] { return 0.5 * 2.0 * v(0) * v(0) + 0.5 * 2.0 * omega * omega * u(0) * u(0); };
    const double e0 = energy();
    for (int n = 0; n < 5000; ++n) solver.step(u, v, f);
    EXPECT_NEAR(energy(), e0, 1e-11 * e0) << "w dt = " << wdt;
  }
}

TEST(Ss22, SuddenLoadGivesDynamicAmplificationTwo) {
  // x = F/k (1 - cos w t): peak 2 F / k at t = T/2.
  const double omega = 5.0, force = 3.0, mass = 1.5, dt = 1e-3;
  const Sparse m = scalar(mass), k = scalar(mass * omega * omega);
  Ss22 solver(m, nullptr, k, dt);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1), v = Eigen::VectorXd::Zero(1), f(1);
  f << force;
  double peak = 0.0, max_error = 0.0;
  const double x_static = force / (mass * omega * omega);
  for (int n = 1; n * dt < 2.0; ++n) {
    solver.step(u, v, f);
    peak = std::max(peak, u(0));
    max_error = std::max(max_error, std::abs(u(0) - x_static * (1 - std::cos(omega * n * dt))));
  }
  EXPECT_NEAR(peak / x_static, 2.0, 1e-4);
  // The pointwise error is the period error accumulated as phase: x_static w t (w dt)^2 / 12 at
  // t = 2 s; allow 1.5 times that.
  EXPECT_LT(max_error, 1.5 * x_static * omega * 2.0 * std::pow(omega * dt, 2) / 12.0);
}

TEST(Ss22, RayleighDampingDecaysAtTheRequestedRatio) {
  // Two targets (w1, 0.05), (w2, 0.02); a SDOF at w has zeta = a0/(2w) + a1 w/2: its envelope
  // decays as exp(-zeta w t). Measure zeta from the logarithmic decrement of successive peaks.
  const double w1 = 2 * std::numbers::pi * 5.0, w2 = 2 * std::numbers::pi * 50.0;
  const RayleighCoefficients rc = rayleigh_from_targets(w1, 0.05, w2, 0.02);
  EXPECT_NEAR(rc.a0 / (2 * w1) + rc.a1 * w1 / 2, 0.05, 1e-12);
  EXPECT_NEAR(rc.a0 / (2 * w2) + rc.a1 * w2 / 2, 0.02, 1e-12);
  for (double w : {w1, 2 * std::numbers::pi * 15.0, w2}) {
    const double zeta = rc.a0 / (2 * w) + rc.a1 * w / 2;
    const Sparse m = scalar(1.0), k = scalar(w * w), c = scalar(rc.a0 + rc.a1 * w * w);
    const double dt = 2 * std::numbers::pi / w / 400.0;
    Ss22 solver(m, &c, k, dt);
    Eigen::VectorXd u(1), v = Eigen::VectorXd::Zero(1), f = Eigen::VectorXd::Zero(1);
    u << 1.0;
    std::vector<double> peaks;
    double prev2 = 1.0, prev1 = 1.0;
    for (int n = 0; n < 400 * 6; ++n) {
      solver.step(u, v, f);
      if (prev1 > prev2 && prev1 > u(0) && n > 1) peaks.push_back(prev1);
      prev2 = prev1;
      prev1 = u(0);
    }
    ASSERT_GE(peaks.size(), 4u);
    const double delta = std::log(peaks[0] / peaks[3]) / 3.0;
    const double measured = delta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + delta * delta);
    EXPECT_NEAR(measured, zeta, 0.01 * zeta) << "w = " << w;
  }
}

// A 0.5 m x 1 m concrete wall, nx by ny cells of two T3, base fixed.
FeModel small_wall(int nx, int ny) {
  FeMesh mesh;
  mesh.nodes.resize((nx + 1) * (ny + 1), 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) mesh.nodes.row(j * (nx + 1) + i) << 0.5 * i / nx, 1.0 * j / ny;
  mesh.elements.resize(2 * nx * ny, 3);
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  int e = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      mesh.elements.row(e++) << id(i, j), id(i + 1, j), id(i + 1, j + 1);
      mesh.elements.row(e++) << id(i, j), id(i + 1, j + 1), id(i, j + 1);
    }
  Elastic2D concrete;
  concrete.youngs_modulus = 30e9;
  concrete.poisson_ratio = 0.2;
  concrete.density = 2400.0;
  concrete.plane = PlaneModel::strain;
  FeModel model(std::move(mesh), concrete, MassModel::consistent);
  std::vector<int> base;
  for (int i = 0; i <= nx; ++i) base.push_back(id(i, 0));
  model.fix_nodes(base, true, true);
  return model;
}

TEST(Ss22, BlockedAndReferencePathsAgreeOnADampedWallOverManySteps) {
  FeModel model = small_wall(3, 6);
  // One node fixed in x only: its y is a DOF without a partner (the blocked path's inert slot).
  model.fix_nodes({5}, true, false);
  const Sparse k = model.restrict_to_free(model.stiffness());
  const Sparse m = model.restrict_to_free(model.mass());
  const Sparse c = 2.0 * m + 1e-5 * k;   // Rayleigh
  const int n = model.n_free();
  ASSERT_EQ(n % 2, 1);
  const double dt = 2e-5;   // about 30 steps per period of the first mode
  Ss22 ref(m, &c, k, dt, 0.6, 0.6, Ss22::Path::reference);
  Ss22 blk(m, &c, k, dt, 0.6, 0.6, Ss22::Path::blocked);
  ASSERT_EQ(blk.path(), Ss22::Path::blocked);
  // Self weight plus a varying push on the top corner: every mode is excited.
  const Eigen::VectorXd gravity = model.restrict_to_free(model.gravity(Eigen::Vector2d(0.0, -9.81)));
  Eigen::VectorXd push = Eigen::VectorXd::Zero(model.n_dofs());
  push(2 * model.mesh().n_nodes() - 2) = 1e5;
  const Eigen::VectorXd push_free = model.restrict_to_free(push);
  Eigen::VectorXd ur = Eigen::VectorXd::Zero(n), vr = ur, ub = ur, vb = ur, f(n);
  double u_max = 0.0, v_max = 0.0, a_max = 0.0, du = 0.0, dv = 0.0, da = 0.0;
  for (int step = 0; step < 5000; ++step) {
    f = gravity + std::sin(0.01 * step) * push_free;
    const Eigen::VectorXd& ar = ref.step(ur, vr, f);
    const Eigen::VectorXd& ab = blk.step(ub, vb, f);
    u_max = std::max(u_max, ur.cwiseAbs().maxCoeff());
    v_max = std::max(v_max, vr.cwiseAbs().maxCoeff());
    a_max = std::max(a_max, ar.cwiseAbs().maxCoeff());
    du = std::max(du, (ur - ub).cwiseAbs().maxCoeff());
    dv = std::max(dv, (vr - vb).cwiseAbs().maxCoeff());
    da = std::max(da, (ar - ab).cwiseAbs().maxCoeff());
  }
  ASSERT_GT(u_max, 1e-7);   // the wall moves (m)
  // Round-off of sums taken in another order, carried over 5000 steps: 1e-10 of the peaks.
  EXPECT_LT(du, 1e-10 * u_max) << "u: " << du << " of " << u_max;
  EXPECT_LT(dv, 1e-10 * v_max) << "v: " << dv << " of " << v_max;
  EXPECT_LT(da, 1e-10 * a_max) << "alpha: " << da << " of " << a_max;
  // The effective matrix S = M + theta1 dt C + theta2 dt^2/2 K solved by both.
  const Sparse s = m + 0.6 * dt * c + (0.5 * 0.6 * dt * dt) * k;
  Eigen::VectorXd xr, xb;
  ref.solve_effective(f, xr);
  blk.solve_effective(f, xb);
  EXPECT_LT((s * xb - f).norm(), 1e-12 * f.norm());
  EXPECT_LT((xb - xr).norm(), 1e-12 * xr.norm());
}

TEST(TimeFunction, AveragesAreExactIntegrals) {
  TimeFunctionSpec ramp{TimeFunctionType::ramp, 1.0, 2.0, {}, {}};
  const TimeFunction r(ramp);
  EXPECT_DOUBLE_EQ(r.value(2.0), 0.5);
  EXPECT_NEAR(r.average(0.0, 3.0), (0.5 * 2.0 * 1.0) / 3.0, 1e-15);  // triangle area 1 over 3 s
  EXPECT_NEAR(r.average(2.5, 4.0), (0.5 * (0.75 + 1.0) * 0.5 + 1.0) / 1.5, 1e-15);
  TimeFunctionSpec pulse{TimeFunctionType::pulse, 0.1, 0.2, {}, {}};
  const TimeFunction p(pulse);
  EXPECT_NEAR(p.average(0.0, 0.2), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(p.value(0.31), 0.0);
  TimeFunctionSpec table{TimeFunctionType::table, 0.0, 0.0, {0.0, 1.0, 3.0}, {0.0, 2.0, 0.0}};
  const TimeFunction tb(table);
  EXPECT_DOUBLE_EQ(tb.value(2.0), 1.0);
  EXPECT_NEAR(tb.average(0.0, 3.0), 3.0 / 3.0, 1e-15);  // area 0.5*1*2 + 0.5*2*2 = 3
  EXPECT_NEAR(tb.average(3.0, 5.0), 0.0, 1e-15);
  TimeFunctionSpec step{TimeFunctionType::step, 0.5, 0.0, {}, {}};
  const TimeFunction s(step);
  EXPECT_NEAR(s.average(0.0, 1.0), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(s.value(0.5), 1.0);
}

}  // namespace
}  // namespace iw
