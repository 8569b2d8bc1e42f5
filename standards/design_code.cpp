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
  // Each peak has its own node: the note goes with the check whose peak sits at the corner.
  auto where = [](bool at_corner) {
    return at_corner ? std::string("the peak sits at a corner where the elastic stress is "
                                   "singular: it grows as the mesh is refined, read it as an "
                                   "indicator")
                     : std::string();
  };
  std::vector<Check> out;
  out.push_back(make_check("concrete tension", r.max_principal_tension, ftd, "Pa",
                           "EN 1992-1-1 3.1.2 table 3.1 (fctk,0.05 = 0.7 fctm = " +
                               fixed(0.7 * c.fctm / 1e6, 2) + " MPa, " + c.name +
                               "), gamma_c = " + fixed(in.gamma_c, 2),
                           false, where(r.tension_at_corner)));
  out.push_back(make_check("concrete compression", r.max_principal_compression, fcd, "Pa",
                           "EN 1992-1-1 3.1.6 (fcd = fck / gamma_c, fck = " +
                               fixed(c.fck / 1e6, 0) + " MPa, " + c.name + ")",
                           false, where(r.compression_at_corner)));
  return out;
}

Check overturning_check(const DesignResults& r, double required, const std::string& clause,
                        bool unconfirmed) {
  double fs = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < r.base_normal.size() && k < r.base_moment.size(); ++k) {
    const double m = std::abs(r.base_moment[k]);
    // A net pull on the base (N < 0) leaves nothing to resist: FS = 0.
    if (m > 0.0) fs = std::min(fs, std::max(0.0, r.base_normal[k]) * 0.5 * r.base_width / m);
  }
  if (!std::isfinite(fs)) fs = 1e30;   // no moment at all
  return make_check("overturning", required, fs, "-", clause, unconfirmed,
                    "FS = N (B/2) / |M| about the base centre, the smallest over the run");
}

Check sliding_check(const DesignResults& r, double mu, double required, const std::string& clause,
                    bool unconfirmed) {
  double fs = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < r.base_normal.size() && k < r.base_shear.size(); ++k) {
    const double v = std::abs(r.base_shear[k]);
    if (v > 0.0) fs = std::min(fs, mu * std::max(0.0, r.base_normal[k]) / v);
  }
  if (!std::isfinite(fs)) fs = 1e30;
  return make_check("sliding", required, fs, "-", clause, unconfirmed,
                    "FS = mu N / |V|, mu = " + fixed(mu, 2) + ", the smallest over the run");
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
    // 2009 retaining walls: overturning >= 2.0, sliding >= 1.5 (UNCONFIRMED, editable).
    const bool ot_default = !in.factor_overturning, sl_default = !in.factor_sliding;
    out.push_back(overturning_check(r, in.factor_overturning.value_or(2.0),
                                    ot_default ? "NBR 11682:2009, retaining walls (default 2.0)"
                                               : "designer's factor",
                                    ot_default));
    out.push_back(sliding_check(r, in.base_friction, in.factor_sliding.value_or(1.5),
                                sl_default ? "NBR 11682:2009, retaining walls (default 1.5)"
                                           : "designer's factor",
                                sl_default));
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
    out.push_back(overturning_check(r, in.factor_overturning.value_or(1.5),
                                    "designer's factor (UNI 11211-4 gives none for the wall)",
                                    !in.factor_overturning));
    out.push_back(sliding_check(r, in.base_friction, in.factor_sliding.value_or(1.3),
                                "designer's factor (UNI 11211-4 gives none for the wall)",
                                !in.factor_sliding));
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
