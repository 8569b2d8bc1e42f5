// Contact laws (ARCHITECTURE.md, contact/; seed eqs. 5 and 6). See contact_laws.h for the
// conventions: n from disc 1 to disc 2, forces returned are those on disc 2.
#include "core/contact/contact_laws.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace iw {

namespace {

// omega x a for an out-of-plane angular velocity omega: (-omega a_y, omega a_x).
Eigen::Vector2d spin_cross(double omega, const Eigen::Vector2d& a) {
  return {-omega * a.y(), omega * a.x()};
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

void require_restitution(double e, const char* who) {
  if (!(e > 0.0 && e <= 1.0)) {
    throw std::invalid_argument(std::string(who) + ": restitution must be in (0, 1], got " +
                                std::to_string(e));
  }
}

}  // namespace

double normal_force(double k_n, double c_n, double delta, double delta_dot) {
  if (delta <= 0.0) {
    return 0.0;
  }
  // Clip: a dashpot on a separating pair would otherwise pull the discs together.
  return std::max(0.0, k_n * delta + c_n * delta_dot);
}

double damping_ratio_from_restitution(double e) {
  require_restitution(e, "damping_ratio_from_restitution");
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// Binary collision in the overlap x, normalized to omega0 = sqrt(k/m) = 1 and x'(0) = v0 = 1:
//   x'' + 2 zeta x' + x = 0,  x(0) = 0,  x'(0) = 1.
// With roots s1, s2 of s^2 + 2 zeta s + 1 = 0, x = (e^{s1 t} - e^{s2 t}) / (s1 - s2). The clipped
// force x + 2 zeta x' vanishes when e^{s1 t}(1 + 2 zeta s1) = e^{s2 t}(1 + 2 zeta s2); since
// s1 s2 = 1 and s1 + s2 = -2 zeta, 1 + 2 zeta s = -s^2, so e^{(s1 - s2) t} = (s2 / s1)^2.
// The restitution is e = -x'(t_end) (Schwager & Poeschel 2007, derived here independently).
//  - under-damped (s = -zeta +- i w, w = sqrt(1 - zeta^2)): x = e^{-zeta t} sin(w t) / w, and
//    the force zero is at tan(w t) = -2 zeta w / (1 - 2 zeta^2), i.e.
//    w t = pi - atan2(2 zeta w, 1 - 2 zeta^2); x' = e^{-zeta t}(cos w t - zeta/w sin w t);
//  - critical (zeta = 1): x = t e^{-t}, force zero at t = 2, e = e^{-2};
//  - over-damped: t = 2 ln(s2 / s1) / (s1 - s2), x' = (s1 e^{s1 t} - s2 e^{s2 t}) / (s1 - s2).
double clipped_restitution(double zeta) {
  if (!(zeta >= 0.0)) {
    throw std::invalid_argument("clipped_restitution: zeta must be >= 0, got " +
                                std::to_string(zeta));
  }
  // Within 1e-8 of critical both branches agree with e^{-2} to ~1e-8 and the closed forms lose
  // digits (w or s1 - s2 -> 0).
  if (std::abs(zeta - 1.0) < 1e-8) {
    return std::exp(-2.0);
  }
  if (zeta < 1.0) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    const double phase = std::numbers::pi - std::atan2(2.0 * zeta * w, 1.0 - 2.0 * zeta * zeta);
    const double t = phase / w;
    return -std::exp(-zeta * t) * (std::cos(phase) - zeta / w * std::sin(phase));
  }
  const double q = std::sqrt(zeta * zeta - 1.0);
  const double s2 = -zeta - q;
  const double s1 = 1.0 / s2;  // s1 s2 = 1; avoids the cancellation in -zeta + q
  const double t = 2.0 * std::log(s2 / s1) / (s1 - s2);
  return -(s1 * std::exp(s1 * t) - s2 * std::exp(s2 * t)) / (s1 - s2);
}

double clipped_damping_ratio_for_restitution(double e) {
  require_restitution(e, "clipped_damping_ratio_for_restitution");
  if (e == 1.0) {
    return 0.0;
  }
  // clipped_restitution decreases monotonically from 1 (zeta = 0) to 0 (zeta -> inf, as
  // 1 / (4 zeta^2)): bracket, then bisect.
  double lo = 0.0;
  double hi = 1.0;
  while (clipped_restitution(hi) > e) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e12) {
      throw std::invalid_argument("clipped_damping_ratio_for_restitution: e too small");
    }
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (clipped_restitution(mid) > e) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double damping_coefficient(double zeta, double m, double k) {
  return 2.0 * zeta * std::sqrt(m * k);
}

double unclipped_contact_duration(double k, double m_eff, double c) {
  const double omega2 = k / m_eff;
  const double beta = c / (2.0 * m_eff);
  if (!(beta * beta < omega2)) {
    throw std::invalid_argument("unclipped_contact_duration: contact is not under-damped");
  }
  return std::numbers::pi / std::sqrt(omega2 - beta * beta);
}

double effective_mass(double m1, double m2) {
  if (std::isinf(m1)) {
    return m2;
  }
  if (std::isinf(m2)) {
    return m1;
  }
  return m1 * m2 / (m1 + m2);
}

double tangential_effective_mass(double m1, double m2, double r1, double r2, double i1,
                                 double i2) {
  // A tangential impulse J at the contact point changes the contact-point velocity of disc k by
  // J / m_k (translation) plus r_k^2 J / I_k (rotation): the compliances add.
  auto inv = [](double v) { return std::isinf(v) ? 0.0 : 1.0 / v; };
  const double inv_mt = inv(m1) + inv(m2) + r1 * r1 * inv(i1) + r2 * r2 * inv(i2);
  return 1.0 / inv_mt;
}

double critical_time_step(double k, double m, double zeta) {
  const double omega = std::sqrt(k / m);
  return (2.0 / omega) * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

DiscPairKinematics disc_pair_kinematics(const Eigen::Vector2d& p1, const Eigen::Vector2d& v1,
                                        double omega1, double r1, const Eigen::Vector2d& p2,
                                        const Eigen::Vector2d& v2, double omega2, double r2) {
  const Eigen::Vector2d d = p2 - p1;
  const double dist = d.norm();
  const Eigen::Vector2d n = dist > 0.0 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d vc1 = v1 + spin_cross(omega1, r1 * n);
  const Eigen::Vector2d vc2 = v2 + spin_cross(omega2, -r2 * n);
  const Eigen::Vector2d vrel = vc2 - vc1;
  DiscPairKinematics k;
  k.overlap = r1 + r2 - dist;
  k.normal = n;
  // The spin terms are tangential, so the normal rate is that of the centres.
  k.overlap_rate = -(v2 - v1).dot(n);
  k.tangential_velocity = vrel - vrel.dot(n) * n;
  return k;
}

PairTorques contact_torques(const Eigen::Vector2d& n, double r1, double r2,
                            const Eigen::Vector2d& f_on_2) {
  return {cross2(r1 * n, -f_on_2), cross2(-r2 * n, f_on_2)};
}

TangentialResult tangential_force(const Eigen::Vector2d& xi_prev, const Eigen::Vector2d& n,
                                  const Eigen::Vector2d& v_t, double dt, double k_t, double c_t,
                                  double mu, double f_n) {
  // Rotate the spring with the pair: drop its normal part, keep its length.
  Eigen::Vector2d xi = xi_prev - xi_prev.dot(n) * n;
  const double len_prev = xi_prev.norm();
  const double len_proj = xi.norm();
  if (len_proj > 0.0) {
    xi *= len_prev / len_proj;
  }
  xi += v_t * dt;

  TangentialResult out;
  out.force = -(k_t * xi + c_t * v_t);
  out.spring = xi;
  out.sliding = false;
  out.friction_dissipation = 0.0;
  const double cap = mu * std::max(f_n, 0.0);
  const double f = out.force.norm();
  if (f > cap) {
    out.sliding = true;
    out.force = f > 0.0 ? Eigen::Vector2d(out.force * (cap / f)) : Eigen::Vector2d::Zero();
    // The spring carries exactly the Coulomb force; the rest of the trial elongation is slip.
    out.spring = k_t > 0.0 ? Eigen::Vector2d(-out.force / k_t) : Eigen::Vector2d::Zero();
    out.friction_dissipation = cap * (xi - out.spring).norm();
  }
  return out;
}

}  // namespace iw
