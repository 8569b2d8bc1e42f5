// The wall as a rigid block (see rigid_block.h; docs/design-checks.md).
#include "core/stability/rigid_block.h"

#include "core/error.h"
#include "core/fem/mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace iw {

namespace {

constexpr double kNone = 1e30;   // a factor of safety without a demand

/// The load's moment about (a, b), counter-clockwise positive.
double moment_about(double a, double b, double fx, double fy, double y_fx, double x_fy) {
  return (x_fy - a * fy) - (y_fx - b * fx);
}

}  // namespace

RigidBlock rigid_block_of(const FeMesh& mesh, double density, double thickness, double g,
                          double base_tolerance) {
  if (mesh.n_elements() == 0 || mesh.n_nodes() == 0)
    throw InputError("rigid block: the FE body has no elements");
  double area = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    const double x1 = mesh.nodes(mesh.elements(e, 0), 0), y1 = mesh.nodes(mesh.elements(e, 0), 1);
    const double x2 = mesh.nodes(mesh.elements(e, 1), 0), y2 = mesh.nodes(mesh.elements(e, 1), 1);
    const double x3 = mesh.nodes(mesh.elements(e, 2), 0), y3 = mesh.nodes(mesh.elements(e, 2), 1);
    const double a = 0.5 * ((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1));
    area += a;
    sx += a * (x1 + x2 + x3) / 3.0;
    sy += a * (y1 + y2 + y3) / 3.0;
    // Second moments of a triangle: A/6 (sum x_i^2 + sum_{i<j} x_i x_j).
    sxx += a / 6.0 * (x1 * x1 + x2 * x2 + x3 * x3 + x1 * x2 + x2 * x3 + x3 * x1);
    syy += a / 6.0 * (y1 * y1 + y2 * y2 + y3 * y3 + y1 * y2 + y2 * y3 + y3 * y1);
  }
  RigidBlock b;
  b.thickness = thickness;
  b.g = g;
  b.mass = density * thickness * std::abs(area);
  b.xc = sx / area;
  b.yc = sy / area;
  b.inertia_c = density * thickness * std::abs(sxx + syy - area * (b.xc * b.xc + b.yc * b.yc));
  b.y_base = mesh.nodes.col(1).minCoeff();
  b.x_left = std::numeric_limits<double>::infinity();
  b.x_right = -b.x_left;
  for (int i = 0; i < mesh.n_nodes(); ++i)
    if (mesh.nodes(i, 1) <= b.y_base + base_tolerance) {
      b.x_left = std::min(b.x_left, mesh.nodes(i, 0));
      b.x_right = std::max(b.x_right, mesh.nodes(i, 0));
    }
  return b;
}

WallLoadHistory single_impulse(double jx, double y, double pulse, double row, double t_end) {
  WallLoadHistory h;
  auto add = [&](double t0, double t1, double fx) {
    h.t_start.push_back(t0);
    h.t_end.push_back(t1);
    h.fx.push_back(fx);
    h.fy.push_back(0.0);
    h.y_fx.push_back(y * fx);
    h.x_fy.push_back(0.0);
  };
  add(0.0, pulse, jx / pulse);
  for (double t = pulse; t < t_end - 1e-12; t += row) add(t, std::min(t + row, t_end), 0.0);
  return h;
}

ResultantLoad mean_load_at_end(const WallLoadHistory& h, double window, double* spread) {
  ResultantLoad m;
  if (spread) *spread = 0.0;
  if (h.size() == 0) return m;
  const double t_end = h.t_end.back();
  double span = 0.0;
  std::size_t first = h.size();
  for (std::size_t k = h.size(); k-- > 0;) {
    if (h.t_end[k] <= t_end - window) break;
    const double w = h.t_end[k] - h.t_start[k];
    m.fx += w * h.fx[k];
    m.fy += w * h.fy[k];
    m.y_fx += w * h.y_fx[k];
    m.x_fy += w * h.x_fy[k];
    span += w;
    first = k;
  }
  if (span > 0.0) {
    m.fx /= span;
    m.fy /= span;
    m.y_fx /= span;
    m.x_fy /= span;
  }
  if (spread)
    for (std::size_t k = first; k < h.size(); ++k)
      *spread = std::max(*spread, std::abs(h.fx[k] - m.fx));
  return m;
}

StaticStability static_stability(const RigidBlock& b, const ResultantLoad& load, double mu) {
  StaticStability s;
  s.toe_side = load.fx < 0.0 ? -1 : 1;
  const double side = s.toe_side;
  s.x_toe = side > 0 ? b.x_right : b.x_left;
  const double w = b.weight();
  s.normal = w - load.fy;
  s.horizontal = std::abs(load.fx);
  // Moments about the toe, positive when they tip the block over it (clockwise for the right
  // toe): the horizontal part of the load overturns, the weight and the vertical part resist.
  s.overturning = side * (load.y_fx - b.y_base * load.fx);
  s.resisting = side * (w * (s.x_toe - b.xc) + (load.x_fy - s.x_toe * load.fy));
  s.fs_overturning = s.overturning > 0.0 ? s.resisting / s.overturning : kNone;
  s.fs_sliding = s.horizontal > 0.0 ? mu * std::max(0.0, s.normal) / s.horizontal : kNone;
  const double width = b.base_width();
  const double area = width * b.thickness;
  if (s.normal > 0.0) {
    s.from_toe = (s.resisting - s.overturning) / s.normal;
    s.eccentricity = 0.5 * width - s.from_toe;
    if (std::abs(s.eccentricity) <= width / 6.0) {
      s.q_max = s.normal / area * (1.0 + 6.0 * std::abs(s.eccentricity) / width);
      s.q_min = s.normal / area * (1.0 - 6.0 * std::abs(s.eccentricity) / width);
    } else {
      // Outside the middle third the base lifts: a triangle of pressure over 3 a, a the
      // resultant's distance from the nearer edge.
      const double a = s.eccentricity > 0.0 ? s.from_toe : width - s.from_toe;
      s.q_max = a > 0.0 ? 2.0 * s.normal / (3.0 * a * b.thickness)
                        : std::numeric_limits<double>::infinity();
      s.q_min = 0.0;
    }
  } else {
    s.q_max = std::numeric_limits<double>::infinity();
    s.eccentricity = std::numeric_limits<double>::infinity();
  }
  return s;
}

SlidingResponse coulomb_sliding(const RigidBlock& b, const WallLoadHistory& h, double mu) {
  SlidingResponse r;
  double x = 0.0, v = 0.0;
  const double m = b.mass;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double f = h.fx[k];
    const double limit = mu * std::max(0.0, b.weight() - h.fy[k]);
    double left = h.t_end[k] - h.t_start[k];
    double t = h.t_start[k];
    while (left > 0.0) {
      if (v == 0.0) {
        if (std::abs(f) <= limit) break;   // sticks for the rest of the interval
        if (r.first_slip < 0.0) r.first_slip = t;
        // Starts to slide with f: it accelerates the whole interval.
        const double a = (f - std::copysign(limit, f)) / m;
        x += 0.5 * a * left * left;
        v = a * left;
        t += left;
        left = 0.0;
      } else {
        const double a = (f - std::copysign(limit, v)) / m;
        const double stop = (a * v < 0.0) ? -v / a : std::numeric_limits<double>::infinity();
        if (stop >= left) {
          x += v * left + 0.5 * a * left * left;
          v += a * left;
          t += left;
          left = 0.0;
        } else {
          x += v * stop + 0.5 * a * stop * stop;
          v = 0.0;
          t += stop;
          left -= stop;
        }
      }
      r.max_velocity = std::max(r.max_velocity, std::abs(v));
      if (std::abs(x) > r.max_displacement) {
        r.max_displacement = std::abs(x);
        r.time_of_max = t;
      }
    }
    // The slide goes on past the interval's end at a decelerating rate: the extreme of the
    // interval is at its end or at the stop, both taken above.
  }
  r.final_displacement = x;
  return r;
}

double rocking_impact_ratio(const RigidBlock& b, bool from_right) {
  const double c_old = from_right ? b.x_right : b.x_left;
  const double c_new = from_right ? b.x_left : b.x_right;
  const double dy = b.yc - b.y_base;
  const double dot = (b.xc - c_new) * (b.xc - c_old) + dy * dy;
  const double r_new2 = (b.xc - c_new) * (b.xc - c_new) + dy * dy;
  return (b.inertia_c + b.mass * dot) / (b.inertia_c + b.mass * r_new2);
}

namespace {

/// One side's pivot: I about it, the weight's moment arm R and the tipping angle alpha.
struct Pivot {
  double x = 0.0, inertia = 0.0, radius = 0.0, alpha = 0.0, uplift = 0.0;
};

Pivot pivot_of(const RigidBlock& b, bool right) {
  Pivot p;
  p.x = right ? b.x_right : b.x_left;
  const double dx = right ? p.x - b.xc : b.xc - p.x;   // horizontal arm of the weight
  const double dy = b.yc - b.y_base;
  p.radius = std::hypot(dx, dy);
  p.alpha = std::atan2(dx, dy);
  p.inertia = b.inertia_c + b.mass * p.radius * p.radius;
  p.uplift = b.weight() * dx;
  return p;
}

}  // namespace

RockingResponse housner_rocking(const RigidBlock& b, const WallLoadHistory& h, double max_step) {
  RockingResponse r;
  const Pivot right = pivot_of(b, true), left = pivot_of(b, false);
  r.alpha_right = right.alpha;
  r.alpha_left = left.alpha;
  r.uplift_right = right.uplift;
  r.uplift_left = left.uplift;
  const double w = b.weight();
  const double ratio_from_right = rocking_impact_ratio(b, true);
  const double ratio_from_left = rocking_impact_ratio(b, false);
  // A landing that leaves less than this rotation to come is rest.
  const double rest_angle = 1e-10;
  double theta = 0.0, omega = 0.0;
  for (std::size_t k = 0; k < h.size() && !r.overturned; ++k) {
    // The load's tipping moments about each corner (clockwise about the right one,
    // counter-clockwise about the left one).
    const double t_right =
        -moment_about(right.x, b.y_base, h.fx[k], h.fy[k], h.y_fx[k], h.x_fy[k]);
    const double t_left = moment_about(left.x, b.y_base, h.fx[k], h.fy[k], h.y_fx[k], h.x_fy[k]);
    const double span = h.t_end[k] - h.t_start[k];
    if (theta == 0.0 && omega == 0.0 && t_right <= right.uplift && t_left <= left.uplift)
      continue;   // resting on its base
    // theta'' on the side of theta (of omega at theta = 0, of the load at rest).
    auto accel = [&](double th, double om) {
      int side = th > 0.0 ? 1 : th < 0.0 ? -1 : om > 0.0 ? 1 : om < 0.0 ? -1 : 0;
      if (side == 0) side = t_right > right.uplift ? 1 : t_left > left.uplift ? -1 : 0;
      if (side > 0) return (t_right - w * right.radius * std::sin(right.alpha - th)) / right.inertia;
      if (side < 0) return -(t_left - w * left.radius * std::sin(left.alpha + th)) / left.inertia;
      return 0.0;
    };
    auto rk4 = [&](double th, double om, double dt, double& th1, double& om1) {
      const double k1t = om, k1o = accel(th, om);
      const double k2t = om + 0.5 * dt * k1o, k2o = accel(th + 0.5 * dt * k1t, k2t);
      const double k3t = om + 0.5 * dt * k2o, k3o = accel(th + 0.5 * dt * k2t, k3t);
      const double k4t = om + dt * k3o, k4o = accel(th + dt * k3t, k4t);
      th1 = th + dt / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
      om1 = om + dt / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
    };
    const int n = std::max(1, static_cast<int>(std::ceil(span / max_step)));
    const double dt = span / n;
    double t = h.t_start[k];
    double remaining = span;
    int guard = 0;
    const int guard_limit = 100 * n + 1000;
    while (remaining > 1e-15 * span && !r.overturned && ++guard < guard_limit) {
      if (theta == 0.0 && omega == 0.0 && t_right <= right.uplift && t_left <= left.uplift)
        break;   // back at rest for the rest of the row
      if (theta == 0.0 && omega == 0.0 && r.first_uplift < 0.0) r.first_uplift = t;
      const double step = std::min(dt, remaining);
      double th1 = 0.0, om1 = 0.0;
      rk4(theta, omega, step, th1, om1);
      const bool crossed = (theta > 0.0 && th1 < 0.0) || (theta < 0.0 && th1 > 0.0) ||
                           (theta == 0.0 && omega != 0.0 && th1 * omega < 0.0);
      if (!crossed) {
        theta = th1;
        omega = om1;
        t += step;
        remaining -= step;
      } else {
        // Find the landing by bisection of the step, land, and go on with the rest.
        double lo = 0.0, hi = step;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          double thm = 0.0, omm = 0.0;
          rk4(theta, omega, mid, thm, omm);
          const bool past = (theta > 0.0 && thm < 0.0) || (theta < 0.0 && thm > 0.0) ||
                            (theta == 0.0 && thm * omega < 0.0);
          (past ? hi : lo) = mid;
        }
        double thl = 0.0, oml = 0.0;
        rk4(theta, omega, hi, thl, oml);
        const bool from_right = theta > 0.0 || (theta == 0.0 && omega > 0.0);
        const double ratio = from_right ? ratio_from_right : ratio_from_left;
        // A landing from the right corner comes with omega < 0 and goes on rotating the same
        // way about the left one (and the other way round).
        omega = std::max(0.0, ratio) * oml;
        theta = 0.0;
        ++r.impacts;
        t += hi;
        remaining -= hi;
        const Pivot& next = omega < 0.0 ? left : right;
        if (0.5 * next.inertia * omega * omega < rest_angle * next.uplift) omega = 0.0;
      }
      if (std::abs(theta) > r.max_rotation) {
        r.max_rotation = std::abs(theta);
        r.time_of_max = t;
      }
      if (theta > 0.0) r.max_right = std::max(r.max_right, theta);
      if (theta < 0.0) r.max_left = std::max(r.max_left, -theta);
      if ((theta > 0.0 && theta >= right.alpha) || (theta < 0.0 && -theta >= left.alpha)) {
        r.overturned = true;
        r.overturned_at = t;
      }
    }
    if (guard >= guard_limit) r.truncated = true;
  }
  return r;
}

double rocking_impulse_factor(const RockingResponse& r) {
  if (r.overturned) return 1.0;
  double fs = kNone;
  for (const auto& [theta, alpha] : {std::pair{r.max_right, r.alpha_right},
                                     std::pair{r.max_left, r.alpha_left}}) {
    if (!(theta > 0.0)) continue;
    const double reached = std::cos(alpha - std::min(theta, alpha)) - std::cos(alpha);
    fs = std::min(fs, reached > 0.0 ? std::sqrt((1.0 - std::cos(alpha)) / reached) : kNone);
  }
  return fs;
}

}  // namespace iw
