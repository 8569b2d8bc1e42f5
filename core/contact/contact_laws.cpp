// Contact laws (docs/design.md, contact/; seed eqs. 5 and 6). See contact_laws.h for the
// conventions: n from disc 1 to disc 2, forces returned are those on disc 2. The per-contact laws
// (normal and tangential force, kinematics, torques, effective masses, dashpot coefficient) are
// inline in the header; this file holds the restitution inversions and the time-step helpers.
#include "core/contact/contact_laws.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace iw {

namespace {

void require_restitution(double e, const char* who) {
  if (!(e > 0.0 && e <= 1.0)) {
    throw std::invalid_argument(std::string(who) + ": restitution must be in (0, 1], got " +
                                std::to_string(e));
  }
}

}  // namespace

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

double unclipped_contact_duration(double k, double m_eff, double c) {
  const double omega2 = k / m_eff;
  const double beta = c / (2.0 * m_eff);
  if (!(beta * beta < omega2)) {
    throw std::invalid_argument("unclipped_contact_duration: contact is not under-damped");
  }
  return std::numbers::pi / std::sqrt(omega2 - beta * beta);
}

double critical_time_step(double k, double m, double zeta) {
  const double omega = std::sqrt(k / m);
  return (2.0 / omega) * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

}  // namespace iw
