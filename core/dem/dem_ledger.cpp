// The DEM engine's energy ledger (see dem_system.h, DemEnergy): the work of every dashpot,
// sliding, rolling resistance, air drag and the FE bodies over a step, booked with the
// full-step velocities, and the kinetic and potential energies.
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace iw {
using namespace dem_detail;

void DemSystem::account_dissipation() {
  // Velocity Verlet applies the force evaluated at x_{n+1} over [t_{n+1/2}, t_{n+3/2}], whose
  // displacement is dt v_{n+1} to second order: so the power of each non-conservative force is
  // taken with the full-step velocities. (With the half-step velocity the ledger would close
  // only to first order in dt.)
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  // The records in groups: one per chunk of listed pairs (in pair_records_, or in the chunks
  // when they ran on threads), then the boundary, edge and pinball contacts (records_). Each
  // group is summed in order and the groups joined in order.
  const std::size_t n_pair_groups = records_threaded_ ? (pairs_.size() + kChunk - 1) / kChunk
                                                      : record_groups_.size();
  ledger_chunks_.assign(n_pair_groups + 1, LedgerSums{});
  const long groups = static_cast<long>(n_pair_groups + 1);
  for_range(groups, records_threaded_, [&](long c) {
    const std::size_t g = static_cast<std::size_t>(c);
    if (g < n_pair_groups) {
      pair_group_ledger(g, ledger_chunks_[g]);
    } else {
      surface_ledger(ledger_chunks_[g]);
    }
  });
  double damping_normal = 0.0;
  for (const LedgerSums& e : ledger_chunks_) {
    energy_.transferred += e.transferred;
    damping_normal += e.damping_normal;
    energy_.friction += e.friction;
    energy_.damping_tangential += e.damping_tangential;
    energy_.rolling += e.rolling;
  }
  // The normal dashpot by the trapezoid rule in its power: the force of this evaluation acts
  // over the half kick that ends the step and the half kick that starts the next, so the
  // kinetic energy at the end of the step holds only the first half of its work. Booked whole
  // now, its jump at a contact's first touch (c v) showed in the ledger as a spike of
  // c dt / m = 2 zeta omega dt of the energy in motion (16 % at the default step) until the
  // next step; booked by halves the ledger follows the kinetic energy through the contact.
  energy_.damping_normal += 0.5 * (damping_normal_last_ + damping_normal);
  damping_normal_last_ = damping_normal;
  energy_.friction += released_spring_energy_;
  released_spring_energy_ = 0.0;
  if (parameters_.air_drag > 0.0) {
    const double c = parameters_.air_drag;
    energy_.drag += chunked_sum(d.size(), [&](std::size_t i) {
      return c * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) * dt;
    });
  }
}

Eigen::Vector2d DemSystem::contact_point_velocity(std::size_t k, const Eigen::Vector2d& arm) const {
  const Discs& d = discs_;
  return Eigen::Vector2d(d.vx[k] - d.omega[k] * arm.y(), d.vy[k] + d.omega[k] * arm.x());
}

void DemSystem::pair_group_ledger(std::size_t g, LedgerSums& e) const {
  // Disc-disc: disc 2 is j, the arms are the radii.
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  const PairRecord* first = nullptr;
  std::size_t count = 0;
  if (records_threaded_) {
    first = chunks_[g].records.data();
    count = chunks_[g].records.size();
  } else {
    first = pair_records_.data() + record_groups_[g].first;
    count = record_groups_[g].second - record_groups_[g].first;
  }
  for (std::size_t r = 0; r < count; ++r) {
    const PairRecord& rec = first[r];
    const Eigen::Vector2d normal(rec.nx, rec.ny);
    Eigen::Vector2d v_rel = contact_point_velocity(rec.j, -d.radius[rec.j] * normal);
    double omega_rel = d.omega[rec.j];
    v_rel -= contact_point_velocity(rec.i, d.radius[rec.i] * normal);
    omega_rel -= d.omega[rec.i];
    const double overlap_rate = -v_rel.dot(normal);
    e.damping_normal += rec.damping_normal * overlap_rate * dt;
    e.damping_tangential -= Eigen::Vector2d(rec.tx, rec.ty).dot(v_rel) * dt;
    e.rolling -= rec.rolling_torque * omega_rel * dt;
  }
  // What the chunk summed as it ran: sliding, and the change of the tangential springs.
  const PairChunk& chunk = chunks_[g];
  e.friction += chunk.friction;
  e.damping_tangential += chunk.tangential_fixed;
}

void DemSystem::surface_ledger(LedgerSums& e) const {
  const Discs& d = discs_;
  const double dt = parameters_.dt;
  for (const ContactRecord& rec : records_) {
    if (rec.both_driven) {
      // Pinball-pinball: the contact's points move with their bodies; the work the pair of
      // forces does on the two bodies leaves the DEM for the FE.
      const Eigen::Vector2d& v_rel = rec.surface_velocity;
      e.transferred += rec.force.dot(v_rel) * dt;
      e.damping_normal += rec.damping_normal * -v_rel.dot(rec.normal) * dt;
      e.damping_tangential -= rec.tangential_force.dot(v_rel) * dt;
      continue;
    }
    const bool surface = rec.j == kNoDisc;
    const std::size_t disc2 = surface ? rec.i : rec.j;
    Eigen::Vector2d v_rel = contact_point_velocity(disc2, -rec.r2 * rec.normal);
    double omega_rel = d.omega[disc2];
    if (!surface) {
      v_rel -= contact_point_velocity(rec.i, rec.r1 * rec.normal);
      omega_rel -= d.omega[rec.i];
    } else if (rec.driven) {
      // The body's contact point (pinball or edge) moves with the FE body; the work of the
      // contact force on it leaves the DEM for the FE.
      v_rel -= rec.surface_velocity;
      omega_rel -= rec.surface_omega;
      e.transferred -= rec.force.dot(rec.surface_velocity) * dt +
                       rec.rolling_torque * rec.surface_omega * dt;
    }
    const double overlap_rate = -v_rel.dot(rec.normal);
    e.damping_normal += rec.damping_normal * overlap_rate * dt;
    e.damping_tangential -= rec.tangential_force.dot(v_rel) * dt;
    e.rolling -= rec.rolling_torque * omega_rel * dt;
  }
  // What the evaluation summed as it went: sliding, and the change of the tangential springs.
  e.friction += records_friction_;
  e.damping_tangential += records_fixed_;
}

void DemSystem::update_energy_after_step(const std::pair<double, double>* sums) {
  const Eigen::Vector2d g = parameters_.gravity.value_or(Eigen::Vector2d::Zero());
  const auto [kinetic, potential] =
      sums ? *sums
           : chunked_sum_2(discs_.size(), [&](std::size_t i) { return disc_energy(discs_, i, g); });
  if (steps_ == 0) initial_potential_ = potential;
  energy_.kinetic = kinetic;
  energy_.potential = potential - initial_potential_;
  energy_scale_ = std::max(energy_scale_, kinetic + energy_.spring_normal +
                                              energy_.spring_tangential + energy_.dissipated());
}

double DemSystem::relative_balance_error() const {
  // removed holds the absolute potential of what left; put it on the same footing as potential.
  const double total = energy_.total();
  return std::abs(total - initial_energy_) / std::max(energy_scale_, 1e-300);
}

}  // namespace iw
