// The interface solve of the lockstep coupled step (see pinball_interface.h).
#include "core/sim/pinball_interface.h"

#include <algorithm>
#include <cmath>

namespace iw {
namespace {

// Newton's method on x = x_free + H F(x): the law is piecewise linear in x (spring and dashpot;
// geometry and the Coulomb cap bend it slightly), so two or three trials meet this.
constexpr int kMaxIterations = 12;
// Residual tolerance [m, rad]: a few hundred times the round-off of a coordinate of 10 m.
constexpr double kTolerance = 1e-12;

// Solves the m x m system a z = b in place (a row-major, overwritten; z into b) by Gaussian
// elimination with partial pivoting. (Written here rather than taken from Eigen's dense LU:
// its instantiation in this library would interpose on the one inside libgmsh, which allocates
// differently; under AddressSanitizer that mismatch crashed Gmsh's own inverse.)
void solve_dense(std::vector<double>& a, std::vector<double>& b, std::size_t m) {
  for (std::size_t k = 0; k < m; ++k) {
    std::size_t pivot = k;
    for (std::size_t i = k + 1; i < m; ++i)
      if (std::abs(a[i * m + k]) > std::abs(a[pivot * m + k])) pivot = i;
    if (pivot != k) {
      for (std::size_t j = 0; j < m; ++j) std::swap(a[k * m + j], a[pivot * m + j]);
      std::swap(b[k], b[pivot]);
    }
    const double d = a[k * m + k];
    if (d == 0.0) continue;   // singular (cannot happen: 1/slope > 0 on the diagonal)
    for (std::size_t i = k + 1; i < m; ++i) {
      const double f = a[i * m + k] / d;
      if (f == 0.0) continue;
      for (std::size_t j = k; j < m; ++j) a[i * m + j] -= f * a[k * m + j];
      b[i] -= f * b[k];
    }
  }
  for (std::size_t k = m; k-- > 0;) {
    double sum = b[k];
    for (std::size_t j = k + 1; j < m; ++j) sum -= a[k * m + j] * b[j];
    b[k] = a[k * m + k] != 0.0 ? sum / a[k * m + k] : 0.0;
  }
}

}  // namespace

PinballInterface::PinballInterface(const FeAnalysis& fe, const PinballLayout& layout)
    : fe_(fe), layout_(layout), n_(layout.size()) {
  const Pinballs initial = layout.initial();
  ref_x_ = initial.x;
  ref_y_ = initial.y;
  columns_.resize(n_);
  has_column_.assign(n_, 0);
  free_ = start_ = scratch_ = initial;
  for (std::vector<double>* v : {&start_x_, &start_y_, &ex_, &ey_, &et_, &tx_, &ty_, &tt_, &rx_,
                                 &ry_, &rt_, &load_[0], &load_[1], &load_[2]})
    v->assign(n_, 0.0);
  is_loaded_.assign(n_, 0);
}

const PinballInterface::Column& PinballInterface::column(std::size_t p) {
  Column& c = columns_[p];
  if (has_column_[p] != 0) return c;
  const Eigen::Index n_dofs = fe_.model().n_dofs();
  for (int load = 0; load < 3; ++load) {
    f_unit_.setZero(n_dofs);
    const Eigen::Vector2d force(load == 0 ? 1.0 : 0.0, load == 1 ? 1.0 : 0.0);
    layout_.scatter_force(p, force, load == 2 ? 1.0 : 0.0, f_unit_);
    fe_.load_response(f_unit_, du_);
    // Positions and rotations are linear in u: the kinematics of du give the change (the
    // "velocity" slot gives 1/2 curl du, the rotation).
    layout_.kinematics(du_, du_, scratch_);
    c.x[load].resize(n_);
    c.y[load].resize(n_);
    c.theta[load].resize(n_);
    for (std::size_t q = 0; q < n_; ++q) {
      c.x[load][q] = scratch_.x[q] - ref_x_[q];
      c.y[load][q] = scratch_.y[q] - ref_y_[q];
      c.theta[load][q] = scratch_.omega[q];
    }
  }
  has_column_[p] = 1;
  ++stats_.columns;
  return c;
}

void PinballInterface::save(CheckpointWriter& out) const {
  out.tag("pinball_interface");
  for (const std::vector<double>& l : load_) out.put(l);
  std::vector<std::uint64_t> loaded(loaded_.begin(), loaded_.end());
  out.put(loaded);
  for (long x : {stats_.solves, stats_.iterations, stats_.unconverged, stats_.deferred})
    out.put<std::int64_t>(x);
  out.put<std::int32_t>(stats_.max_iterations);
  out.put(stats_.max_residual);
  out.put(has_column_);
}

void PinballInterface::restore(CheckpointReader& in) {
  in.tag("pinball_interface");
  for (std::vector<double>& l : load_) {
    in.get(l);
    if (l.size() != n_) in.damaged("its pinball loads do not fit the scene's pinballs");
  }
  std::vector<std::uint64_t> loaded;
  in.get(loaded);
  loaded_.clear();
  is_loaded_.assign(n_, 0);
  for (std::uint64_t p : loaded) {
    if (p >= n_) in.damaged("it names a pinball the scene does not have");
    loaded_.push_back(static_cast<std::size_t>(p));
    is_loaded_[static_cast<std::size_t>(p)] = 1;
  }
  for (long* x : {&stats_.solves, &stats_.iterations, &stats_.unconverged, &stats_.deferred})
    *x = static_cast<long>(in.get<std::int64_t>());
  stats_.max_iterations = in.get<std::int32_t>();
  in.get(stats_.max_residual);
  // The response columns of the pinballs touched so far, computed again (the same factor, the
  // same values), so that the count goes on as in an uninterrupted run.
  std::vector<char> touched;
  in.get(touched);
  if (touched.size() != n_) in.damaged("its pinball set does not fit the scene's pinballs");
  for (std::size_t p = 0; p < n_; ++p)
    if (touched[p] != 0 && has_column_[p] == 0) column(p);
}

void PinballInterface::set_kinematics(DemSystem& sim, double dt) {
  Pinballs& pins = sim.pinballs();
  for (std::size_t q = 0; q < n_; ++q) {
    pins.x[q] = ex_[q];
    pins.y[q] = ey_[q];
    pins.vx[q] = (ex_[q] - start_x_[q]) / dt;
    pins.vy[q] = (ey_[q] - start_y_[q]) / dt;
    pins.omega[q] = (et_[q] - start_.omega[q]) / dt;
  }
}

void PinballInterface::target_from(const std::vector<DemSystem::PinballTrial>& trial) {
  for (std::size_t p : loaded_) {
    load_[0][p] = load_[1][p] = load_[2][p] = 0.0;
    is_loaded_[p] = 0;
  }
  loaded_.clear();
  for (const DemSystem::PinballTrial& t : trial) {
    const std::size_t p = t.pinball;
    if (is_loaded_[p] == 0) {
      is_loaded_[p] = 1;
      loaded_.push_back(p);
    }
    load_[0][p] += t.force.x();
    load_[1][p] += t.force.y();
    load_[2][p] += t.moment;
  }
  tx_ = free_.x;
  ty_ = free_.y;
  tt_ = free_.omega;
  for (std::size_t p : loaded_) {
    const Column& c = column(p);
    for (int l = 0; l < 3; ++l) {
      const double f = load_[l][p];
      const double* cx = c.x[l].data();
      const double* cy = c.y[l].data();
      const double* ct = c.theta[l].data();
      for (std::size_t q = 0; q < n_; ++q) {
        tx_[q] += cx[q] * f;
        ty_[q] += cy[q] * f;
        tt_[q] += ct[q] * f;
      }
    }
  }
}

void PinballInterface::solve(DemSystem& sim, const Eigen::VectorXd& u_n, double dt) {
  start_step(sim, u_n);
  int it = 0;
  double residual = 0.0;
  seen_.clear();
  for (;;) {
    set_kinematics(sim, dt);
    const std::vector<DemSystem::PinballTrial>& trial = trial_without_recurring(sim);
    ++it;
    if (trial.empty() && loaded_.empty()) {
      // Nothing touches the body: the estimate is the free end (loaded_ was empty before).
      residual = distance_to_free_end();
      if (residual <= kTolerance) break;
    }
    target_from(trial);
    residual = distance_to_target();
    if (residual <= kTolerance || it >= kMaxIterations) break;
    // Newton step on R(x) = x_free + H F(x) - x with dF/dx = -sum_c slope_c e_c e_c' (the normal
    // spring-dashpot of each contact, and the tangential one of a sticking contact; e_c holds
    // the contact's direction at each of its pinballs times the pinball's share):
    // (I + H E K E') dx = R, by Woodbury: dx = R - H E (K^-1 + E' H E)^-1 E' R.
    newton_rows(trial);
    move_to_target();
    if (rows_.empty()) continue;
    row_responses();
    solve_row_loads();
    subtract_row_responses();
  }
  if (!loaded_.empty() || it > 1) {
    ++stats_.solves;
    stats_.iterations += it;
  }
  stats_.max_iterations = std::max(stats_.max_iterations, it);
  if (residual > kTolerance) ++stats_.unconverged;
  stats_.max_residual = std::max(stats_.max_residual, residual);
}

void PinballInterface::start_step(const DemSystem& sim, const Eigen::VectorXd& u_n) {
  // Where the DEM has the pinballs (the start of their paths), the rotation at the start, and
  // the end of the step under the scene's loads alone.
  const Pinballs& pins = sim.pinballs();
  start_x_ = pins.x;
  start_y_ = pins.y;
  layout_.kinematics(u_n, u_n, start_);
  fe_.predict_free(u_free_);
  layout_.kinematics(u_free_, u_free_, free_);
  // First estimate: the last step's loads on this step's free end.
  std::vector<DemSystem::PinballTrial> last;
  last.reserve(loaded_.size());
  for (std::size_t p : loaded_)
    last.push_back({p, 0, Eigen::Vector2d(load_[0][p], load_[1][p]), load_[2][p],
                    Eigen::Vector2d::Zero(), 0.0, 0.0});
  target_from(last);
  ex_ = tx_;
  ey_ = ty_;
  et_ = tt_;
}

const std::vector<DemSystem::PinballTrial>& PinballInterface::trial_without_recurring(
    DemSystem& sim) {
  const std::vector<DemSystem::PinballTrial>* trial = &sim.trial_pinball_forces();
  // A contact present in one trial, gone in a later one and back again has no fixed point
  // (the dashpot's force at first touch pushes the light node out of reach of the disc): it
  // is left out of this step and starts at the next, a step deeper.
  bool excluded = false;
  for (Seen& e : seen_) e.now = false;
  for (std::size_t u = 0; u < trial->size(); ++u) {
    const DemSystem::PinballTrial& t = (*trial)[u];
    if (u > 0 && (*trial)[u - 1].contact == t.contact) continue;   // a contact's share
    // The same contact under another key: on the polyline, one that moved to the next
    // segment (or whose merged patch took the other segment's key).
    auto at = std::find_if(seen_.begin(), seen_.end(),
                           [&](const Seen& e) { return sim.same_pinball_contact(e.key, t.key); });
    if (at == seen_.end()) {
      seen_.push_back({t.key, true, false});
      continue;
    }
    at->now = true;
    at->key = t.key;
    if (at->left) {
      sim.exclude_pinball_contact(t.key);
      ++stats_.deferred;
      excluded = true;
    }
  }
  for (Seen& e : seen_)
    if (!e.now) e.left = true;
  if (excluded) trial = &sim.trial_pinball_forces();
  return *trial;
}

double PinballInterface::distance_to_free_end() const {
  double residual = 0.0;
  for (std::size_t q = 0; q < n_; ++q)
    residual = std::max({residual, std::abs(ex_[q] - free_.x[q]), std::abs(ey_[q] - free_.y[q])});
  return residual;
}

double PinballInterface::distance_to_target() const {
  double residual = 0.0;
  for (std::size_t q = 0; q < n_; ++q)
    residual = std::max({residual, std::abs(tx_[q] - ex_[q]), std::abs(ty_[q] - ey_[q]),
                         std::abs(tt_[q] - et_[q])});
  return residual;
}

void PinballInterface::newton_rows(const std::vector<DemSystem::PinballTrial>& trial) {
  rows_.clear();
  terms_.clear();
  for (std::size_t u = 0; u < trial.size();) {
    std::size_t v = u + 1;
    while (v < trial.size() && trial[v].contact == trial[u].contact) ++v;
    const DemSystem::PinballTrial& t = trial[u];
    const Eigen::Vector2d tangent(-t.normal.y(), t.normal.x());
    for (int dir = 0; dir < 2; ++dir) {
      const double slope = dir == 0 ? t.slope : t.slope_t;
      if (!(slope > 0.0)) continue;   // the tangential row only while the contact sticks
      const Eigen::Vector2d d = dir == 0 ? t.normal : tangent;
      rows_.push_back({terms_.size(), v - u, d, slope});
      // Each share loads its pinball with share d and the moment of its arm.
      for (std::size_t w = u; w < v; ++w) {
        const Eigen::Vector2d& arm = trial[w].arm;
        terms_.push_back({trial[w].pinball, trial[w].share,
                          trial[w].share * (arm.x() * d.y() - arm.y() * d.x())});
      }
    }
    u = v;
  }
}

void PinballInterface::move_to_target() {
  for (std::size_t q = 0; q < n_; ++q) {
    rx_[q] = tx_[q] - ex_[q];
    ry_[q] = ty_[q] - ey_[q];
    rt_[q] = tt_[q] - et_[q];
  }
  for (std::size_t q = 0; q < n_; ++q) {
    ex_[q] += rx_[q];
    ey_[q] += ry_[q];
    et_[q] += rt_[q];
  }
}

void PinballInterface::row_responses() {
  // Per row e the end positions' response to its unit load, sum_g H(., p_g) (w_g dir_e,
  // w_g arm_g x dir_e): the matrix and the update read it (3 n values per row).
  const std::size_t m = rows_.size();
  resp_.assign(m * 3 * n_, 0.0);
  for (std::size_t e = 0; e < m; ++e) {
    const Row& re = rows_[e];
    double* rx_e = &resp_[e * 3 * n_];
    double* ry_e = rx_e + n_;
    double* rt_e = ry_e + n_;
    for (std::size_t g = re.first; g < re.first + re.count; ++g) {
      const Column& col = column(terms_[g].pinball);
      const double fx = terms_[g].share * re.dir.x(), fy = terms_[g].share * re.dir.y();
      const double mz = terms_[g].moment;
      for (std::size_t q = 0; q < n_; ++q) {
        rx_e[q] += col.x[0][q] * fx + col.x[1][q] * fy + col.x[2][q] * mz;
        ry_e[q] += col.y[0][q] * fx + col.y[1][q] * fy + col.y[2][q] * mz;
        rt_e[q] += col.theta[0][q] * fx + col.theta[1][q] * fy + col.theta[2][q] * mz;
      }
    }
  }
}

void PinballInterface::solve_row_loads() {
  const std::size_t m = rows_.size();
  std::vector<double>& b = row_matrix_;
  std::vector<double>& rhs = row_loads_;
  b.assign(m * m, 0.0);
  rhs.assign(m, 0.0);
  for (std::size_t c = 0; c < m; ++c) {
    const Row& rc = rows_[c];
    const Eigen::Vector2d& nc = rc.dir;
    for (std::size_t a = rc.first; a < rc.first + rc.count; ++a) {
      const std::size_t q = terms_[a].pinball;
      const double wq = terms_[a].share;
      rhs[c] += wq * (nc.x() * rx_[q] + nc.y() * ry_[q]);
      for (std::size_t e = 0; e < m; ++e) {
        // Response of q's position to row e's unit load, along n_c.
        const double* rx_e = &resp_[e * 3 * n_];
        b[c * m + e] += wq * (nc.x() * rx_e[q] + nc.y() * rx_e[n_ + q]);
      }
    }
    b[c * m + c] += 1.0 / rc.slope;
  }
  solve_dense(b, rhs, m);
}

void PinballInterface::subtract_row_responses() {
  const std::size_t m = rows_.size();
  const std::vector<double>& z = row_loads_;
  for (std::size_t e = 0; e < m; ++e) {
    const double* rx_e = &resp_[e * 3 * n_];
    const double ze = z[e];
    for (std::size_t q = 0; q < n_; ++q) {
      ex_[q] -= rx_e[q] * ze;
      ey_[q] -= rx_e[n_ + q] * ze;
      et_[q] -= rx_e[2 * n_ + q] * ze;
    }
  }
}

}  // namespace iw
