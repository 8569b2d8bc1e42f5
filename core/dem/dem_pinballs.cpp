// The DEM engine's disc-pinball contacts (see dem_system.h, Pinballs): the pinball as its
// sphere, or the polyline through the pinballs' face points, and the trial evaluations the
// coupled interface solve asks for. The law is contact_force() (core/contact/contact_force.h).
#include "core/contact/contact_force.h"
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"

#include <algorithm>
#include <cmath>

namespace iw {
using namespace dem_detail;

bool DemSystem::pin_segment(int s, Eigen::Vector2d& a, Eigen::Vector2d& b, std::size_t& pa,
                            std::size_t& pb) const {
  const Pinballs& p = pinballs_;
  const std::size_t k = static_cast<std::size_t>(s / 2);
  const int right = p.right[k];
  const bool corner = (p.flat_joint[k] & 2) == 0;
  if (right < 0 || (s % 2 == 1 && !corner)) return false;
  auto face_point = [&](std::size_t j) {
    return Eigen::Vector2d(p.x[j] + p.radius[j] * p.face_nx[j],
                           p.y[j] + p.radius[j] * p.face_ny[j]);
  };
  const std::size_t r = static_cast<std::size_t>(right);
  const Eigen::Vector2d pk = face_point(k);
  const Eigen::Vector2d vk = pk + p.radius[k] * Eigen::Vector2d(-p.face_ny[k], p.face_nx[k]);
  pa = k;
  pb = r;
  if (!corner) {
    a = pk;
    b = face_point(r);
  } else if (s % 2 == 0) {
    a = pk;
    b = vk;
    pb = k;
  } else {
    a = vk;
    b = face_point(r);
  }
  return true;
}

int DemSystem::pin_previous_segment(int s) const {
  if (s % 2 == 1) return s - 1;
  const int left = pinballs_.left[static_cast<std::size_t>(s / 2)];
  if (left < 0) return -1;
  return (pinballs_.flat_joint[static_cast<std::size_t>(left)] & 2) == 0 ? 2 * left + 1 : 2 * left;
}

void DemSystem::pin_polyline_contacts(std::size_t i, std::size_t q0, std::size_t q1,
                                      std::vector<BoundaryContact>& out) const {
  // Each segment is met through its start pinball (the grid's reach covers it), so a disc's
  // candidates give each of their segments once. A vertex contact counts from the segment
  // that starts there, where the one ending there also has the vertex as its closest point
  // (polyline_contacts).
  const Eigen::Vector2d c(discs_.x[i], discs_.y[i]);
  const double r = discs_.radius[i];
  const std::size_t first = out.size();
  for (std::size_t q = q0; q < q1; ++q) {
    const std::size_t k = pin_pairs_[q].j;
    for (int seg : {static_cast<int>(2 * k), static_cast<int>(2 * k + 1)}) {
      Eigen::Vector2d a, b;
      std::size_t pa = 0, pb = 0;
      if (!pin_segment(seg, a, b, pa, pb)) continue;
      BoundaryContact bc;
      const int kind = segment_contact(a, b, c, r, bc);
      if (kind < 0 || kind == 2) continue;
      if (kind == 1) {
        const int prev = pin_previous_segment(seg);
        BoundaryContact other;
        if (prev >= 0 && pin_segment(prev, a, b, pa, pb) && segment_contact(a, b, c, r, other) != 2)
          continue;
      }
      bc.segment = seg;
      out.push_back(bc);
    }
  }
  if (out.size() - first < 2) return;
  auto by_segment = [](const BoundaryContact& x, const BoundaryContact& y) {
    return x.segment < y.segment;
  };
  if (!multi_body_) {
    merge_patch_contacts(out, first, r);
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), by_segment);
    return;
  }
  // Several bodies: the patches of one body merge, then the segment order is restored.
  thread_local std::vector<BoundaryContact> merged, group;
  merged.clear();
  std::vector<char> done(out.size() - first, 0);
  for (std::size_t u = first; u < out.size(); ++u) {
    if (done[u - first] != 0) continue;
    const int body = pinballs_.body[static_cast<std::size_t>(out[u].segment / 2)];
    group.clear();
    for (std::size_t w = u; w < out.size(); ++w)
      if (done[w - first] == 0 && pinballs_.body[static_cast<std::size_t>(out[w].segment / 2)] == body) {
        group.push_back(out[w]);
        done[w - first] = 1;
      }
    merge_patch_contacts(group, 0, r);
    merged.insert(merged.end(), group.begin(), group.end());
  }
  std::sort(merged.begin(), merged.end(), by_segment);
  out.resize(first);
  out.insert(out.end(), merged.begin(), merged.end());
}

void DemSystem::exclude_pinball_contact(std::uint64_t key) { pin_excluded_.push_back(key); }

bool DemSystem::same_pinball_contact(std::uint64_t a, std::uint64_t b) const {
  if (a == b) return true;
  if (!pinballs_.polyline() || (a >> 32) != (b >> 32)) return false;
  const int sa = static_cast<int>(a & 0xffffffffu), sb = static_cast<int>(b & 0xffffffffu);
  return pin_previous_segment(sa) == sb || pin_previous_segment(sb) == sa;
}

ContactForce DemSystem::driven_contact(bool commit, const ContactLaw& law, ContactState& cs,
                                       std::size_t i, double omega_surface, SpringSums& springs,
                                       double& slope, double& slope_t) {
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  // As against a boundary, the dashpots are sized on the rock's mass (the body is far heavier).
  cs.m_eff = d.mass[i];
  cs.m_t = tangential_effective_mass(kInf, d.mass[i], 0.0, d.radius[i], kInf, d.inertia[i]);
  cs.r2 = d.radius[i];
  cs.i_eff = d.inertia[i];
  cs.omega_rel = d.omega[i] - omega_surface;
  cs.surface = true;
  const ContactForce f = contact_force(law, cs, dt);
  if (commit) {
    springs.normal += f.spring_normal;
    springs.tangential += f.spring_tangential;
    records_friction_ += f.friction;
    records_fixed_ += f.tangential_fixed;
  }
  // The slopes of the normal and (while it sticks) tangential force on the body against the
  // surface's end-of-step position (spring, and the dashpot through the path velocity), for the
  // coupled interface solve; 0 where the dashpot clip holds the force at 0.
  const double k_n = law.k_n, k_t = law.k_t;
  const double f_n = f.damping_normal + k_n * cs.kin.overlap;
  const bool sticks = k_t > 0.0 && f_n > 0.0 &&
                      f.tangential_force.squaredNorm() < law.mu * law.mu * f_n * f_n * (1.0 - 1e-9);
  slope = f_n > 0.0 ? k_n + damping_coefficient(law.zeta_n, cs.m_eff, k_n) / dt : 0.0;
  slope_t = sticks ? k_t + damping_coefficient(law.zeta_t, cs.m_t, k_t) / dt : 0.0;
  return f;
}

void DemSystem::pinball_contacts(bool commit, SpringSums& springs) {
  if (commit) {
    next_pin_history_.clear();
    pinball_forces_.clear();
  }
  pin_trial_.clear();
  if (pinballs_.polyline()) {
    polyline_pinball_contacts(commit, springs);
  } else {
    sphere_pinball_contacts(commit, springs);
  }
  if (commit) std::swap(pin_history_, next_pin_history_);
}

void DemSystem::sphere_pinball_shares() {
  // A rock pressing on several pinballs of one body meets one surface: its dashpots share the
  // damping of one contact whose stiffness is the sum of theirs (docs/design.md, "FE-DEM
  // coupling"): pinball k takes the damping ratio zeta w_k with w_k = delta_k / sqrt(sum_j
  // delta_j^2) over the rock's pinballs of that body. One pinball: w = 1; N equal overlaps: N
  // dashpots of c / sqrt(N), the damping ratio zeta of the N springs together, so the
  // restitution does not depend on how finely the pinballs are laid; a pinball entering
  // contact enters with weight 0.
  const Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  // Pass 1: the overlaps, and per (rock, body) the sum of their squares. pin_pairs_ is in
  // ascending (rock, pinball) order, so a rock's pairs are consecutive.
  pin_overlap_.resize(pin_pairs_.size());
  pin_share_.resize(pin_pairs_.size());
  for (std::size_t q = 0; q < pin_pairs_.size(); ++q) {
    const auto [i, k] = pin_pairs_[q];
    const double dx = d.x[i] - pb.x[k], dy = d.y[i] - pb.y[k], reach = d.radius[i] + pb.radius[k];
    const double r2 = dx * dx + dy * dy;
    pin_overlap_[q] = r2 >= reach * reach ? 0.0 : reach - std::sqrt(r2);
  }
  for (std::uint64_t key : pin_excluded_)
    for (std::size_t q = 0; q < pin_pairs_.size(); ++q)
      if (pair_key(pin_pairs_[q].i, pin_pairs_[q].j) == key) pin_overlap_[q] = 0.0;
  for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
    std::size_t q1 = q0 + 1;
    while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == pin_pairs_[q0].i) ++q1;
    for (std::size_t q = q0; q < q1; ++q) {
      if (!(pin_overlap_[q] > 0.0)) continue;
      const int body = pb.body[pin_pairs_[q].j];
      double sum2 = 0.0;
      for (std::size_t p = q0; p < q1; ++p)
        if (pb.body[pin_pairs_[p].j] == body) sum2 += pin_overlap_[p] * pin_overlap_[p];
      pin_share_[q] = pin_overlap_[q] / std::sqrt(sum2);
    }
    q0 = q1;
  }
}

void DemSystem::sphere_pinball_contacts(bool commit, SpringSums& springs) {
  // Disc-pinball contacts, the pinball as its sphere: the pinball is side 1, driven with the FE
  // body; as against a boundary, the dashpots are sized on the rock's mass, and shared between
  // the pinballs a rock presses on (sphere_pinball_shares).
  Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  sphere_pinball_shares();
  // A trial reads the springs without passing the walk's end (which would release those of
  // the contacts it did not meet): released energy is booked by the committed evaluation.
  double released_unused = 0.0;
  // A key is (disc, pinball): the pinball's body gives the stiffness.
  auto k_t_of = [this](std::uint64_t key) {
    return surface_law(static_cast<std::size_t>(key >> 32), pinballs_.body[key & 0xffffffffu]).k_t;
  };
  HistoryWalk walk(pin_history_, k_t_of, commit ? released_spring_energy_ : released_unused);
  for (std::size_t q = 0; q < pin_pairs_.size(); ++q) {
    if (!(pin_overlap_[q] > 0.0)) continue;
    const auto [i, k] = pin_pairs_[q];
    const Eigen::Vector2d centre(pb.x[k], pb.y[k]);
    ContactState cs;
    cs.kin = disc_pair_kinematics(centre, {pb.vx[k], pb.vy[k]}, pb.omega[k], pb.radius[k],
                                  {d.x[i], d.y[i]}, {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i]);
    if (cs.kin.overlap <= 0.0) continue;
    const std::uint64_t key = pair_key(i, k);
    cs.spring_prev = walk.spring_of(key);
    cs.r1 = pb.radius[k];
    ContactLaw law = surface_law(i, pb.body[k]);
    law.zeta_n *= pin_share_[q];
    law.zeta_t *= pin_share_[q];
    law.discrete = false;
    double slope = 0.0, slope_t = 0.0;
    const ContactForce f =
        driven_contact(commit, law, cs, i, pb.omega[k], springs, slope, slope_t);
    const Eigen::Vector2d arm = pb.radius[k] * cs.kin.normal;
    const Eigen::Vector2d on_body = -f.force;
    const double moment = arm.x() * on_body.y() - arm.y() * on_body.x() - f.rolling_torque;
    pin_trial_.push_back({k, i, on_body, moment, cs.kin.normal, slope, slope_t,
                          static_cast<int>(pin_trial_.size()), key, 1.0, arm});
    if (!commit) continue;
    d.fx[i] += f.force.x();
    d.fy[i] += f.force.y();
    d.torque[i] += f.torque_2;
    ContactRecord rec = surface_record(i, cs, f);
    rec.driven = true;
    rec.surface_velocity =
        Eigen::Vector2d(pb.vx[k] - pb.omega[k] * arm.y(), pb.vy[k] + pb.omega[k] * arm.x());
    rec.surface_omega = pb.omega[k];
    records_.push_back(rec);
    pinball_forces_.push_back({k, centre + arm, on_body, moment});
    next_pin_history_.push_back({key, f.spring});
  }
  if (commit) walk.finish();
}

template <class Release>
void DemSystem::match_polyline_springs(const std::vector<History>& h, std::size_t h0,
                                       std::size_t h1, Release&& release) {
  // The springs of the contacts found (pin_found_) from disc i's springs at the last step,
  // h[h0, h1): a contact keeps the spring of its segment's contact, or else (second pass) of a
  // contact of the same disc on a segment next to it (a rock sliding along the face passes from
  // segment to segment: at 8 pinballs per edge a 30 degree impact crosses several, and
  // restarting the spring at each made v_t' 7 % high). The springs left over are released.
  pin_spring_.assign(pin_found_.size(), Eigen::Vector2d::Zero());
  pin_spring_used_.assign(h1 - h0, 0);
  pin_matched_.assign(pin_found_.size(), 0);
  auto segment_of = [&](std::size_t e) { return static_cast<int>(h[e].key & 0xffffffffu); };
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t u = 0; u < pin_found_.size(); ++u) {
      const int seg = pin_found_[u].segment;
      for (std::size_t e = h0; e < h1 && pin_matched_[u] == 0; ++e) {
        if (pin_spring_used_[e - h0] != 0) continue;
        const int was = segment_of(e);
        if (pass == 0 ? was != seg
                      : pin_previous_segment(seg) != was && pin_previous_segment(was) != seg)
          continue;
        pin_spring_[u] = h[e].spring;
        pin_spring_used_[e - h0] = 1;
        pin_matched_[u] = 1;
      }
    }
  for (std::size_t e = h0; e < h1; ++e)
    if (pin_spring_used_[e - h0] == 0) release(h[e]);
}

void DemSystem::polyline_pinball_contacts(bool commit, SpringSums& springs) {
  // Disc-pinball contacts on the polyline through the pinballs' face points (Pinballs): one
  // contact per patch, as against a rigid polyline whose vertices move with the pinballs, its
  // force shared between the two end vertices' pinballs. A trial only reads the springs: the
  // springs released (of contacts that ended) are booked by the committed evaluation.
  const Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  double released_unused = 0.0;
  double& released = commit ? released_spring_energy_ : released_unused;
  const std::vector<History>& h = pin_history_;
  std::size_t at = 0;
  // A key is (disc, segment): the segment's pinball's body gives the stiffness.
  auto release = [&](const History& e) {
    const std::size_t k = static_cast<std::size_t>((e.key & 0xffffffffu) / 2);
    released += 0.5 * surface_law(static_cast<std::size_t>(e.key >> 32), pb.body[k]).k_t *
                e.spring.squaredNorm();
  };
  int contact = 0;
  for (std::size_t q0 = 0; q0 < pin_pairs_.size();) {
    const std::size_t i = pin_pairs_[q0].i;
    std::size_t q1 = q0 + 1;
    while (q1 < pin_pairs_.size() && pin_pairs_[q1].i == i) ++q1;
    pin_found_.clear();
    pin_polyline_contacts(i, q0, q1, pin_found_);
    q0 = q1;
    // Disc i's springs at the last step: h[h0, at).
    while (at < h.size() && h[at].key < pair_key(i, 0)) release(h[at++]);
    const std::size_t h0 = at;
    while (at < h.size() && h[at].key < pair_key(i + 1, 0)) ++at;
    match_polyline_springs(h, h0, at, release);
    const Eigen::Vector2d centre(d.x[i], d.y[i]);
    for (std::size_t u = 0; u < pin_found_.size(); ++u) {
      const std::uint64_t key = pair_key(i, static_cast<std::size_t>(pin_found_[u].segment));
      if (std::any_of(pin_excluded_.begin(), pin_excluded_.end(),
                      [&](std::uint64_t e) { return same_pinball_contact(e, key); })) {
        release({key, pin_spring_[u]});
        continue;
      }
      if (!polyline_pinball_contact(commit, i, centre, pin_found_[u], key, pin_spring_[u],
                                    contact, springs))
        release({key, pin_spring_[u]});
    }
  }
  while (at < h.size()) release(h[at++]);
}

bool DemSystem::polyline_pinball_contact(bool commit, std::size_t i, const Eigen::Vector2d& centre,
                                         const BoundaryContact& bc, std::uint64_t key,
                                         const Eigen::Vector2d& prev, int& contact,
                                         SpringSums& springs) {
  Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  auto vertex_velocity = [&](std::size_t k, const Eigen::Vector2d& at) {
    const Eigen::Vector2d arm = at - Eigen::Vector2d(pb.x[k], pb.y[k]);
    return Eigen::Vector2d(pb.vx[k] - pb.omega[k] * arm.y(), pb.vy[k] + pb.omega[k] * arm.x());
  };
  Eigen::Vector2d a, b;
  std::size_t pa = 0, pbk = 0;
  (void)pin_segment(bc.segment, a, b, pa, pbk);
  // The share of the end vertex: the contact point's place along the segment (0 at a vertex
  // contact, which is always the segment's start).
  const double t =
      bc.vertex ? 0.0 : std::clamp((bc.point - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  const Eigen::Vector2d on_segment = (1.0 - t) * a + t * b;
  const Eigen::Vector2d v_surface = (1.0 - t) * vertex_velocity(pa, a) + t * vertex_velocity(pbk, b);
  const double omega_surface = (1.0 - t) * pb.omega[pa] + t * pb.omega[pbk];
  ContactState cs;
  cs.kin = disc_pair_kinematics(bc.point, v_surface, omega_surface, 0.0, centre,
                                {d.vx[i], d.vy[i]}, d.omega[i], d.radius[i]);
  if (cs.kin.overlap <= 0.0) return false;
  cs.spring_prev = prev;
  ContactLaw law = surface_law(i, pb.body[pa]);
  law.discrete = false;
  double slope = 0.0, slope_t = 0.0;
  const ContactForce f = driven_contact(commit, law, cs, i, omega_surface, springs, slope, slope_t);
  const Eigen::Vector2d on_body = -f.force;
  // Each vertex's share with the moment of the vertex's arm from its pinball's centre, the
  // transpose of v_surface above: the shares do the work the DEM books on the surface.
  auto share = [&](std::size_t k, const Eigen::Vector2d& at, double w) {
    const Eigen::Vector2d arm = at - Eigen::Vector2d(pb.x[k], pb.y[k]);
    const Eigen::Vector2d fk = w * on_body;
    const double moment = arm.x() * fk.y() - arm.y() * fk.x() - w * f.rolling_torque;
    pin_trial_.push_back({k, i, fk, moment, cs.kin.normal, slope, slope_t, contact, key, w, arm});
    if (commit) pinball_forces_.push_back({k, bc.point, fk, moment});
  };
  if (pa == pbk || t == 0.0) {
    share(pa, pa == pbk ? on_segment : a, 1.0);
  } else if (t == 1.0) {
    share(pbk, b, 1.0);
  } else {
    share(pa, a, 1.0 - t);
    share(pbk, b, t);
  }
  ++contact;
  if (!commit) return true;
  d.fx[i] += f.force.x();
  d.fy[i] += f.force.y();
  d.torque[i] += f.torque_2;
  ContactRecord rec = surface_record(i, cs, f);
  rec.driven = true;
  rec.surface_velocity = v_surface;
  rec.surface_omega = omega_surface;
  records_.push_back(rec);
  next_pin_history_.push_back({key, f.spring});
  return true;
}

}  // namespace iw
