// The DEM engine (see dem_system.h): construction and its checks, the contact laws of each
// kind of contact, the critical step, the step itself and the removal of discs that leave the
// domain. The other parts of the class: dem_forces.cpp (the force evaluation),
// dem_pinballs.cpp (disc-pinball contacts), dem_neighbours.cpp (the Verlet list), dem_sleep.cpp
// (the sleep rule), dem_ledger.cpp (the energy ledger), dem_state.cpp (checkpoints).
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"
#include "core/contact/contact_laws.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace iw {
using namespace dem_detail;

DemSystem::DemSystem(Discs discs, std::vector<ContactProperties> materials,
                     std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
                     DemParameters parameters)
    : DemSystem(std::move(discs), std::move(materials), std::move(lines), std::move(boundaries),
                parameters, FeContacts{}) {}

DemSystem::DemSystem(Discs discs, std::vector<ContactProperties> materials,
                     std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
                     DemParameters parameters, FeContacts fe)
    : discs_(std::move(discs)), materials_(std::move(materials)), lines_(std::move(lines)),
      boundaries_(std::move(boundaries)), parameters_(parameters),
      pinballs_(std::move(fe.pinballs)), surfaces_(std::move(fe.surfaces)),
      pinball_mass_(std::move(fe.pinball_mass)), edges_(std::move(fe.edges)) {
  const std::size_t n = discs_.size();
  ids_.resize(n);
  for (std::size_t i = 0; i < n; ++i) ids_[i] = static_cast<int>(i);
  check_inputs();
  const std::size_t nm = materials_.size(), nb = boundaries_.size();
  pair_laws_.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b)
      pair_laws_[a * nm + b] = law_for_pair(static_cast<int>(a), static_cast<int>(b));
  boundary_laws_.resize(nm * nb);
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nb; ++b)
      boundary_laws_[a * nb + b] = law_for_boundary(static_cast<int>(a), static_cast<int>(b));
  check_fe_contacts();
  build_surface_laws();
  // The effects the laws call for (rolling resistance is never applied between two bodies).
  auto note_effects = [&](const std::vector<ContactLaw>& laws, bool rolling) {
    for (const auto& l : laws) {
      friction_on_ |= l.mu > 0.0;
      rolling_on_ |= rolling && l.rolling_resistance > 0.0;
    }
  };
  note_effects(pair_laws_, true);
  note_effects(boundary_laws_, true);
  if (pinballs_.size() > 0 || edges_.size() > 0) note_effects(surface_laws_, true);
  note_effects(body_pair_laws_, false);
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : discs_.radius) {
    r_max_ = std::max(r_max_, r);
    r_min = std::min(r_min, r);
  }
  if (n == 0 && multi_body_)
    for (double r : pinballs_.radius) r_min = std::min(r_min, r);
  skin_ = n > 0 || multi_body_ ? 0.25 * r_min : 0.0;
  set_sleep(parameters_.sleep);

  check_initial_overlaps();

  compute_forces();
  energy_.damping_normal = energy_.damping_tangential = energy_.friction = 0.0;
  energy_.rolling = energy_.drag = 0.0;
  update_energy_after_step();
  initial_energy_ = energy_.total();
  // Scale of the balance error: the largest energy in motion seen so far, but never below the
  // work of lifting every disc by its radius, so that a scene starting at rest is not judged by
  // round-off against nothing.
  double lift = 0.0;
  if (parameters_.gravity)
    for (std::size_t i = 0; i < n; ++i) lift += discs_.mass[i] * parameters_.gravity->norm() * discs_.radius[i];
  energy_scale_ = std::max(lift, energy_.kinetic + energy_.spring_normal + energy_.spring_tangential);
}

void DemSystem::check_inputs() const {
  if (!(parameters_.dt > 0.0)) throw InputError("dem: dt must be > 0");
  const std::size_t nm = materials_.size(), nb = boundaries_.size();
  for (int m : discs_.material)
    if (m < 0 || static_cast<std::size_t>(m) >= nm)
      throw InputError("dem: a disc refers to material " + std::to_string(m) + " of " +
                       std::to_string(nm));
  for (const auto& line : lines_)
    if (line.boundary < 0 || static_cast<std::size_t>(line.boundary) >= nb)
      throw InputError("dem: a polyline refers to boundary " + std::to_string(line.boundary));
  // The stiffness of each contact kind, where given, for every kind and positive.
  auto check_table = [](const std::vector<double>& table, std::size_t size, const char* what) {
    if (table.empty()) return;
    if (table.size() != size)
      throw InputError(std::string("dem: ") + what + " stiffness table has " +
                       std::to_string(table.size()) + " entries for " + std::to_string(size) +
                       " contact kinds");
    for (double k : table)
      if (!(k > 0.0)) throw InputError(std::string("dem: a ") + what + " stiffness must be > 0");
  };
  check_table(parameters_.pair_stiffness, nm * nm, "rock-rock");
  check_table(parameters_.boundary_stiffness, nm * nb, "rock-boundary");
  check_table(parameters_.surface_stiffness, nm * surfaces_.size(), "rock-FE body");
}

void DemSystem::check_fe_contacts() {
  const std::size_t np = pinballs_.size();
  for (auto* v : {&pinballs_.y, &pinballs_.vx, &pinballs_.vy, &pinballs_.omega, &pinballs_.radius})
    if (v->size() != np) throw InputError("dem: the pinball arrays differ in length");
  if (pinballs_.body.size() != np) throw InputError("dem: the pinball arrays differ in length");
  if (pinballs_.polyline()) {
    if (pinballs_.face_ny.size() != np || pinballs_.face_nx.size() != np ||
        pinballs_.left.size() != np || pinballs_.right.size() != np ||
        pinballs_.flat_joint.size() != np)
      throw InputError("dem: the pinball face arrays differ in length");
    for (std::size_t k = 0; k < np; ++k)
      for (int j : {pinballs_.left[k], pinballs_.right[k]})
        if (j >= static_cast<int>(np))
          throw InputError("dem: a pinball's neighbour is out of range");
    for (std::size_t k = 0; k < np; ++k)
      if (((pinballs_.flat_joint[k] & 1) && pinballs_.left[k] < 0) ||
          ((pinballs_.flat_joint[k] & 2) && pinballs_.right[k] < 0))
        throw InputError("dem: a pinball's flat joint has no neighbour");
    for (std::size_t k = 0; k < np; ++k) {
      const int left = pinballs_.left[k], right = pinballs_.right[k];
      if ((left >= 0 && pinballs_.right[static_cast<std::size_t>(left)] != static_cast<int>(k)) ||
          (right >= 0 && pinballs_.left[static_cast<std::size_t>(right)] != static_cast<int>(k)))
        throw InputError("dem: pinball " + std::to_string(k) +
                         "'s neighbours do not name it back (the polyline needs closed chains)");
    }
    // The grid finds a disc touching a segment through the segment's start pinball: its reach
    // is the farther end of its segments (2 % over, for the body's deformation).
    pin_reach_.assign(np, 0.0);
    for (std::size_t k = 0; k < np; ++k)
      for (int seg : {static_cast<int>(2 * k), static_cast<int>(2 * k + 1)}) {
        Eigen::Vector2d a, b;
        std::size_t pa = 0, pb = 0;
        if (!pin_segment(seg, a, b, pa, pb)) continue;
        const Eigen::Vector2d c(pinballs_.x[k], pinballs_.y[k]);
        pin_reach_[k] = std::max({pin_reach_[k], 1.02 * (a - c).norm(), 1.02 * (b - c).norm()});
      }
  }
  for (std::size_t k = 0; k < np; ++k) {
    if (pinballs_.body[k] < 0 || static_cast<std::size_t>(pinballs_.body[k]) >= surfaces_.size())
      throw InputError("dem: a pinball refers to FE body " + std::to_string(pinballs_.body[k]) +
                       " of " + std::to_string(surfaces_.size()));
    if (!(pinballs_.radius[k] > 0.0)) throw InputError("dem: a pinball radius must be > 0");
  }
  if (edges_.velocity.size() != edges_.lines.size())
    throw InputError("dem: FE edges need one velocity list per line");
  for (std::size_t l = 0; l < edges_.size(); ++l) {
    if (edges_.velocity[l].size() != edges_.lines[l].points.size())
      throw InputError("dem: an FE edge needs one velocity per vertex");
    if (edges_.lines[l].boundary < 0 ||
        static_cast<std::size_t>(edges_.lines[l].boundary) >= surfaces_.size())
      throw InputError("dem: an FE edge refers to FE body " +
                       std::to_string(edges_.lines[l].boundary));
  }
}

void DemSystem::build_surface_laws() {
  const std::size_t nm = materials_.size(), np = pinballs_.size();
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < surfaces_.size(); ++b)
      surface_laws_.push_back(law_of_surface(
          surfaces_[b], kind_stiffness(parameters_.surface_stiffness, a * surfaces_.size() + b)));
  for (std::size_t k = 1; k < np && !multi_body_; ++k) multi_body_ = pinballs_.body[k] != pinballs_.body[0];
  if (multi_body_) {
    if (pinball_mass_.size() != np)
      throw InputError("dem: pinballs of several FE bodies need the mass behind each pinball");
    for (double m : pinball_mass_)
      if (!(m > 0.0)) throw InputError("dem: the mass behind a pinball must be > 0");
    // Two surfaces combine as two rock materials do (law_for_pair); no rolling resistance.
    const std::size_t nbody = surfaces_.size();
    body_pair_laws_.resize(nbody * nbody);
    for (std::size_t a = 0; a < nbody; ++a)
      for (std::size_t b = 0; b < nbody; ++b) {
        const ContactProperties& pa = surfaces_[a];
        const ContactProperties& pb = surfaces_[b];
        body_pair_laws_[a * nbody + b] = with_stiffness(
            {clipped_damping_ratio_for_restitution(
                 std::sqrt(pa.e_n * pb.e_n)),
             damping_ratio_from_restitution(
                 std::sqrt(pa.e_t * pb.e_t)),
             std::min(pa.mu, pb.mu), 0.0, 0.0, 0.0, false, {}},
            parameters_.normal_stiffness,
            pa.R_t > 0.0 && pb.R_t > 0.0
                ? std::sqrt(pa.R_t * pb.R_t)
                : 0.0);
      }
  }
}

void DemSystem::check_initial_overlaps() {
  // Initial overlaps are an input error: a spring loaded at t = 0 releases energy the scene
  // never meant to put in.
  const std::size_t n = discs_.size();
  find_neighbours(0.0);
  std::ostringstream msg;
  int reported = 0, total = 0;
  for (const auto& p : pairs_) {
    const double d = std::hypot(discs_.x[p.j] - discs_.x[p.i], discs_.y[p.j] - discs_.y[p.i]);
    const double overlap = discs_.radius[p.i] + discs_.radius[p.j] - d;
    if (overlap <= 1e-9 * std::min(discs_.radius[p.i], discs_.radius[p.j])) continue;
    ++total;
    if (reported++ < 5)
      msg << " discs " << p.i << " and " << p.j << " overlap by " << overlap << " m;";
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t l = 0; l < lines_.size(); ++l) {
      boundary_contacts_.clear();
      polyline_contacts(lines_[l], {discs_.x[i], discs_.y[i]}, discs_.radius[i], boundary_contacts_);
      for (const auto& c : boundary_contacts_) {
        if (c.overlap <= 1e-9 * discs_.radius[i]) continue;
        ++total;
        if (reported++ < 5)
          msg << " disc " << i << " overlaps boundary " << lines_[l].boundary << " by "
              << c.overlap << " m;";
      }
    }
  for (std::size_t l = 0; l < edges_.size(); ++l)
    for (std::size_t i = 0; i < n; ++i) {
      boundary_contacts_.clear();
      polyline_contacts(edges_.lines[l], {discs_.x[i], discs_.y[i]}, discs_.radius[i],
                        boundary_contacts_);
      const bool inside = inside_closed_polyline(edges_.lines[l], {discs_.x[i], discs_.y[i]});
      if (boundary_contacts_.empty() && !inside) continue;
      ++total;
      if (reported++ < 5)
        msg << " disc " << i << (inside ? " starts inside" : " overlaps") << " FE body "
            << edges_.lines[l].boundary << ";";
    }
  for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
    const std::size_t i = pin_pairs_[q0].i;
    std::size_t q1 = q0 + 1;
    while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == i) ++q1;
    const Eigen::Vector2d c(discs_.x[i], discs_.y[i]);
    auto report = [&](std::size_t k, double by) {
      ++total;
      if (reported++ < 5)
        msg << " disc " << i << " overlaps FE body " << pinballs_.body[k] << " (pinball " << k
            << ") by " << by << " m;";
    };
    if (pinballs_.polyline()) {
      pin_found_.clear();
      pin_polyline_contacts(i, q0, q1, pin_found_);
      for (const BoundaryContact& bc : pin_found_)
        if (bc.overlap > 1e-9 * discs_.radius[i])
          report(static_cast<std::size_t>(bc.segment / 2), bc.overlap);
    } else {
      for (std::size_t q = q0; q < q1; ++q) {
        const std::size_t k = pin_pairs_[q].j;
        const double gap = (c - Eigen::Vector2d(pinballs_.x[k], pinballs_.y[k])).norm() -
                           discs_.radius[i] - pinballs_.radius[k];
        if (gap < -1e-9 * discs_.radius[i]) report(k, -gap);
      }
    }
    q0 = q1;
  }
  for (const auto& [a, b] : pin_pin_pairs_) {
    const double gap = std::hypot(pinballs_.x[a] - pinballs_.x[b], pinballs_.y[a] - pinballs_.y[b]) -
                       pinballs_.radius[a] - pinballs_.radius[b];
    if (gap >= -1e-9 * std::min(pinballs_.radius[a], pinballs_.radius[b])) continue;
    ++total;
    if (reported++ < 5)
      msg << " FE bodies " << pinballs_.body[a] << " and " << pinballs_.body[b]
          << " overlap (pinballs " << a << " and " << b << ", by " << -gap << " m);";
  }
  if (total > 0)
    throw InputError("dem: " + std::to_string(total) +
                     " initial overlaps (discs must start apart and clear of the boundaries):" +
                     msg.str() + " move or shrink the discs");

}

ContactLaw DemSystem::law_for_pair(int a, int b) const {
  const ContactProperties& pa = materials_[static_cast<std::size_t>(a)];
  const ContactProperties& pb = materials_[static_cast<std::size_t>(b)];
  const double e_n = std::sqrt(pa.e_n * pb.e_n);
  const double e_t = std::sqrt(pa.e_t * pb.e_t);
  // R_t where both materials give it (their geometric mean), else e_t's dashpot.
  const bool r_t = pa.R_t > 0.0 && pb.R_t > 0.0;
  return with_stiffness({clipped_damping_ratio_for_restitution(e_n),
                         damping_ratio_from_restitution(e_t), std::min(pa.mu, pb.mu),
                         std::min(pa.rolling_resistance, pb.rolling_resistance), 0.0, 0.0, true,
                         discrete_damping_for_restitution(e_n)},
                        kind_stiffness(parameters_.pair_stiffness,
                                       static_cast<std::size_t>(a) * materials_.size() +
                                           static_cast<std::size_t>(b)),
                        r_t ? std::sqrt(pa.R_t * pb.R_t)
                            : 0.0);
}

double DemSystem::kind_stiffness(const std::vector<double>& table, std::size_t index) const {
  return table.empty() ? parameters_.normal_stiffness : table.at(index);
}

ContactLaw DemSystem::with_stiffness(ContactLaw law, double k_n, double r_t) const {
  law.k_n = k_n;
  // k_t in the scene's ratio to k_n (bit for bit the scene's k_t where k_n is the scene's).
  law.k_t = k_n == parameters_.normal_stiffness
                ? parameters_.tangential_stiffness
                : k_n * (parameters_.tangential_stiffness / parameters_.normal_stiffness);
  if (r_t > 0.0) {
    // The practitioners' R_t (docs/design.md, "Tangential restitution R_t"): an undamped
    // tangential spring whose stiffness returns R_t over the normal contact's duration.
    law.k_t = law.k_n * tangential_stiffness_ratio_for_restitution(r_t, law.zeta_n);
    law.zeta_t = 0.0;
  }
  return law;
}

ContactLaw DemSystem::law_for_boundary(int a, int b) const {
  // Against a boundary the boundary's own properties govern (it is the surface the rock meets);
  // the stiffness is the pair's.
  return law_of_surface(boundaries_[static_cast<std::size_t>(b)],
                        kind_stiffness(parameters_.boundary_stiffness,
                                       static_cast<std::size_t>(a) * boundaries_.size() +
                                           static_cast<std::size_t>(b)));
}

ContactLaw DemSystem::law_of_surface(const ContactProperties& pb, double k_n) const {
  return with_stiffness({clipped_damping_ratio_for_restitution(pb.e_n),
                         damping_ratio_from_restitution(pb.e_t), pb.mu,
                         pb.rolling_resistance, 0.0, 0.0, true,
                         discrete_damping_for_restitution(pb.e_n)},
                        k_n, pb.R_t);
}

double DemSystem::critical_time_step(const Discs& discs,
                                     const std::vector<ContactProperties>& materials,
                                     const std::vector<ContactProperties>& boundaries,
                                     bool has_boundaries, double k_n, double k_t,
                                     const std::vector<ContactProperties>& surfaces,
                                     double node_mass) {
  if (discs.size() == 0) return kInf;
  const double m_min = *std::min_element(discs.mass.begin(), discs.mass.end());
  double zn_pair = 0.0, zt_pair = 0.0, zn_boundary = 0.0, zt_boundary = 0.0;
  for (const auto& a : materials)
    for (const auto& b : materials) {
      zn_pair = std::max(zn_pair, clipped_damping_ratio_for_restitution(
                                      std::sqrt(a.e_n * b.e_n)));
      zt_pair = std::max(zt_pair, damping_ratio_from_restitution(std::sqrt(
                                      a.e_t * b.e_t)));
    }
  for (const auto& b : boundaries) {
    zn_boundary = std::max(zn_boundary, clipped_damping_ratio_for_restitution(b.e_n));
    zt_boundary = std::max(zt_boundary, damping_ratio_from_restitution(b.e_t));
  }
  double dt = kInf;
  // Two of the lightest discs: m_eff = m/2, tangential m_t = m_eff/3 (solid discs).
  if (discs.size() > 1) {
    dt = std::min(dt, iw::critical_time_step(k_n, 0.5 * m_min, zn_pair));
    dt = std::min(dt, iw::critical_time_step(k_t, 0.5 * m_min / 3.0, zt_pair));
  }
  if (has_boundaries) {
    dt = std::min(dt, iw::critical_time_step(k_n, m_min, zn_boundary));
    dt = std::min(dt, iw::critical_time_step(k_t, m_min / 3.0, zt_boundary));
  }
  const double m_surface = node_mass > 0.0 ? m_min * node_mass / (m_min + node_mass) : m_min;
  for (const auto& s : surfaces) {
    dt = std::min(dt, iw::critical_time_step(
                          k_n, m_surface, clipped_damping_ratio_for_restitution(s.e_n)));
    dt = std::min(dt, iw::critical_time_step(k_t, m_surface / 3.0,
                                             damping_ratio_from_restitution(s.e_t)));
  }
  return dt;
}

void DemSystem::remove_escaped() {
  Discs& d = discs_;
  const auto& box = parameters_.domain;
  std::vector<std::size_t> gone;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (outside_domain(box, d.x[i], d.y[i])) gone.push_back(i);
  if (gone.empty()) return;
  neighbours_stale_ = true;   // indices change
  // The disc-disc springs by key, renamed below and placed in the list at its rebuild.
  if (!history_keyed_) {
    keyed_pair_history(pair_history_);
    history_keyed_ = true;
  }
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  // Remove from the highest index down, moving the last disc into the hole; rename its
  // history entries and drop those of the removed disc.
  for (auto it = gone.rbegin(); it != gone.rend(); ++it) {
    const std::size_t i = *it, last = d.size() - 1;
    // The disc leaves between two ledger updates: take out exactly the energy the ledger held
    // for it at the end of the previous step (x_n, v_n, from the half-step state and its force).
    const double half = 0.5 * parameters_.dt;
    const double vx = d.vx[i] - half * d.fx[i] / d.mass[i];
    const double vy = d.vy[i] - half * d.fy[i] / d.mass[i];
    const double w = d.omega[i] - half * d.torque[i] / d.inertia[i];
    const double x = d.x[i] - parameters_.dt * d.vx[i], y = d.y[i] - parameters_.dt * d.vy[i];
    energy_.removed += 0.5 * d.mass[i] * (vx * vx + vy * vy) + 0.5 * d.inertia[i] * w * w -
                       d.mass[i] * (g.x() * x + g.y() * y);
    auto rename_pairs = [&](std::vector<History>& h, bool one_disc) {
      std::vector<History> kept;
      for (const auto& e : h) {
        std::size_t a = static_cast<std::size_t>(e.key >> 32);
        std::size_t b = static_cast<std::size_t>(e.key & 0xffffffffu);
        if (a == i || (!one_disc && b == i)) continue;
        if (a == last) a = i;
        if (!one_disc && b == last) b = i;
        if (!one_disc && a > b) std::swap(a, b);
        kept.push_back({one_disc ? ((static_cast<std::uint64_t>(a) << 32) | b) : pair_key(a, b),
                        e.spring});
      }
      std::sort(kept.begin(), kept.end(), [](auto& x, auto& y) { return x.key < y.key; });
      h = std::move(kept);
    };
    rename_pairs(pair_history_, false);
    rename_pairs(boundary_history_, true);
    rename_pairs(pin_history_, true);
    rename_pairs(edge_history_, true);
    auto move_last = [&](auto& v) {
      v[i] = v[last];
      v.pop_back();
    };
    move_last(d.x); move_last(d.y); move_last(d.vx); move_last(d.vy); move_last(d.theta);
    move_last(d.omega); move_last(d.fx); move_last(d.fy); move_last(d.torque);
    move_last(d.radius); move_last(d.mass); move_last(d.inertia); move_last(d.material);
    move_last(ids_);
    if (!asleep_.empty()) {
      move_last(asleep_);
      move_last(still_);
    }
    ++removed_count_;
  }
}

void DemSystem::step() { timed_into(time_phases_, {&step_s_}, [&] { step_parts(); }); }

void DemSystem::begin_step() { timed_into(time_phases_, {&step_s_}, [&] { step_begin_parts(); }); }

void DemSystem::end_step() {
  timed_into(time_phases_, {&step_s_}, [&] { step_end_parts(); });
  pin_excluded_.clear();
}

const std::vector<DemSystem::PinballTrial>& DemSystem::trial_pinball_forces() {
  timed_into(time_phases_, {&forces_s_, &step_s_}, [&] { compute_forces(true); });
  return pin_trial_;
}

void DemSystem::step_parts() {
  step_begin_parts();
  step_end_parts();
}

void DemSystem::step_begin_parts() {
  Discs& d = discs_;
  const double dt = parameters_.dt, half = 0.5 * dt;
  const long nd = static_cast<long>(d.size());
  // Sleeping discs are frozen: neither kicked nor drifted (their loops are separate, so that
  // the loops without the rule stay as they are).
  const bool sleep_on = !asleep_.empty();
  auto first_half = [&](long k) {
    const std::size_t i = static_cast<std::size_t>(k);
    d.vx[i] += half * d.fx[i] / d.mass[i];
    d.vy[i] += half * d.fy[i] / d.mass[i];
    d.omega[i] += half * d.torque[i] / d.inertia[i];
    d.x[i] += dt * d.vx[i];
    d.y[i] += dt * d.vy[i];
    d.theta[i] += dt * d.omega[i];
  };
  // The drift and, in the same pass over the discs, the two questions asked of the new
  // positions: did a disc leave the domain (remove_escaped), and did one move by more than half
  // the skin since the list was built (refresh_neighbours). One parallel region, one pass.
  const auto& box = parameters_.domain;
  const double limit = 0.25 * skin_ * skin_;
  const bool check_moved = !neighbours_stale_ && x_ref_.size() == d.size();
  auto drift = [&](long k, int& escaped, int& moved) __attribute__((always_inline)) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (!sleep_on || asleep_[i] == 0) first_half(k);
    escaped |= outside_domain(box, d.x[i], d.y[i]) ? 1 : 0;
    if (check_moved) {
      const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
      moved |= dx * dx + dy * dy > limit ? 1 : 0;
    }
  };
  int escaped = 0, moved = 0;
  if (nd > kParallelDiscs) {
#pragma omp parallel for schedule(static) reduction(| : escaped, moved)
    for (long k = 0; k < nd; ++k) drift(k, escaped, moved);
  } else {
    for (long k = 0; k < nd; ++k) drift(k, escaped, moved);
  }
  if (escaped != 0) remove_escaped();
  moved_hint_ = check_moved && escaped == 0 ? moved : -1;
}

void DemSystem::step_end_parts() {
  Discs& d = discs_;
  const double dt = parameters_.dt, half = 0.5 * dt;
  const bool sleep_on = !asleep_.empty();
  auto second_half = [&](long k) {
    const std::size_t i = static_cast<std::size_t>(k);
    d.vx[i] += half * d.fx[i] / d.mass[i];
    d.vy[i] += half * d.fy[i] / d.mass[i];
    d.omega[i] += half * d.torque[i] / d.inertia[i];
  };
  if (time_phases_) {
    const auto t0 = std::chrono::steady_clock::now();
    compute_forces();
    forces_s_ += seconds_since(t0);
  } else {
    compute_forces();
  }
  const long nk = static_cast<long>(d.size());
  if (!sleep_on) {
    // Without the sleep rule nothing changes the velocities and positions after the second
    // kick, so the kick and the kinetic and potential sums share one pass over the discs.
    const std::pair<double, double> sums =
        kick_and_sum([&](std::size_t i) { second_half(static_cast<long>(i)); });
    account_dissipation();
    time_ += dt;
    ++steps_;
    update_energy_after_step(&sums);
    return;
  }
  for_range(nk, nk > kParallelDiscs, [&](long k) {
    if (asleep_[static_cast<std::size_t>(k)] == 0) second_half(k);
  });
  account_dissipation();
  update_sleep();
  time_ += dt;
  ++steps_;
  update_energy_after_step();
}


template <class Kick>
std::pair<double, double> DemSystem::kick_and_sum(Kick&& kick) {
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  return chunked_sum_2(discs_.size(), [&](std::size_t i) {
    kick(i);
    return disc_energy(discs_, i, g);
  });
}

double DemSystem::max_speed() const {
  // The fastest by its squared speed (no root per disc: this runs every step), then its hypot.
  double v2 = -1.0;
  std::size_t fastest = 0;
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    const double s2 = discs_.vx[i] * discs_.vx[i] + discs_.vy[i] * discs_.vy[i];
    if (s2 > v2) {
      v2 = s2;
      fastest = i;
    }
  }
  return v2 < 0.0 ? 0.0 : std::hypot(discs_.vx[fastest], discs_.vy[fastest]);
}

std::vector<std::string> DemSystem::effects() const {
  std::vector<std::string> e;
  if (discs_.size() > 1) e.push_back("dem_contacts");
  if (!lines_.empty()) e.push_back("rigid_boundaries");
  if (pinballs_.size() > 0) e.push_back("fe_coupling_pinballs");
  if (multi_body_) e.push_back("fe_body_contacts");
  if (edges_.size() > 0) e.push_back("fe_coupling_edges");
  if (parameters_.gravity) e.push_back("gravity");
  const bool contacts =
      discs_.size() > 1 || !lines_.empty() || pinballs_.size() > 0 || edges_.size() > 0;
  if (contacts && friction_on_) e.push_back("friction");
  if (contacts && rolling_on_) e.push_back("rolling_resistance");
  if (parameters_.air_drag > 0.0) e.push_back("air_drag");
  if (parameters_.sleep.enabled) e.push_back("sleeping");
  return e;
}

}  // namespace iw
