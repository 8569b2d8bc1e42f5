// The DEM engine's force evaluation (see dem_system.h): the force accumulators, the disc-disc
// pairs of the Verlet list, the disc-polyline contacts (rigid boundaries and FE edges) and
// the pinball-pinball contacts between FE bodies. Every contact goes through one law,
// contact_force() (core/contact/contact_force.h); the disc-pinball contacts are in
// dem_pinballs.cpp.
#include "core/contact/contact_force.h"
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace iw {
using namespace dem_detail;

void DemSystem::compute_forces(bool trial) {
  // The energy of the tangential springs of contacts that ended (booked as friction by
  // account_dissipation); a list rebuild adds that of pairs it drops (a rebuild made by a
  // trial evaluation of this step included).
  released_spring_energy_ = trial ? 0.0 : trial_released_;
  trial_released_ = 0.0;
  timed_into(time_phases_, {&detection_s_}, [&] { refresh_neighbours(); });
  SpringSums springs;
  if (trial) {
    // Only the disc-pinball contacts, into pin_trial_: nothing else is changed (the list
    // refreshed above serves the evaluation that follows).
    trial_released_ = released_spring_energy_;
    released_spring_energy_ = 0.0;
    pinball_contacts(false, springs);
    return;
  }
  records_.clear();
  records_friction_ = records_fixed_ = 0.0;
  pair_records_.clear();
  disc_pair_forces(springs);
  // Disc-polyline contacts: rigid boundaries (at rest) and, in the edge mode, the
  // FE edges of an FE body.
  const std::size_t nb = boundaries_.size();
  polyline_forces(lines_, boundary_candidates_, nullptr, boundary_history_,
                  next_boundary_history_,
                  [&](std::size_t i, const RigidPolyline& line) -> const ContactLaw& {
                    return boundary_laws_[static_cast<std::size_t>(discs_.material[i]) * nb +
                                          static_cast<std::size_t>(line.boundary)];
                  },
                  nullptr, springs);
  edge_forces_.clear();
  polyline_forces(edges_.lines, edge_candidates_, &edges_.velocity, edge_history_,
                  next_edge_history_,
                  [&](std::size_t i, const RigidPolyline& line) -> const ContactLaw& {
                    return surface_law(i, line.boundary);
                  },
                  &edge_forces_, springs);
  pinball_contacts(true, springs);
  if (multi_body_) body_contacts(springs);
  energy_.spring_normal = springs.normal;
  energy_.spring_tangential = springs.tangential;
}

void DemSystem::reset_forces() {
  // The accumulators start from zero, plus the weight under gravity, in one pass over the discs
  // (on threads above kParallelDiscs). "0.0 +" keeps the bits of zeroing and then adding; the
  // threaded pair gather (disc_pair_forces_threaded) starts each disc the same way.
  Discs& d = discs_;
  const std::size_t n = d.size();
  const long nd = static_cast<long>(n);
  if (const std::optional<Eigen::Vector2d> gravity = parameters_.gravity) {
    const Eigen::Vector2d g = *gravity;
    for_range(nd, nd > kParallelDiscs, [&](long k) {
      const std::size_t i = static_cast<std::size_t>(k);
      d.fx[i] = 0.0 + d.mass[i] * g.x();
      d.fy[i] = 0.0 + d.mass[i] * g.y();
      d.torque[i] = 0.0;
    });
  } else {
    for_range(nd, nd > kParallelDiscs, [&](long k) {
      const std::size_t i = static_cast<std::size_t>(k);
      d.fx[i] = d.fy[i] = d.torque[i] = 0.0;
    });
  }
  if (parameters_.air_drag > 0.0) {
    const double c = parameters_.air_drag;
    for (std::size_t i = 0; i < n; ++i) {
      d.fx[i] -= c * d.mass[i] * d.vx[i];
      d.fy[i] -= c * d.mass[i] * d.vy[i];
    }
  }
}

void DemSystem::disc_pair_forces(SpringSums& springs) {
  // Disc-disc contacts from the NBS grid. The listed pairs are cut into chunks of kChunk, a
  // split fixed by the list and not by the threads; each chunk reads and writes the tangential
  // springs of its own pairs in place (pair_spring_, in list order), and sums its own energy
  // terms, and the chunks are joined in order. On one thread (or one chunk) each contact adds
  // its force to its two discs at once, in pair order; on threads each chunk writes its pairs'
  // forces to pair_force_ and then each disc gathers its pairs' forces in pair order, the same
  // additions in the same order. Either way the result is the same bits.
  Discs& d = discs_;
  const std::size_t n_pairs = pairs_.size();
  const std::size_t n_chunks = (n_pairs + kChunk - 1) / kChunk;
  const bool threaded = n_chunks > 1 && thread_count() > 1;
  // On threads without air drag the accumulators start in the per-disc gather (the same
  // values, one parallel loop fewer).
  const bool fold_reset = threaded && !(parameters_.air_drag > 0.0);
  if (!fold_reset) reset_forces();
  if (chunks_.size() < n_chunks) chunks_.resize(n_chunks);
  record_groups_.clear();
  if (!threaded) {
    std::size_t from = 0;
    for (std::size_t c = 0; c < n_chunks; ++c) {
      pair_chunk(c, chunks_[c], [&](std::size_t p, const ContactForce& f, const PairRecord& rec) {
        const std::size_t i = pairs_[p].i, j = pairs_[p].j;
        d.fx[j] += f.force.x();
        d.fy[j] += f.force.y();
        d.torque[j] += f.torque_2;
        d.fx[i] -= f.force.x();
        d.fy[i] -= f.force.y();
        d.torque[i] += f.torque_1;
        pair_records_.push_back(rec);
      });
      record_groups_.push_back({from, pair_records_.size()});
      from = pair_records_.size();
    }
  } else {
    disc_pair_forces_threaded(n_chunks, fold_reset);
  }
  pair_contacts_ = 0;
  for (std::size_t c = 0; c < n_chunks; ++c) {
    springs.normal += chunks_[c].spring_normal;
    springs.tangential += chunks_[c].spring_tangential;
    released_spring_energy_ += chunks_[c].released;
    pair_contacts_ += chunks_[c].contacts;
  }
  records_threaded_ = threaded;
}

void DemSystem::disc_pair_forces_threaded(std::size_t n_chunks, bool fold_reset) {
  Discs& d = discs_;
  const std::size_t n_pairs = pairs_.size();
  const std::optional<Eigen::Vector2d> gravity = parameters_.gravity;
  pair_force_.resize(n_pairs);
  const long chunks = static_cast<long>(n_chunks);
  const long nd = static_cast<long>(d.size());
  // One parallel region: the chunks, then the per-disc gather.
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (long c = 0; c < chunks; ++c) {
      PairChunk& out = chunks_[static_cast<std::size_t>(c)];
      out.records.clear();
      // Pairs apart (or both asleep) get a zero force, so that the gather below adds every
      // listed pair without a branch: adding +0 leaves a sum as it is (it is never -0: it
      // starts at +0 or a weight, and exact cancellation gives +0), so the bits are those of
      // the one-thread path, which skips them.
      const std::size_t p0 = static_cast<std::size_t>(c) * kChunk;
      const std::size_t p1 = std::min(p0 + kChunk, n_pairs);
      std::size_t zeroed = p0;   // pairs [p0, zeroed) written
      pair_chunk(static_cast<std::size_t>(c), out,
                 [&](std::size_t p, const ContactForce& f, const PairRecord& rec) {
                   std::fill(pair_force_.begin() + static_cast<std::ptrdiff_t>(zeroed),
                             pair_force_.begin() + static_cast<std::ptrdiff_t>(p), PairForce{});
                   pair_force_[p] = {f.force.x(), f.force.y(), {f.torque_1, f.torque_2}};
                   zeroed = p + 1;
                   out.records.push_back(rec);
                 });
      std::fill(pair_force_.begin() + static_cast<std::ptrdiff_t>(zeroed),
                pair_force_.begin() + static_cast<std::ptrdiff_t>(p1), PairForce{});
    }
    // Each disc gathers its pairs' forces (disc_pairs_: pair index x 2, + 1 where it is j):
    // + the force where it is j, - where it is i (x + (-1) f is x - f exactly).
#pragma omp for schedule(static)
    for (long k = 0; k < nd; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      double fx, fy, t;
      if (!fold_reset) {
        fx = d.fx[i];
        fy = d.fy[i];
        t = d.torque[i];
      } else if (gravity) {   // as reset_forces() sets them
        fx = 0.0 + d.mass[i] * gravity->x();
        fy = 0.0 + d.mass[i] * gravity->y();
        t = 0.0;
      } else {
        fx = fy = t = 0.0;
      }
      for (std::uint32_t q = disc_pairs_start_[i]; q < disc_pairs_start_[i + 1]; ++q) {
        const std::uint32_t e = disc_pairs_[q];
        const PairForce& pf = pair_force_[e >> 1];
        const double sign = 2.0 * static_cast<double>(e & 1u) - 1.0;
        fx += sign * pf.fx;
        fy += sign * pf.fy;
        t += pf.torque[e & 1u];
      }
      d.fx[i] = fx;
      d.fy[i] = fy;
      d.torque[i] = t;
    }
  }   // omp parallel
}

template <class Emit>
[[gnu::always_inline]] inline void DemSystem::pair_chunk(std::size_t c, PairChunk& out,
                                                         Emit&& emit) {
  // `emit(p, force, record)` takes each contact evaluated. A pair of two sleeping discs is not
  // evaluated: its spring stays as it is.
  const Discs& d = discs_;
  const std::size_t n = d.size();
  const std::size_t nm = materials_.size();
  const double dt = parameters_.dt;
  const bool sleep_on = !asleep_.empty();
  Eigen::Vector2d* const spring = pair_spring_.data();
  std::uint8_t* const touching = pair_touching_.data();
  // Sums in locals (registers across the loop), stored at the end.
  double s_normal = 0.0, s_tangential = 0.0, released = 0.0, friction = 0.0, fixed = 0.0;
  std::size_t contacts = 0;
  const std::size_t p0 = c * kChunk, p1 = std::min(p0 + kChunk, pairs_.size());
  auto law_of_pair = [&](std::size_t p) -> const ContactLaw& {
    return pair_laws_[static_cast<std::size_t>(d.material[pairs_[p].i]) * nm +
                      static_cast<std::size_t>(d.material[pairs_[p].j])];
  };
  // A contact that ended takes its tangential spring energy with it: released by sliding as
  // the normal force (and so the Coulomb cap) went to zero.
  auto end_contact = [&](std::size_t p) {
    if (touching[p] == 0) return;   // its spring is zero
    released += 0.5 * law_of_pair(p).k_t * spring[p].squaredNorm();
    spring[p].setZero();
    touching[p] = 0;
  };
  std::size_t fetched = 0;   // disc arrays asked for up to disc fetched + kFetchAhead
  for (std::size_t p = p0; p < p1; ++p) {
    const std::size_t i = pairs_[p].i, j = pairs_[p].j;
    if (i >= fetched) {   // once per half cache line of doubles
      const std::size_t f = std::min(i + kFetchAhead, n - 1);
      prefetch_at<0>(f, d.x, d.y, d.vx, d.vy, d.omega, d.radius, d.mass, d.inertia, d.material);
      prefetch_at<1>(f, d.fx, d.fy, d.torque);
      fetched = i + 4;
    }
    // Most listed pairs of a settled pile are in contact, but not all (the list has a skin):
    // reject on the squared distance before any square root.
    const double dx = d.x[j] - d.x[i], dy = d.y[j] - d.y[i], reach = d.radius[i] + d.radius[j];
    if (dx * dx + dy * dy >= reach * reach) {
      end_contact(p);
      continue;
    }
    if (sleep_on && asleep_[i] != 0 && asleep_[j] != 0) {
      // Both frozen: the spring energies stay in the ledger, the spring as it is.
      const double overlap = reach - std::sqrt(dx * dx + dy * dy);
      if (overlap <= 0.0) {
        end_contact(p);
        continue;
      }
      const ContactLaw& frozen = law_of_pair(p);
      s_normal += 0.5 * frozen.k_n * overlap * overlap;
      s_tangential += 0.5 * frozen.k_t * spring[p].squaredNorm();
      touching[p] = 1;
      ++contacts;
      continue;
    }
    ContactState cs;
    cs.kin = disc_pair_kinematics({d.x[i], d.y[i]}, {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i],
                                  {d.x[j], d.y[j]}, {d.vx[j], d.vy[j]}, d.omega[j], d.radius[j]);
    if (cs.kin.overlap <= 0.0) {
      end_contact(p);
      continue;
    }
    cs.spring_prev = spring[p];   // zero for a new contact
    cs.m_eff = effective_mass(d.mass[i], d.mass[j]);
    cs.m_t = tangential_effective_mass(d.mass[i], d.mass[j], d.radius[i], d.radius[j],
                                       d.inertia[i], d.inertia[j]);
    cs.i_eff = d.inertia[i] * d.inertia[j] / (d.inertia[i] + d.inertia[j]);
    cs.r1 = d.radius[i];
    cs.r2 = d.radius[j];
    cs.omega_rel = d.omega[j] - d.omega[i];
    const ContactForce f = contact_force(pair_laws_[static_cast<std::size_t>(d.material[i]) * nm +
                                                    static_cast<std::size_t>(d.material[j])],
                                         cs, dt);
    s_normal += f.spring_normal;
    s_tangential += f.spring_tangential;
    friction += f.friction;
    fixed += f.tangential_fixed;
    spring[p] = f.spring;
    touching[p] = 1;
    ++contacts;
    emit(p, f,
         PairRecord{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), cs.kin.normal.x(),
                    cs.kin.normal.y(), f.damping_normal, f.tangential_force.x(),
                    f.tangential_force.y(), f.rolling_torque});
  }
  out.spring_normal = s_normal;
  out.spring_tangential = s_tangential;
  out.released = released;
  out.friction = friction;
  out.tangential_fixed = fixed;
  out.contacts = contacts;
}

DemSystem::ContactRecord DemSystem::surface_record(std::size_t i, const ContactState& c,
                                                   const ContactForce& f) {
  ContactRecord rec;
  rec.i = i;
  rec.j = kNoDisc;
  rec.normal = c.kin.normal;
  rec.r1 = c.r1;
  rec.r2 = c.r2;
  rec.damping_normal = f.damping_normal;
  rec.tangential_force = f.tangential_force;
  rec.rolling_torque = f.rolling_torque;
  rec.force = f.force;
  return rec;
}

template <class LawOf>
void DemSystem::polyline_forces(const std::vector<RigidPolyline>& lines,
                                const std::vector<std::pair<std::size_t, std::size_t>>& candidates,
                                const std::vector<std::vector<Eigen::Vector2d>>* velocity,
                                std::vector<History>& history, std::vector<History>& next_history,
                                LawOf&& law_of, std::vector<EdgeForce>* forces,
                                SpringSums& springs) {
  // Each vertex of an FE edge has its velocity, interpolated along a segment. The surface is
  // far heavier than a rock, so the dashpots are sized on the rock's mass.
  Discs& d = discs_;
  const double dt = parameters_.dt;
  next_history.clear();
  // Contact history: the previous step's list is sorted by key and the loop meets its keys in
  // ascending order (HistoryWalk). A key is (disc, line, segment): the disc and the line give
  // the law and its stiffness.
  auto k_t_of = [&](std::uint64_t key) {
    return law_of(static_cast<std::size_t>(key >> 32),
                  lines[static_cast<std::size_t>((key >> 20) & 0xfffu)])
        .k_t;
  };
  HistoryWalk walk(history, k_t_of, released_spring_energy_);
  for (const auto& [i, l] : candidates) {
    const RigidPolyline& line = lines[l];
    const Eigen::Vector2d c(d.x[i], d.y[i]);
    boundary_contacts_.clear();
    polyline_contacts(line, c, d.radius[i], boundary_contacts_);
    for (const auto& bc : boundary_contacts_) {
      double s = 0.0;
      Eigen::Vector2d v_surface = Eigen::Vector2d::Zero();
      if (velocity) {
        const Eigen::Vector2d a = line.a(bc.segment), b = line.b(bc.segment);
        s = std::clamp((bc.point - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        const std::size_t va = static_cast<std::size_t>(bc.segment);
        const std::size_t vb = (va + 1) % line.points.size();
        v_surface = (1.0 - s) * (*velocity)[l][va] + s * (*velocity)[l][vb];
      }
      ContactState cs;
      cs.kin = disc_pair_kinematics(bc.point, v_surface, 0.0, 0.0, c, {d.vx[i], d.vy[i]},
                                    d.omega[i], d.radius[i]);
      if (cs.kin.overlap <= 0.0) continue;
      const std::uint64_t key = boundary_key(i, static_cast<int>(l), bc.segment);
      cs.spring_prev = walk.spring_of(key);
      cs.m_eff = d.mass[i];
      cs.m_t = tangential_effective_mass(kInf, d.mass[i], 0.0, d.radius[i], kInf, d.inertia[i]);
      cs.r2 = d.radius[i];
      cs.i_eff = d.inertia[i];
      cs.omega_rel = d.omega[i];
      cs.surface = true;
      const ContactForce f = contact_force(law_of(i, line), cs, dt);
      springs.normal += f.spring_normal;
      springs.tangential += f.spring_tangential;
      records_friction_ += f.friction;
      records_fixed_ += f.tangential_fixed;
      records_.push_back(surface_record(i, cs, f));
      d.fx[i] += f.force.x();
      d.fy[i] += f.force.y();
      d.torque[i] += f.torque_2;
      if (forces) {
        ContactRecord& rec = records_.back();
        rec.driven = true;
        rec.surface_velocity = v_surface;
        forces->push_back({l, bc.segment, s, bc.point, -f.force});
      }
      next_history.push_back({key, f.spring});
    }
  }
  walk.finish();
  std::swap(history, next_history);
}

void DemSystem::body_contacts(SpringSums& springs) {
  // Pinball-pinball contacts between two FE bodies: both pinballs are driven, no disc takes a
  // force; each pinball's force and moment about its centre go to its body. (A function of its
  // own: inlined into compute_forces it made the compiler stop inlining the disc-disc laws,
  // 40 % slower on a pile.)
  const double dt = parameters_.dt;
  next_pin_pin_history_.clear();
  const Pinballs& pb = pinballs_;
  const std::size_t nbody = surfaces_.size();
  // A key is (pinball, pinball): their bodies give the law and its stiffness.
  auto law_of_pins = [&](std::size_t a, std::size_t b) -> const ContactLaw& {
    return body_pair_laws_[static_cast<std::size_t>(pb.body[a]) * nbody +
                           static_cast<std::size_t>(pb.body[b])];
  };
  auto k_t_of = [&](std::uint64_t key) {
    return law_of_pins(static_cast<std::size_t>(key >> 32), key & 0xffffffffu).k_t;
  };
  HistoryWalk walk(pin_pin_history_, k_t_of, released_spring_energy_);
  for (const auto& [a, b] : pin_pin_pairs_) {
    const double dx = pb.x[b] - pb.x[a], dy = pb.y[b] - pb.y[a], reach = pb.radius[a] + pb.radius[b];
    if (dx * dx + dy * dy >= reach * reach) continue;
    ContactState cs;
    cs.kin = disc_pair_kinematics({pb.x[a], pb.y[a]}, {pb.vx[a], pb.vy[a]}, pb.omega[a],
                                  pb.radius[a], {pb.x[b], pb.y[b]}, {pb.vx[b], pb.vy[b]},
                                  pb.omega[b], pb.radius[b]);
    if (cs.kin.overlap <= 0.0) continue;
    const std::uint64_t key = pair_key(a, b);
    cs.spring_prev = walk.spring_of(key);
    // The pinballs' spin is their elements' rigid rotation, not a degree of freedom of its own:
    // the dashpots see the two masses behind them as translating, and no rolling resistance
    // acts (the laws have none).
    cs.m_eff = cs.m_t = effective_mass(pinball_mass_[a], pinball_mass_[b]);
    cs.r1 = pb.radius[a];
    cs.r2 = pb.radius[b];
    const ContactForce f = contact_force(law_of_pins(a, b), cs, dt);
    springs.normal += f.spring_normal;
    springs.tangential += f.spring_tangential;
    records_friction_ += f.friction;
    records_fixed_ += f.tangential_fixed;
    ContactRecord rec = surface_record(a, cs, f);
    rec.j = b;
    rec.both_driven = true;
    const Eigen::Vector2d arm_a = rec.r1 * cs.kin.normal, arm_b = -rec.r2 * cs.kin.normal;
    rec.surface_velocity = Eigen::Vector2d(pb.vx[b] - pb.omega[b] * arm_b.y(),
                                           pb.vy[b] + pb.omega[b] * arm_b.x()) -
                           Eigen::Vector2d(pb.vx[a] - pb.omega[a] * arm_a.y(),
                                           pb.vy[a] + pb.omega[a] * arm_a.x());
    records_.push_back(rec);
    const PairTorques tq = contact_torques(cs.kin.normal, rec.r1, rec.r2, f.force);
    pinball_forces_.push_back({a, Eigen::Vector2d(pb.x[a], pb.y[a]) + arm_a, -f.force, tq.on_1});
    pinball_forces_.push_back({b, Eigen::Vector2d(pb.x[b], pb.y[b]) + arm_b, f.force, tq.on_2});
    next_pin_pin_history_.push_back({key, f.spring});
  }
  walk.finish();
  std::swap(pin_pin_history_, next_pin_pin_history_);
}

}  // namespace iw
