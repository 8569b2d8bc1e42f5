// Load time functions (step, ramp, pulse, table) with exact values and exact step averages:
// SS22 takes the load averaged over each time step (Zienkiewicz & Taylor vol. 1, 18.3).
#pragma once

#include <vector>

namespace iw {

enum class TimeFunctionType { constant, step, ramp, pulse, table };

/// Scales a load in time. constant: 1. step: 0 before t0, 1 from t0 on. ramp: 0 before t0,
/// linear to 1 at t0 + duration, 1 after. pulse: 1 on [t0, t0 + duration), 0 elsewhere.
/// table: piecewise linear through (t, factor) points, constant beyond the ends.
struct TimeFunctionSpec {
  TimeFunctionType type = TimeFunctionType::constant;
  double t0 = 0.0;         ///< [s]
  double duration = 0.0;   ///< [s] ramp and pulse
  std::vector<double> times;    ///< [s] table, strictly increasing
  std::vector<double> factors;  ///< [-] table
};

class TimeFunction {
 public:
  explicit TimeFunction(TimeFunctionSpec spec);
  double value(double t) const;
  /// (1 / (b - a)) int_a^b value(t) dt, exact for every type; value(a) when b == a.
  double average(double a, double b) const;

 private:
  double integral(double t) const;   ///< int_0^t value
  TimeFunctionSpec spec_;
  std::vector<double> cumulative_;   ///< table: integral up to each point
};

/// Rayleigh coefficients (a0, a1) giving damping ratio zeta1 at angular frequency w1 and zeta2
/// at w2: zeta(w) = a0 / (2 w) + a1 w / 2.
struct RayleighCoefficients {
  double a0 = 0.0, a1 = 0.0;
};
RayleighCoefficients rayleigh_from_targets(double w1, double zeta1, double w2, double zeta2);

}  // namespace iw
