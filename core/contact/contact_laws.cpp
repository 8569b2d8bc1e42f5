// Contact laws (docs/design.md, contact/; Teixeira et al., eqs. 5 and 6). See contact_laws.h for the
// conventions: n from disc 1 to disc 2, forces returned are those on disc 2. The per-contact laws
// (normal and tangential force, kinematics, torques, effective masses, dashpot coefficient) are
// inline in the header; this file holds the restitution inversions and the time-step helpers.
#include "core/contact/contact_laws.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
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

double discrete_restitution(double zeta, double omega_dt, double phase) {
  if (!(zeta >= 0.0) || !(omega_dt > 0.0) || !(phase >= 0.0 && phase < 1.0)) {
    throw std::invalid_argument(
        "discrete_restitution: needs zeta >= 0, omega dt > 0 and phase in [0, 1)");
  }
  // x: the gap (> 0 apart), v its rate; the surface is at x = 0, approached at speed 1.
  const double dt = omega_dt, c = 2.0 * zeta;
  double x = phase * dt, v = -1.0, a = 0.0;
  bool touched = false;
  const long max_steps = 1000 + static_cast<long>(1000.0 / omega_dt);
  for (long it = 0; it < max_steps; ++it) {
    const double vh = v + 0.5 * dt * a;
    x += dt * vh;
    const double delta = -x, rate = -vh;
    double f = 0.0;
    if (delta > 0.0) {
      f = normal_force(1.0, c * onset_damping_share(delta, rate, dt), delta, rate);
      touched = true;
    } else if (touched) {
      return vh;   // apart again: no force, the velocity is final
    }
    a = f;
    v = vh + 0.5 * dt * a;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {

// Halfway between the extremes of the scheme's restitution over the onset phases.
double discrete_restitution_midrange(double zeta, double omega_dt) {
  constexpr int kPhases = 16;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int j = 0; j < kPhases; ++j) {
    const double e = discrete_restitution(zeta, omega_dt, (j + 0.5) / kPhases);
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  return 0.5 * (lo + hi);
}

DiscreteDamping fit_discrete_damping(double e) {
  const double zeta0 = clipped_damping_ratio_for_restitution(e);
  if (zeta0 == 0.0) return {};
  const double w_crit = 2.0 * (std::sqrt(1.0 + zeta0 * zeta0) - zeta0);
  double s11 = 0.0, s12 = 0.0, s22 = 0.0, b1 = 0.0, b2 = 0.0;
  DiscreteDamping fit;
  int points = 0;
  for (double f : {0.075, 0.15, 0.225, 0.3}) {
    const double w = f * w_crit;
    // The scheme's restitution falls as zeta grows near zeta0: bracket e in [zeta0/2, 3 zeta0/2].
    double lo = 0.5 * zeta0, hi = 1.5 * zeta0;
    if (!(discrete_restitution_midrange(lo, w) > e && discrete_restitution_midrange(hi, w) < e))
      break;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (discrete_restitution_midrange(mid, w) > e ? lo : hi) = mid;
    }
    const double r = 0.5 * (lo + hi) / zeta0 - 1.0;   // = a1 w + a2 w^2
    s11 += w * w;
    s12 += w * w * w;
    s22 += w * w * w * w;
    b1 += w * r;
    b2 += w * w * r;
    fit.w_max = w;
    ++points;
  }
  if (points == 0) return {};
  if (points == 1) {
    fit.a1 = b1 / s11;
    return fit;
  }
  const double det = s11 * s22 - s12 * s12;
  fit.a1 = (b1 * s22 - b2 * s12) / det;
  fit.a2 = (s11 * b2 - s12 * b1) / det;
  return fit;
}

}  // namespace

DiscreteDamping discrete_damping_for_restitution(double e) {
  require_restitution(e, "discrete_damping_for_restitution");
  static std::mutex mutex;
  static std::map<double, DiscreteDamping> memo;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = memo.find(e); it != memo.end()) return it->second;
  }
  const DiscreteDamping fit = fit_discrete_damping(e);
  const std::lock_guard<std::mutex> lock(mutex);
  memo.emplace(e, fit);
  return fit;
}

double critical_time_step(double k, double m, double zeta) {
  const double omega = std::sqrt(k / m);
  return (2.0 / omega) * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

double clipped_contact_phase(double zeta) {
  if (!(zeta >= 0.0 && zeta < 1.0))
    throw std::invalid_argument("clipped_contact_phase: the damping ratio must be in [0, 1) (got " +
                     std::to_string(zeta) + ")");
  return (std::numbers::pi - 2.0 * std::asin(zeta)) / std::sqrt(1.0 - zeta * zeta);
}

double tangential_stiffness_ratio_for_restitution(double r_t, double zeta_n) {
  if (!(r_t >= 1.0 / 3.0 - 1e-12 && r_t <= 1.0))
    throw std::invalid_argument("R_t = " + std::to_string(r_t) + ": a solid disc keeps between 1/3 (its "
                     "contact point's velocity reversed) and 1 (no tangential force) of its "
                     "tangential velocity; give R_t in [1/3, 1]");
  const double beta = std::clamp(2.0 - 3.0 * r_t, -1.0, 1.0);
  const double angle = std::acos(-beta) / clipped_contact_phase(zeta_n);
  return angle * angle / 3.0;
}

double line_contact_approach(double p, double r1, double c1, double r2, double c2) {
  if (!(r1 > 0.0 && r2 > 0.0) || !(c1 >= 0.0 && c2 >= 0.0) || !(c1 + c2 > 0.0))
    throw std::invalid_argument("line_contact_approach: radii must be > 0 and compliances >= 0, "
                                "not both 0");
  if (!(p > 0.0)) return 0.0;
  const double r = r1 * r2 / (r1 + r2);
  const double b = std::sqrt(4.0 * p * r * (c1 + c2) / std::numbers::pi);
  return 2.0 * p / std::numbers::pi *
         (c1 * (std::log(4.0 * r1 / b) - 0.5) + c2 * (std::log(4.0 * r2 / b) - 0.5));
}

LineContactEquivalent line_contact_equivalent(double m_eff, double v, double t, double r1,
                                              double c1, double r2, double c2) {
  if (!(m_eff > 0.0 && v > 0.0 && t > 0.0))
    throw std::invalid_argument("line_contact_equivalent: mass, speed and length must be > 0");
  // Work per length to load p: W(p) = p delta(p) - integral_0^p delta(q) dq (by parts), the
  // integral by Simpson's rule on 256 intervals (delta ~ q ln(1/q) is smooth enough).
  auto work = [&](double p) {
    const int n = 256;
    const double h = p / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      sum += w * line_contact_approach(i * h, r1, c1, r2, c2);
    }
    return p * line_contact_approach(p, r1, c1, r2, c2) - sum * h / 3.0;
  };
  const double energy = 0.5 * m_eff * v * v / t;
  double lo = 0.0, hi = 1.0;
  while (work(hi) < energy) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e30) throw std::invalid_argument("line_contact_equivalent: no load stores the energy");
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (work(mid) < energy ? lo : hi) = mid;
  }
  LineContactEquivalent out;
  const double p = 0.5 * (lo + hi);
  out.overlap = line_contact_approach(p, r1, c1, r2, c2);
  out.k = m_eff * v * v / (out.overlap * out.overlap);
  out.duration = std::numbers::pi * std::sqrt(m_eff / out.k);
  out.force = t * p;
  return out;
}

}  // namespace iw
