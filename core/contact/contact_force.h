// One contact's force law, whole: the normal spring-dashpot (clipped, optionally with the
// discrete scheme's damping), the Cundall-Strack tangential spring with its Coulomb cap,
// rolling resistance, the torques on both sides, and the energy terms the DEM ledger sums
// (docs/design.md, "Contact laws"). The DEM engine calls contact_force() for every kind of
// contact (disc-disc, disc-boundary, disc-FE edge, disc-pinball, pinball-pinball), so one
// function holds the law. Defined inline, always inlined: the engine's pair loop runs it for
// every contact of every step, and a call there costs more than the law.
#pragma once

#include "core/contact/contact_laws.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace iw {

/// The parameters of one kind of contact (a pair of rock materials, a rock material against a
/// boundary or an FE body's surface), as the law uses them.
struct ContactLaw {
  double zeta_n = 0.0;   ///< normal damping ratio [-]
  double zeta_t = 0.0;   ///< tangential damping ratio [-]
  double mu = 0.0;       ///< sliding friction coefficient [-]
  double rolling_resistance = 0.0;   ///< mu_r, the rolling resistance coefficient [-]
  double k_n = 0.0;      ///< normal stiffness [N/m]
  double k_t = 0.0;      ///< tangential stiffness [N/m]
  /// The normal dashpot as the discrete scheme needs it (DiscreteDamping and
  /// onset_damping_share in contact_laws.h); off for the contacts an interface solve takes.
  bool discrete = false;
  DiscreteDamping damping{};
};

/// What the law needs of one contact besides its parameters. Side 1 is the first disc, the
/// boundary, the edge or the pinball; side 2 is the other disc (normal from 1 to 2).
struct ContactState {
  DiscPairKinematics kin;        ///< overlap, normal, rates
  double m_eff = 0.0;            ///< sizes the normal dashpot [kg]
  double m_t = 0.0;              ///< sizes the tangential dashpot [kg]
  double r1 = 0.0, r2 = 0.0;     ///< the contact arms along the normal [m] (0 for a surface)
  double i_eff = 0.0;            ///< caps the rolling torque so it cannot reverse a spin [kg m^2]
  double omega_rel = 0.0;        ///< spin of side 2 less that of side 1 [rad/s]
  Eigen::Vector2d spring_prev = Eigen::Vector2d::Zero();   ///< tangential spring [m]
  /// Side 1 is a surface (boundary, edge, pinball): the rolling radius is r2, not r1 r2 / (r1 + r2).
  bool surface = false;
};

/// What one evaluation of the law gives.
struct ContactForce {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();   ///< total contact force on side 2 [N]
  double torque_1 = 0.0, torque_2 = 0.0;             ///< torques on sides 1 and 2 [N m]
  double damping_normal = 0.0;   ///< f_n - k_n delta: the normal dashpot's force [N]
  Eigen::Vector2d tangential_force = Eigen::Vector2d::Zero();   ///< on side 2 [N]
  double rolling_torque = 0.0;   ///< on side 2 [N m]
  Eigen::Vector2d spring = Eigen::Vector2d::Zero();   ///< the tangential spring after the step [m]
  // Energy terms [J] the ledger sums over the contacts.
  double spring_normal = 0.0;       ///< 0.5 k_n delta^2
  double spring_tangential = 0.0;   ///< 0.5 k_t |spring|^2
  double friction = 0.0;            ///< lost by sliding in this step
  /// The tangential dashpot's loss that needs no full-step velocity: -(change of the tangential
  /// spring energy + the sliding loss).
  double tangential_fixed = 0.0;
};

/// The law of one contact in contact (kin.overlap > 0), over one step dt [s]. Normal force
/// f_n = k_n delta + c_n d(delta)/dt clipped at 0, c_n = 2 zeta_n sqrt(m_eff k_n) (times the
/// discrete scheme's ratio and onset share when `law.discrete`); tangential force by the
/// Cundall-Strack law with c_t = 2 zeta_t sqrt(m_t k_t) and cap mu f_n (skipped when mu and
/// k_t are both 0); rolling torque min(mu_r r_eff f_n, |omega_rel| i_eff / dt) against the
/// relative spin.
[[nodiscard, gnu::always_inline]] inline ContactForce contact_force(const ContactLaw& law,
                                                                    const ContactState& c,
                                                                    double dt) {
  const DiscPairKinematics& kin = c.kin;
  const double k_n = law.k_n, k_t = law.k_t;
  double c_n = damping_coefficient(law.zeta_n, c.m_eff, k_n);
  if (law.discrete && c_n > 0.0) {
    // omega dt = dt sqrt(k / m) = 2 zeta k dt / c.
    c_n *= law.damping.ratio(2.0 * law.zeta_n * k_n * dt / c_n) *
           onset_damping_share(kin.overlap, kin.overlap_rate, dt);
  }
  const double c_t = damping_coefficient(law.zeta_t, c.m_t, k_t);
  const double f_n = normal_force(k_n, c_n, kin.overlap, kin.overlap_rate);
  ContactForce out;
  out.spring_normal = 0.5 * k_n * kin.overlap * kin.overlap;
  out.damping_normal = f_n - k_n * kin.overlap;
  Eigen::Vector2d force = f_n * kin.normal;
  if (law.mu > 0.0 || k_t > 0.0) {
    const TangentialResult t = tangential_force(c.spring_prev, kin.normal,
                                                kin.tangential_velocity, dt, k_t, c_t, law.mu, f_n);
    out.spring = t.spring;
    out.tangential_force = t.force;
    const double spring_change = 0.5 * k_t * (t.spring.squaredNorm() - c.spring_prev.squaredNorm());
    out.friction = t.friction_dissipation;
    out.tangential_fixed = -(spring_change + t.friction_dissipation);
    out.spring_tangential = 0.5 * k_t * t.spring.squaredNorm();
    force += t.force;
  }
  const PairTorques tq = contact_torques(kin.normal, c.r1, c.r2, force);
  double roll_on_2 = 0.0;
  if (law.rolling_resistance > 0.0 && c.omega_rel != 0.0) {
    const double r_eff = c.surface ? c.r2 : c.r1 * c.r2 / (c.r1 + c.r2);
    const double cap = std::abs(c.omega_rel) * c.i_eff / dt;   // do not reverse the spin
    const double m_r = std::min(law.rolling_resistance * r_eff * f_n, cap);
    roll_on_2 = -std::copysign(m_r, c.omega_rel);
  }
  out.rolling_torque = roll_on_2;
  out.force = force;
  out.torque_1 = tq.on_1 - roll_on_2;
  out.torque_2 = tq.on_2 + roll_on_2;
  return out;
}

}  // namespace iw
