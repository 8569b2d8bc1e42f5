// Each design check explained for its page of the report (workflows/design.h, explain_checks): what
// governs it, and what the designer could change for it to pass.
#include "workflows/design.h"

#include "core/stability/rigid_block.h"
#include "standards/design_code.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>

namespace iw {

namespace {

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// The smallest x in [lo, hi] with ok(x) for an ok() monotone in x (false below, true above),
/// by bisection to a relative 1e-4; NaN when ok(hi) is false.
double smallest_passing(double lo, double hi, const std::function<bool(double)>& ok) {
  if (!ok(hi)) return std::numeric_limits<double>::quiet_NaN();
  if (ok(lo)) return lo;
  for (int i = 0; i < 60 && hi - lo > 1e-4 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? hi : lo) = mid;
  }
  return hi;
}

/// The load history scaled by s (every row's force and moment sums).
WallLoadHistory scaled(const WallLoadHistory& h, double s) {
  WallLoadHistory out = h;
  for (auto* v : {&out.fx, &out.fy, &out.y_fx, &out.x_fy})
    for (double& x : *v) x *= s;
  return out;
}

/// The base width at which the section's edge stress under N and M (t thick) is f:
/// 6 |M| / (B^2 t) -+ N / (B t) = f, the positive root of f t B^2 +- N B - 6 |M| = 0
/// (sign +1: tension, -1: compression).
double width_for_edge_stress(double n, double m, double t, double f, double sign) {
  const double a = f * t, b = sign * n, c = -6.0 * std::abs(m);
  return (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

const standards::StaticCase* governing_case(const standards::DesignResults& r,
                                            double standards::StaticCase::*factor) {
  const standards::StaticCase* worst = nullptr;
  for (const auto& c : r.static_cases)
    if (!worst || c.*factor < worst->*factor) worst = &c;
  return worst;
}

// The concrete tension and compression checks: the section's N and M at the peak, and the
// base width (and concrete class) that would carry them.
void explain_concrete(const standards::Check& c, const standards::DesignResults& r,
                      const standards::DesignInputs& in, CheckExplanation& e) {
  const bool tension = c.name == "concrete tension";
  if (r.section_computed) {
    const double n = tension ? r.section_tension_normal : r.section_compression_normal;
    const double m = tension ? r.section_tension_moment : r.section_compression_moment;
    const double t = tension ? r.section_tension_time : r.section_compression_time;
    e.governing = "The " + r.section_name + " section at t = " + num(t, 4) + " s: N = " +
                  num(n / 1e3) + " kN/m (compression positive), M = " + num(m / 1e3) +
                  " kN m/m over a base " + num(r.base_width) + " m wide give an edge " +
                  (tension ? "tension" : "compression") + " of " + num(c.demand / 1e6) +
                  " MPa against " + num(c.capacity / 1e6) + " MPa.";
    if (!c.pass) {
      const double width = width_for_edge_stress(n, m, r.section_thickness, c.capacity,
                                                 tension ? 1.0 : -1.0);
      e.remedy = "Under the same N and M, a base " + num(width) + " m wide keeps the edge " +
                 (tension ? "tension" : "compression") + " within " + num(c.capacity / 1e6) +
                 " MPa";
      if (tension) {
        // The concrete class whose design tensile strength covers the stress at this width.
        const double fctm = c.demand * in.gamma_c / 0.7;
        std::string cls;
        for (const std::string& name : standards::concrete_class_names())
          if (cls.empty() && standards::concrete_class(name).fctm >= fctm) cls = name;
        e.remedy += cls.empty() ? "; no class up to C50/60 has fctm >= " + num(fctm / 1e6) +
                                      " MPa (reinforce the base, or lower the impact)"
                                : "; at this width, concrete " + cls + " would carry it";
      }
      e.remedy += ". The section's N and M also follow the contact stiffness (see its "
                  "sensitivity).";
    }
  } else {
    e.governing = "The largest nodal principal stress over the run: " + num(c.demand / 1e6) +
                  " MPa (the scene has no base section to read).";
  }
}

// The static checks of the wall as a rigid block: overturning, sliding, the resultant in the
// middle third and the bearing pressure.
void explain_static(const standards::Check& c, const standards::DesignResults& r,
                    const standards::DesignInputs& in, const StabilityDetail& st,
                    CheckExplanation& e) {
  if (c.name == "overturning (static)" || c.name == "sliding (static)") {
    const bool over = c.name == "overturning (static)";
    const standards::StaticCase* g = governing_case(
        r, over ? &standards::StaticCase::fs_overturning : &standards::StaticCase::fs_sliding);
    const bool rest = !g || g->name == "rocks at rest";
    const StaticStability& s = rest ? st.rest : st.design;
    e.governing = "The static case \"" + (g ? g->name : std::string("rocks at rest")) +
                  "\": the rocks push with H = " + num(s.horizontal / 1e3) + " kN/m on the " +
                  num(st.block.weight() / 1e3) + " kN/m wall; FS = " + num(c.capacity) +
                  " against " + num(c.demand) + ".";
    if (!c.pass) {
      if (over)
        e.remedy = "FS " + num(c.demand) + " needs a resisting moment of " +
                   num(c.demand * s.overturning / 1e3) + " kN m/m about the toe (now " +
                   num(s.resisting / 1e3) + "): a heavier or wider section, or an anchored base.";
      else
        e.remedy = "FS " + num(c.demand) + " needs a base normal force of " +
                   num(c.demand * s.horizontal / std::max(st.base_friction, 1e-12) / 1e3) +
                   " kN/m at mu = " + num(st.base_friction) + " (now " + num(s.normal / 1e3) +
                   "), or a shear key or anchors.";
    }
  } else if (c.name == "resultant in the middle third") {
    e.governing = "The largest eccentricity of the base resultant over the static cases: " +
                  num(c.demand) + " m from the base's centre, against B/6 = " +
                  num(c.capacity) + " m.";
    if (!c.pass)
      e.remedy = "The resultant must come " + num(c.demand - c.capacity) +
                 " m nearer the centre: more weight over the heel, or a base at least " +
                 num(6.0 * c.demand) + " m wide at the same resultant.";
  } else {   // bearing
    e.governing = in.bearing_capacity > 0.0
                      ? "The largest base pressure over the static cases against the bearing "
                        "capacity over its factor."
                      : "Not checked: the scene gives no bearing capacity ([design] "
                        "bearing_capacity).";
    if (!c.pass) e.remedy = "A wider base spreads the pressure; or improve the foundation.";
  }
}

// The impact checks of the wall as a rigid block under the rocks' recorded load: sliding,
// rocking and overturning, with the base friction or the share of the load that would pass.
void explain_impact(const standards::Check& c, const CoupledRunResult& run,
                    const StabilityDetail& st, CheckExplanation& e) {
  if (c.name == "sliding (impact)") {
    e.governing = "The wall as a Coulomb block on its foundation (mu = " +
                  num(st.base_friction) + ") under the rocks' recorded load history: it slides " +
                  num(c.demand) + " m against " + num(c.capacity) + " m allowed.";
    if (!c.pass && st.impact_computed && !run.wall_load.fx.empty()) {
      const double mu = smallest_passing(st.base_friction, 10.0, [&](double m) {
        return coulomb_sliding(st.block, run.wall_load, m).max_displacement <= c.capacity;
      });
      e.remedy = std::isfinite(mu)
                     ? "A base friction of mu >= " + num(mu) +
                           " (a shear key, a rough cast joint) keeps the slide within " +
                           num(c.capacity) + " m under the same loads."
                     : "No base friction up to mu = 10 keeps the slide within " +
                           num(c.capacity) + " m: anchor the wall to its foundation.";
    }
    return;
  }
  const bool rocking = c.name == "rocking (impact)";
  e.governing = rocking ? "The wall as Housner's rocking block under the rocks' recorded load "
                          "history: its largest rotation is " + num(c.demand) + " rad against " +
                          num(c.capacity) + " rad allowed."
                        : "The factor on the rocks' impulses that would just tip the wall "
                          "over (1: it tipped over in the run): " + num(c.capacity) +
                          " against " + num(c.demand) + " required.";
  if (!c.pass && st.impact_computed && !run.wall_load.fx.empty()) {
    const double limit = rocking ? c.capacity : 0.0;
    // The largest share of the rocks' load the block holds (within the allowed rotation, or
    // without overturning, with the code's factor on it).
    const double s = smallest_passing(0.0, 1.0, [&](double x) {
      const RockingResponse rr = housner_rocking(st.block, scaled(run.wall_load, 1.0 - x));
      return rocking ? !rr.overturned && rr.max_rotation <= limit
                     : rocking_impulse_factor(rr) >= c.demand;
    });
    const double share = std::isfinite(s) ? 1.0 - s : 0.0;
    e.remedy = "The wall holds " + num(100.0 * share) + " % of the rocks' load " +
               (rocking ? "within the allowed rotation" : "with the required factor") +
               ": a wider base or a heavier section raises its tipping angle and weight; "
               "or anchor it.";
  }
}

// The checks of the rocks themselves: the height passed (and the rocks over the wall), and the
// accumulation volume.
void explain_rocks(const standards::Check& c, const standards::DesignResults& r,
                   const standards::DesignInputs& in, CheckExplanation& e) {
  if (c.name == "height" || c.name == "rocks passed") {
    const double need = r.highest_rock_at_wall - r.wall_base_level + in.freeboard;
    e.governing = "The rocks' highest point over the wall: " +
                  num(r.highest_rock_at_wall - r.wall_base_level) + " m above its base; " +
                  std::to_string(r.rocks_passed) + " rocks passed it.";
    if (!c.pass)
      e.remedy = "A wall " + num(need) + " m high (the highest rock point plus the freeboard " +
                 num(in.freeboard) + " m; now " + num(r.wall_height) + " m).";
  } else {   // accumulation
    e.governing = in.design_volume > 0.0
                      ? "The design volume times the storage factor, " + num(c.demand) +
                            " m3/m, against the rock volume the run retained, " +
                            num(c.capacity) + " m3/m (what the zone showed it holds)."
                      : "Not checked: the scene gives no design volume ([design] "
                        "design_volume).";
    if (!c.pass)
      e.remedy = num(c.demand - c.capacity) +
                 " m3/m more room: a longer zone or a higher wall.";
  }
}

}  // namespace

std::vector<CheckExplanation> explain_checks(const CoupledRunResult& run, const DesignOutcome& d) {
  const standards::DesignResults& r = d.results;
  const standards::DesignInputs& in = d.inputs;
  const StabilityDetail& st = d.stability;
  std::vector<CheckExplanation> out;
  for (const standards::Check& c : d.checks) {
    CheckExplanation e;
    e.name = c.name;
    const std::string& n = c.name;
    if (n == "concrete tension" || n == "concrete compression")
      explain_concrete(c, r, in, e);
    else if (n == "overturning (static)" || n == "sliding (static)" ||
             n == "resultant in the middle third" || n == "bearing")
      explain_static(c, r, in, st, e);
    else if (n == "sliding (impact)" || n == "rocking (impact)" || n == "overturning (impact)")
      explain_impact(c, run, st, e);
    else if (n == "height" || n == "rocks passed" || n == "accumulation")
      explain_rocks(c, r, in, e);
    else
      e.governing = c.note.empty() ? c.clause : c.note;
    if (e.remedy.empty() && c.pass)
      e.remedy = "Passes: utilization " + num(c.utilization) + ".";
    out.push_back(e);
  }
  return out;
}

}  // namespace iw
