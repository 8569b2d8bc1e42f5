// Design codes (see design_code.h). Values and their status follow
// standards/README.md; every unconfirmed value is marked in its check.
#include "standards/design_code.h"

#include "core/error.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>

namespace iw::standards {

Check make_check(std::string name, double demand, double capacity, std::string unit,
                 std::string clause, bool unconfirmed, std::string note) {
  Check c;
  c.name = std::move(name);
  c.demand = demand;
  c.capacity = capacity;
  c.utilization = capacity > 0.0 ? demand / capacity : std::numeric_limits<double>::infinity();
  c.pass = c.utilization <= 1.0;
  c.unit = std::move(unit);
  c.clause = std::move(clause);
  c.unconfirmed = unconfirmed;
  c.note = std::move(note);
  return c;
}

Risk risk_from_name(const std::string& name) {
  if (name == "high") return Risk::high;
  if (name == "medium") return Risk::medium;
  if (name == "low") return Risk::low;
  throw InputError("risk level '" + name + "': allowed high, medium, low");
}

const char* risk_name(Risk r) {
  switch (r) {
    case Risk::high: return "high";
    case Risk::medium: return "medium";
    case Risk::low: return "low";
  }
  return "?";
}

const char* nbr11682_degree_of_safety(Risk r) {
  switch (r) {
    case Risk::high:
      return "high: immediate proximity of dwellings, industry, bridges, urban roads and "
             "railways";
    case Risk::medium:
      return "medium: as high, with a non-permanent safety area between slope and occupation; "
             "roads outside urban areas";
    case Risk::low:
      return "low: where procedures exist to prevent accidents (roads, tunnels under "
             "construction, mines, construction sites)";
  }
  return "?";
}

namespace {

// EN 1992-1-1 table 3.1: fck, fctm [MPa], Ecm [GPa].
struct ClassRow {
  const char* name;
  double fck, fctm, ecm;
};
constexpr ClassRow kClasses[] = {{"C20/25", 20, 2.2, 30}, {"C25/30", 25, 2.6, 31},
                                 {"C30/37", 30, 2.9, 33}, {"C35/45", 35, 3.2, 34},
                                 {"C40/50", 40, 3.5, 35}, {"C45/55", 45, 3.8, 36},
                                 {"C50/60", 50, 4.1, 37}};

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

ConcreteClass concrete_class(const std::string& name) {
  for (const auto& c : kClasses)
    if (name == c.name) return {c.name, c.fck * 1e6, c.fctm * 1e6, c.ecm * 1e9};
  std::string list;
  for (const auto& c : kClasses) list += std::string(list.empty() ? "" : ", ") + c.name;
  throw InputError("concrete class '" + name + "': allowed " + list);
}

std::vector<std::string> concrete_class_names() {
  std::vector<std::string> out;
  for (const auto& c : kClasses) out.emplace_back(c.name);
  return out;
}

std::vector<Check> concrete_stress_checks(const DesignInputs& in, const DesignResults& r) {
  const ConcreteClass c = concrete_class(in.concrete);
  const double ftd = 0.7 * c.fctm / in.gamma_c;   // fctk,0.05 = 0.7 fctm
  const double fcd = c.fck / in.gamma_c;
  // The section's stress is the check; the nodal peak beside it says how local the field is.
  auto local = [](double peak, bool at_corner) {
    std::string s = "largest nodal value " + fixed(peak / 1e6, 2) + " MPa";
    if (at_corner)
      s += ", at a corner where the elastic stress is singular (it grows as the mesh is "
           "refined)";
    return s + ": local, not the section's";
  };
  auto section = [&](double t) {
    return "at the " + r.section_name + " section, t = " + fixed(t, 3) +
           " s, from its N and M over a linear stress distribution; ";
  };
  const bool s = r.section_computed;
  std::vector<Check> out;
  out.push_back(make_check(
      "concrete tension", s ? r.section_tension : r.max_principal_tension, ftd, "Pa",
      "EN 1992-1-1 3.1.2 table 3.1 (fctk,0.05 = 0.7 fctm = " + fixed(0.7 * c.fctm / 1e6, 2) +
          " MPa, " + c.name + "), gamma_c = " + fixed(in.gamma_c, 2),
      false,
      s ? section(r.section_tension_time) + local(r.max_principal_tension, r.tension_at_corner)
        : "nodal peak (no section on the base)" +
              std::string(r.tension_at_corner ? ", at a singular corner: an indicator" : "")));
  out.push_back(make_check(
      "concrete compression", s ? r.section_compression : r.max_principal_compression, fcd, "Pa",
      "EN 1992-1-1 3.1.6 (fcd = fck / gamma_c, fck = " + fixed(c.fck / 1e6, 0) + " MPa, " +
          c.name + ")",
      false,
      s ? section(r.section_compression_time) +
              local(r.max_principal_compression, r.compression_at_corner)
        : "nodal peak (no section on the base)" +
              std::string(r.compression_at_corner ? ", at a singular corner: an indicator" : "")));
  return out;
}

namespace {

std::string list_cases(const std::vector<StaticCase>& cases, double StaticCase::*value,
                       int digits) {
  std::string out;
  for (const StaticCase& c : cases) {
    if (!out.empty()) out += "; ";
    const double v = c.*value;
    out += c.name + " " + (v >= 1e29 ? std::string("(no demand)") : fixed(v, digits));
  }
  return out;
}

/// The case with the smallest (largest when `largest`) value.
const StaticCase* governing_case(const std::vector<StaticCase>& cases, double StaticCase::*value,
                                 bool largest) {
  const StaticCase* g = nullptr;
  for (const StaticCase& c : cases)
    if (!g || (largest ? std::abs(c.*value) > std::abs(*g.*value) : c.*value < *g.*value)) g = &c;
  return g;
}

Check not_checked(std::string name, std::string unit, std::string clause, std::string why) {
  Check c = make_check(std::move(name), 0.0, 1.0, std::move(unit), std::move(clause));
  c.utilization = 0.0;
  c.pass = true;
  c.note = "not checked: " + std::move(why);
  return c;
}

}  // namespace

/// A factor-of-safety check: demand = the required factor, capacity = fs, kept in
/// [1e-3, 1e30] so that neither the factor nor the utilization is 0 or infinite.
Check factor_check(std::string name, double required, double fs, const std::string& clause,
                   bool unconfirmed, std::string note) {
  if (!(fs >= 1e-3)) {
    note += "; FS below 1e-3 (" + std::string(std::isnan(fs) ? "undefined" : fixed(fs, 4)) +
            ": nothing resists) shown as 1e-3";
    fs = 1e-3;
  }
  return make_check(std::move(name), required, std::min(fs, 1e30), "-", clause, unconfirmed,
                    std::move(note));
}

namespace {

// The static checks on the static load cases: overturning, sliding, the resultant in the middle
// third and (when the scene gives a bearing capacity) bearing.
void static_stability_checks(const DesignInputs& in, const DesignResults& r,
                             const StabilityFactors& f, std::vector<Check>& out) {
  const std::string practice = "retaining-wall practice (docs/design-checks.md)";
  const StaticCase* ot = governing_case(r.static_cases, &StaticCase::fs_overturning, false);
  out.push_back(factor_check("overturning (static)", f.overturning, ot->fs_overturning,
                             f.clause_overturning, f.unconfirmed_overturning,
                             "FS = resisting / overturning moment about the toe, governing: " +
                                 ot->name + " (" +
                                 list_cases(r.static_cases, &StaticCase::fs_overturning, 2) +
                                 ")"));
  const StaticCase* sl = governing_case(r.static_cases, &StaticCase::fs_sliding, false);
  out.push_back(factor_check("sliding (static)", f.sliding, sl->fs_sliding, f.clause_sliding,
                             f.unconfirmed_sliding,
                             "FS = mu N / H, mu = " + fixed(in.base_friction, 2) +
                                 ", governing: " + sl->name + " (" +
                                 list_cases(r.static_cases, &StaticCase::fs_sliding, 2) + ")"));
  const StaticCase* ex = governing_case(r.static_cases, &StaticCase::eccentricity, true);
  const double e = std::abs(ex->eccentricity);
  out.push_back(make_check("resultant in the middle third", std::isfinite(e) ? e : 1e30,
                           r.base_width / 6.0, "m", practice + ": no tension under the base",
                           false,
                           "eccentricity of the base resultant, governing: " + ex->name +
                               " (limit B/6 = " + fixed(r.base_width / 6.0, 3) + " m)"));
  if (in.bearing_capacity > 0.0) {
    const StaticCase* bq = governing_case(r.static_cases, &StaticCase::q_max, true);
    const bool off_base = !std::isfinite(bq->q_max);
    const double fs = off_base ? 0.0 : bq->q_max > 0.0 ? in.bearing_capacity / bq->q_max : 1e30;
    out.push_back(factor_check("bearing", f.bearing, fs, f.clause_bearing,
                               f.unconfirmed_bearing,
                               "FS = q_ult / q_max, q_ult = " +
                                   fixed(in.bearing_capacity / 1e3, 0) +
                                   " kPa (designer's input), q_max = " +
                                   (off_base ? std::string("unbounded (the resultant falls "
                                                           "outside the base)")
                                             : fixed(bq->q_max / 1e3, 1) + " kPa") +
                                   ", governing: " + bq->name));
  } else {
    out.push_back(not_checked("bearing", "-", f.clause_bearing,
                              "no bearing capacity given ([design] bearing_capacity)"));
  }
}

// The impact checks when the run had the wall on a frictional base: its own slide and tilt are
// the demands.
void run_impact_checks(const DesignInputs& in, const DesignResults& r, const StabilityFactors& f,
                       std::vector<Check>& out) {
  const std::string housner = "Housner (1963) rocking block";
  const std::string run = "the run, the wall on its frictional base";
  out.push_back(make_check(
      "sliding (impact)", r.impact.slide_max, in.allowed_slide, "m",
      run + ", designer's allowed slide", false,
      "the base's largest slide in the run (" + fixed(r.impact.run_slide_final, 3) +
          " m at the end), mu = " + fixed(in.base_friction, 2) +
          "; as a rigid Coulomb block under the same loads: " + fixed(r.impact.rigid_slide, 3) +
          " m"));
  out.push_back(make_check(
      "rocking (impact)", r.impact.rotation_max, in.allowed_rotation, "rad",
      run + ", designer's allowed rotation", false,
      "the base's largest tilt in the run (elastic tilt on the foundation included), up to " +
          fixed(100.0 * r.impact.run_uplift, 0) + " % of the base lifted; as Housner's rigid "
          "block under the same loads: " + fixed(r.impact.rigid_rotation, 4) + " rad"));
  out.push_back(factor_check(
      "overturning (impact)", f.overturning, r.impact.fs_overturning,
      run + "; " + housner + "; " + f.clause_overturning, f.unconfirmed_overturning,
      std::string(r.impact.overturned ? "the wall tipped past its tipping angle in the run: "
                                      : "") +
          "FS = the factor on the rocks' impulses that would just tip it over, from the "
          "energy the run's largest tilt took (docs/design-checks.md); tipping angle " +
          fixed(r.impact.tipping_angle, 3) + " rad, largest tilt " +
          fixed(r.impact.rotation_max, 4) + " rad"));
}

// The impact checks of the wall as a rigid block under the rocks' load history: a Coulomb
// sliding block, and Housner's rocking block.
void rigid_impact_checks(const DesignInputs& in, const DesignResults& r, const StabilityFactors& f,
                         std::vector<Check>& out) {
  const std::string newmark = "Coulomb sliding block (Newmark 1965), designer's allowed slide";
  const std::string housner = "Housner (1963) rocking block";
  bool steady_slides = false;
  for (const StaticCase& c : r.static_cases)
    steady_slides = steady_slides || (c.name == "rocks at rest" && c.fs_sliding < 1.0);
  out.push_back(make_check("sliding (impact)", r.impact.slide_max, in.allowed_slide, "m", newmark,
                           false,
                           "the wall as a rigid block on a base of mu = " +
                               fixed(in.base_friction, 2) +
                               " under the rocks' load history, its toe held from rocking" +
                               (steady_slides ? "; the rocks' thrust at rest alone exceeds the "
                                                "base friction, so the block does not stop: the "
                                                "figure is its slide over the run"
                                              : "")));
  out.push_back(make_check("rocking (impact)", r.impact.rotation_max, in.allowed_rotation, "rad",
                           housner + ", designer's allowed rotation", false,
                           "rotation about a base corner under the rocks' load history, the "
                           "base held from sliding"));
  out.push_back(factor_check(
      "overturning (impact)", f.overturning, r.impact.fs_overturning,
      housner + "; " + f.clause_overturning, f.unconfirmed_overturning,
      std::string(r.impact.overturned ? "the block overturned: " : "") +
          "FS = the factor on the rocks' impulses that would just tip it over, from the energy "
          "its largest rotation took (docs/design-checks.md); tipping angle " +
          fixed(r.impact.tipping_angle, 3) + " rad, largest rotation " +
          fixed(r.impact.rotation_max, 4) + " rad" + (r.impact.note.empty() ? "" : "; ") +
          r.impact.note));
}

}  // namespace

std::vector<Check> stability_checks(const DesignInputs& in, const DesignResults& r,
                                    const StabilityFactors& f) {
  std::vector<Check> out;
  if (r.static_cases.empty()) {
    out.push_back(not_checked("overturning (static)", "-", f.clause_overturning,
                              "no static load case"));
    out.push_back(not_checked("sliding (static)", "-", f.clause_sliding, "no static load case"));
  } else {
    static_stability_checks(in, r, f, out);
  }
  const std::string newmark = "Coulomb sliding block (Newmark 1965), designer's allowed slide";
  const std::string housner = "Housner (1963) rocking block";
  if (!r.impact.computed) {
    out.push_back(not_checked("sliding (impact)", "m", newmark, r.impact.note));
    out.push_back(not_checked("rocking (impact)", "rad", housner, r.impact.note));
    out.push_back(not_checked("overturning (impact)", "-", housner, r.impact.note));
  } else if (r.impact.from_run) {
    run_impact_checks(in, r, f, out);
  } else {
    rigid_impact_checks(in, r, f, out);
  }
  return out;
}

std::vector<Check> height_checks(const DesignInputs& in, const DesignResults& r,
                                 const std::string& clause) {
  std::vector<Check> out;
  const double rise = std::max(0.0, r.highest_rock_at_wall - r.wall_base_level);
  out.push_back(make_check("height", rise + in.freeboard, r.wall_height, "m", clause, false,
                           "highest rock point at the wall " + fixed(rise, 3) +
                               " m above the base + freeboard " + fixed(in.freeboard, 2) + " m"));
  Check passed = make_check("rocks passed", r.rocks_passed, 0.0, "rocks", clause);
  passed.utilization = r.rocks_passed > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  passed.pass = r.rocks_passed == 0;
  out.push_back(passed);
  return out;
}

namespace {

class Nbr11682 : public DesignCode {
 public:
  std::string name() const override { return "ABNT NBR 11682"; }
  std::vector<Check> checks(const DesignInputs& in, const DesignResults& r) const override {
    std::vector<Check> out = concrete_stress_checks(in, r);
    // 2009 retaining walls: overturning >= 2.0, sliding >= 1.5, bearing >= 3.0 (UNCONFIRMED,
    // editable).
    StabilityFactors f;
    f.unconfirmed_overturning = !in.factor_overturning;
    f.unconfirmed_sliding = !in.factor_sliding;
    f.unconfirmed_bearing = !in.factor_bearing;
    f.overturning = in.factor_overturning.value_or(2.0);
    f.sliding = in.factor_sliding.value_or(1.5);
    f.bearing = in.factor_bearing.value_or(3.0);
    f.clause_overturning = f.unconfirmed_overturning
                               ? "NBR 11682:2009, retaining walls (default 2.0)"
                               : "designer's factor";
    f.clause_sliding = f.unconfirmed_sliding ? "NBR 11682:2009, retaining walls (default 1.5)"
                                             : "designer's factor";
    f.clause_bearing = f.unconfirmed_bearing ? "NBR 11682:2009, retaining walls (default 3.0)"
                                             : "designer's factor";
    for (Check& c : stability_checks(in, r, f)) out.push_back(std::move(c));
    for (Check& c : height_checks(in, r, "NBR 11682, impact walls (trajectory and height)"))
      out.push_back(std::move(c));
    if (in.design_volume > 0.0) {
      out.push_back(make_check(
          "accumulation", in.design_volume * in.storage_factor, r.retained_volume, "m3/m",
          "NBR 11682, impact walls (total storage factor " + fixed(in.storage_factor, 2) +
              ", designer's input)",
          false, "capacity shown by the run: the rock volume it retained"));
    } else {
      Check c = make_check("accumulation", 0.0, r.retained_volume, "m3/m",
                           "NBR 11682, impact walls");
      c.pass = true;
      c.utilization = 0.0;
      c.note = "not checked: no design volume given";
      out.push_back(c);
    }
    return out;
  }
};

class Uni11211 : public DesignCode {
 public:
  std::string name() const override { return "UNI 11211-4"; }
  std::vector<Check> checks(const DesignInputs& in, const DesignResults& r) const override {
    std::vector<Check> out = concrete_stress_checks(in, r);
    StabilityFactors f;
    f.overturning = in.factor_overturning.value_or(1.5);
    f.sliding = in.factor_sliding.value_or(1.3);
    f.bearing = in.factor_bearing.value_or(3.0);
    f.clause_overturning = f.clause_sliding = f.clause_bearing =
        "designer's factor (UNI 11211-4 gives none for the wall)";
    f.unconfirmed_overturning = !in.factor_overturning;
    f.unconfirmed_sliding = !in.factor_sliding;
    f.unconfirmed_bearing = !in.factor_bearing;
    for (Check& c : stability_checks(in, r, f)) out.push_back(std::move(c));
    // Design energy: m_d = V gamma gamma_vol gamma_gamma / g, v_d = v_95 gamma_Tr gamma_Dp.
    const double g = 9.81;
    const double m_d = in.design_block_volume * in.block_unit_weight * in.gamma_vol *
                       in.gamma_gamma / g;
    const double v_d = r.speed_95 * in.gamma_tr * in.gamma_dp;
    const double e_d = 0.5 * m_d * v_d * v_d;
    if (in.wall_energy_capacity > 0.0 && in.design_block_volume > 0.0) {
      out.push_back(make_check("design energy", e_d, in.wall_energy_capacity, "J",
                               "UNI 11211-4 (E_d = 1/2 m_d v_d^2, 95th percentile velocity)",
                               true,
                               "m_d = " + fixed(m_d, 1) + " kg, v_d = " + fixed(v_d, 2) + " m/s"));
    } else {
      Check c = make_check("design energy", e_d, 0.0, "J", "UNI 11211-4");
      c.pass = true;
      c.utilization = 0.0;
      c.note = "not checked: no design block volume or wall energy capacity given";
      out.push_back(c);
    }
    // Height: H >= H_d + f_min, f_min >= 0.5 m.
    DesignInputs uni = in;
    uni.freeboard = std::max(in.freeboard, 0.5);
    for (Check& c : height_checks(uni, r, "UNI 11211-4 (H >= H_d + f_min, f_min >= 0.5 m)"))
      out.push_back(std::move(c));
    return out;
  }
};

}  // namespace

std::unique_ptr<DesignCode> make_design_code(const std::string& id) {
  if (id == "nbr11682") return std::make_unique<Nbr11682>();
  if (id == "uni11211-4") return std::make_unique<Uni11211>();
  throw InputError("design code '" + id + "': allowed nbr11682, uni11211-4");
}

}  // namespace iw::standards
