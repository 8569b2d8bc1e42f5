// Time functions and Rayleigh coefficients.
#include "core/time/time_function.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iw {

TimeFunction::TimeFunction(TimeFunctionSpec spec) : spec_(std::move(spec)) {
  if (spec_.type == TimeFunctionType::table) {
    if (spec_.times.size() < 2 || spec_.times.size() != spec_.factors.size())
      throw std::invalid_argument("time table needs >= 2 (t, factor) points");
    cumulative_.resize(spec_.times.size(), 0.0);
    for (std::size_t i = 1; i < spec_.times.size(); ++i)
      cumulative_[i] = cumulative_[i - 1] + 0.5 * (spec_.factors[i] + spec_.factors[i - 1]) *
                                                (spec_.times[i] - spec_.times[i - 1]);
  }
}

double TimeFunction::value(double t) const {
  switch (spec_.type) {
    case TimeFunctionType::constant:
      return 1.0;
    case TimeFunctionType::step:
      return t >= spec_.t0 ? 1.0 : 0.0;
    case TimeFunctionType::ramp:
      if (t <= spec_.t0) return 0.0;
      if (t >= spec_.t0 + spec_.duration) return 1.0;
      return (t - spec_.t0) / spec_.duration;
    case TimeFunctionType::pulse:
      return (t >= spec_.t0 && t < spec_.t0 + spec_.duration) ? 1.0 : 0.0;
    case TimeFunctionType::table: {
      const auto& ts = spec_.times;
      if (t <= ts.front()) return spec_.factors.front();
      if (t >= ts.back()) return spec_.factors.back();
      const std::size_t i = static_cast<std::size_t>(
          std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
      const double w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
      return (1.0 - w) * spec_.factors[i - 1] + w * spec_.factors[i];
    }
  }
  return 0.0;
}

double TimeFunction::integral(double t) const {
  switch (spec_.type) {
    case TimeFunctionType::constant:
      return t;
    case TimeFunctionType::step:
      return std::max(0.0, t - spec_.t0);
    case TimeFunctionType::ramp: {
      const double s = std::clamp(t - spec_.t0, 0.0, spec_.duration);
      return 0.5 * s * s / spec_.duration + std::max(0.0, t - spec_.t0 - spec_.duration);
    }
    case TimeFunctionType::pulse:
      return std::clamp(t - spec_.t0, 0.0, spec_.duration);
    case TimeFunctionType::table: {
      const auto& ts = spec_.times;
      // Before the first point the factor is constant: integral measured from t = 0.
      auto before = [&](double x) { return spec_.factors.front() * x; };
      if (t <= ts.front()) return before(t);
      double base = before(ts.front());
      if (t >= ts.back()) return base + cumulative_.back() + spec_.factors.back() * (t - ts.back());
      const std::size_t i = static_cast<std::size_t>(
          std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
      const double v = value(t);
      return base + cumulative_[i - 1] + 0.5 * (spec_.factors[i - 1] + v) * (t - ts[i - 1]);
    }
  }
  return 0.0;
}

double TimeFunction::average(double a, double b) const {
  if (b <= a) return value(a);
  return (integral(b) - integral(a)) / (b - a);
}

RayleighCoefficients rayleigh_from_targets(double w1, double zeta1, double w2, double zeta2) {
  // [1/(2 w1)  w1/2] [a0]   [zeta1]
  // [1/(2 w2)  w2/2] [a1] = [zeta2]
  const double det = (w2 / (2.0 * w1)) / 2.0 - (w1 / (2.0 * w2)) / 2.0;
  if (std::abs(det) < 1e-300) throw std::invalid_argument("Rayleigh targets need w1 != w2");
  RayleighCoefficients c;
  c.a0 = (zeta1 * w2 / 2.0 - zeta2 * w1 / 2.0) / det;
  c.a1 = (zeta2 / (2.0 * w1) - zeta1 / (2.0 * w2)) / det;
  return c;
}

}  // namespace iw
