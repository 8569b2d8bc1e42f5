// The DEM engine's sleep rule (see dem_system.h, SleepParameters; docs/design.md, "Sleeping
// discs"): which discs fall asleep, which wake, and the forces a waking disc takes.
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"
#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace iw {
using namespace dem_detail;

void DemSystem::set_sleep(const SleepParameters& sleep) {
  if (sleep.enabled &&
      !(sleep.speed > 0.0 && sleep.time > 0.0 && sleep.wake_speed >= sleep.speed &&
        std::isfinite(sleep.speed) && std::isfinite(sleep.time) && std::isfinite(sleep.wake_speed)))
    throw InputError("dem: the sleep thresholds must be positive and wake_speed >= speed");
  // Whatever sleeps wakes first, from rest with its full force (as update_sleep wakes a disc).
  waking_.clear();
  for (std::size_t i = 0; i < asleep_.size(); ++i)
    if (asleep_[i] != 0) {
      asleep_[i] = 2;
      waking_.push_back(i);
    }
  wake_marked();
  parameters_.sleep = sleep;
  if (sleep.enabled) {
    asleep_.assign(discs_.size(), 0);
    still_.assign(discs_.size(), 0.0);
  } else {
    asleep_.clear();
    still_.clear();
  }
}

std::size_t DemSystem::sleeping_count() const {
  return static_cast<std::size_t>(std::count_if(asleep_.begin(), asleep_.end(),
                                                [](std::uint8_t a) { return a != 0; }));
}

void DemSystem::wake_marked() {
  // A waking disc starts from rest where it was, with the force of the state it is in: the
  // force evaluation skipped its contacts with other sleepers (waking ones included), so they
  // are added now (at rest the dashpots carry nothing: spring forces, Coulomb-capped). Its next
  // step is then the velocity-Verlet step from rest, with no impulse the frozen state did not
  // hold. Only the waking disc takes them (each waking disc adds its own).
  Discs& d = discs_;
  const double dt = parameters_.dt;
  const std::size_t nm = materials_.size();
  std::sort(waking_.begin(), waking_.end());
  for (std::size_t i : waking_) {
    for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
      const std::uint32_t e = disc_pairs_[q];
      const DiscPair& p = pairs_[e >> 1];
      const std::size_t a = p.i, b = p.j;
      if (asleep_[a] == 0 || asleep_[b] == 0) continue;   // evaluated by compute_forces
      const DiscPairKinematics kin = disc_pair_kinematics(
          {d.x[a], d.y[a]}, {0.0, 0.0}, 0.0, d.radius[a], {d.x[b], d.y[b]}, {0.0, 0.0}, 0.0,
          d.radius[b]);
      if (kin.overlap <= 0.0) continue;
      const Eigen::Vector2d prev = pair_spring_[e >> 1];   // zero when not in contact
      const ContactLaw& pl = pair_laws_[static_cast<std::size_t>(d.material[a]) * nm +
                                     static_cast<std::size_t>(d.material[b])];
      const double k_n = pl.k_n, k_t = pl.k_t;
      const double f_n = k_n * kin.overlap;
      Eigen::Vector2d force = f_n * kin.normal;   // on b
      if (pl.mu > 0.0 || k_t > 0.0) {
        const double m_t = tangential_effective_mass(d.mass[a], d.mass[b], d.radius[a],
                                                     d.radius[b], d.inertia[a], d.inertia[b]);
        force += tangential_force(prev, kin.normal, Eigen::Vector2d::Zero(), dt, k_t,
                                  damping_coefficient(pl.zeta_t, m_t, k_t), pl.mu, f_n)
                     .force;
      }
      const PairTorques tq = contact_torques(kin.normal, d.radius[a], d.radius[b], force);
      if (e & 1u) {
        d.fx[i] += force.x();
        d.fy[i] += force.y();
        d.torque[i] += tq.on_2;
      } else {
        d.fx[i] -= force.x();
        d.fy[i] -= force.y();
        d.torque[i] += tq.on_1;
      }
    }
  }
  for (std::size_t i : waking_) {
    asleep_[i] = 0;
    still_[i] = 0.0;
  }
}

void DemSystem::update_sleep() {
  // Runs after the second kick, on one thread, in disc order (the same bits on any thread
  // count). 1. Wake: every listed neighbour of a fast mover (an awake disc, a pinball, a driven
  // edge's vertex faster than v_w) wakes if asleep, and is not still if awake.
  Discs& d = discs_;
  const SleepParameters& sp = parameters_.sleep;
  const double dt = parameters_.dt;
  const double vw2 = sp.wake_speed * sp.wake_speed, vs2 = sp.speed * sp.speed;
  const std::size_t n = d.size();
  auto fast = [&](double vx, double vy, double w, double r, double limit2) {
    const double rim = w * r;
    return vx * vx + vy * vy >= limit2 || rim * rim >= limit2;
  };
  waking_.clear();
  auto disturb = [&](std::size_t o) {
    if (asleep_[o] == 1) {
      asleep_[o] = 2;
      waking_.push_back(o);
    } else if (asleep_[o] == 0) {
      still_[o] = 0.0;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i] != 0 || !fast(d.vx[i], d.vy[i], d.omega[i], d.radius[i], vw2)) continue;
    for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
      const DiscPair& p = pairs_[disc_pairs_[q] >> 1];
      disturb(p.i == i ? p.j : p.i);
    }
  }
  const Pinballs& pb = pinballs_;
  for (const auto& [i, k] : pin_pairs_)
    if (fast(pb.vx[k], pb.vy[k], pb.omega[k], pb.radius[k], vw2)) disturb(i);
  for (const auto& [i, l] : edge_candidates_) {
    bool moving = false;
    for (const Eigen::Vector2d& v : edges_.velocity[l]) moving |= v.squaredNorm() >= vw2;
    if (moving) disturb(i);
  }
  wake_marked();
  // 3. Fall asleep: still for T_s. Still: the speed and the rim speed below v_s and, under
  // gravity, the net force below half the weight and the net torque's rim acceleration
  // |M| r / I below g/2 (a disc at the top of its flight is slow but not at rest). The kinetic
  // energy left is booked as `slept`.
  const double a2 = parameters_.gravity ? 0.25 * parameters_.gravity->squaredNorm() : kInf;
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i] != 0) continue;
    if (fast(d.vx[i], d.vy[i], d.omega[i], d.radius[i], vs2) ||
        fast(d.fx[i] / d.mass[i], d.fy[i] / d.mass[i], d.torque[i] / d.inertia[i], d.radius[i],
             a2)) {
      still_[i] = 0.0;
      continue;
    }
    still_[i] += dt;
    if (still_[i] < sp.time) continue;
    energy_.slept += 0.5 * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) +
                     0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
    d.vx[i] = d.vy[i] = d.omega[i] = 0.0;
    asleep_[i] = 1;
  }
}

}  // namespace iw
