// Design codes: a code takes the design inputs (from the scene and the user) and the figures a
// run produced, and returns checks. Each check states its demand, capacity, utilization,
// verdict, unit and the clause or source it comes from; values a code gives but the sources
// could not confirm (standards/README.md) are editable defaults, marked so.
// Plain data and pure functions: no scene parsing, no FE types, so each check is testable by
// hand.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace iw::standards {

/// One design check. utilization = demand / capacity (pass when <= 1).
struct Check {
  std::string name;        ///< e.g. "overturning"
  double demand = 0.0;
  double capacity = 0.0;
  double utilization = 0.0;
  bool pass = false;
  std::string unit;        ///< of demand and capacity
  std::string clause;      ///< code and clause, or the source of the value
  bool unconfirmed = false;   ///< a value in it is an unconfirmed default of the code
  std::string note;
};

/// Makes a check from demand and capacity (utilization, pass).
Check make_check(std::string name, double demand, double capacity, std::string unit,
                 std::string clause, bool unconfirmed = false, std::string note = {});

enum class Risk { high, medium, low };
Risk risk_from_name(const std::string& name);   ///< "high" | "medium" | "low"; InputError else
const char* risk_name(Risk r);
/// NBR 11682 (1991) degree of safety, in words (secondary source, standards/README.md).
const char* nbr11682_degree_of_safety(Risk r);

/// Concrete strength class after EN 1992-1-1 table 3.1.
struct ConcreteClass {
  std::string name;   ///< e.g. "C30/37"
  double fck = 0.0;   ///< characteristic cylinder strength [Pa]
  double fctm = 0.0;  ///< mean axial tensile strength [Pa]
  double ecm = 0.0;   ///< secant modulus [Pa]
};
/// C20/25 .. C50/60; InputError listing the classes for another name.
ConcreteClass concrete_class(const std::string& name);
std::vector<std::string> concrete_class_names();

/// What the designer states (inputs with their sources).
struct DesignInputs {
  std::string code = "nbr11682";   ///< "nbr11682" | "uni11211-4"
  Risk risk_life = Risk::high, risk_property = Risk::high;
  std::string concrete = "C30/37";
  double gamma_c = 1.4;            ///< concrete partial factor (NBR 6118 normal combination)
  double base_friction = 0.6;      ///< wall-foundation friction coefficient for sliding [-]
  std::optional<double> factor_overturning;   ///< required FS; default from the code
  std::optional<double> factor_sliding;
  double freeboard = 0.5;          ///< [m] above the highest rock point at the wall
  double design_volume = 0.0;      ///< rock volume the zone must hold [m^3 per m of wall]
  double storage_factor = 1.0;     ///< NBR 11682 total storage factor (user input) [-]
  double service_life_years = 50.0;
  // UNI 11211-4 partial factors (standards/README.md, UNCONFIRMED exact form)
  double gamma_dp = 1.10, gamma_vol = 1.10, gamma_gamma = 1.0, gamma_tr = 1.10;
  double design_block_volume = 0.0;   ///< [m^3]
  double block_unit_weight = 26e3;     ///< [N/m^3]
  double wall_energy_capacity = 0.0;   ///< [J] the wall's stated capacity (0 = not checked)
  // The wall as a rigid block on its foundation (docs/design-checks.md, "Stability").
  double allowed_slide = 0.025;      ///< [m] slide under the impacts (designer's value)
  double allowed_rotation = 0.01;    ///< [rad] rocking rotation under the impacts (designer's)
  double bearing_capacity = 0.0;     ///< [Pa] ultimate base pressure (0 = not checked)
  std::optional<double> factor_bearing;   ///< required FS on bearing; default from the code
};

/// One static load case of the wall as a rigid block under its weight and the rocks' thrust
/// (core/stability/rigid_block.h, static_stability).
struct StaticCase {
  std::string name;                  ///< e.g. "rocks at rest at the end of the run"
  double thrust_x = 0.0, thrust_y = 0.0;   ///< the rocks' resultant on the wall [N] (y up)
  double fs_overturning = 1e30;      ///< about the toe (1e30: no overturning moment)
  double fs_sliding = 1e30;          ///< mu N / H
  double eccentricity = 0.0;         ///< of the base resultant from the base's centre [m]
  double q_max = 0.0;                ///< largest base pressure [Pa]
  std::string note;                  ///< how the load was found
};

/// The wall as a rigid block under the rocks' load history (Coulomb sliding block; Housner's
/// rocking block), each with the other mode held.
struct ImpactResponse {
  bool computed = false;
  double slide_max = 0.0;            ///< [m]
  double rotation_max = 0.0;         ///< [rad]
  double tipping_angle = 0.0;        ///< [rad] alpha of the corner that governs overturning
  /// The factor on the impulses that would just overturn it (rocking_impulse_factor: 1 when it
  /// overturned, 1e30 when it never lifted).
  double fs_overturning = 1e30;
  bool overturned = false;
  std::string note;
  /// The wall stood on a frictional base in the run: slide_max and rotation_max are the run's
  /// own (its base's largest slide and tilt), the rigid block's are kept for the notes.
  bool from_run = false;
  double rigid_slide = 0.0, rigid_rotation = 0.0;   ///< [m], [rad]
  double run_uplift = 0.0;                          ///< largest lifted share of the base [-]
  double run_slide_final = 0.0;                     ///< [m]
};

/// What the run produced (SI units; per metre of wall in 2D).
struct DesignResults {
  double max_principal_tension = 0.0;       ///< [Pa] largest sigma_1 seen (> 0 tension)
  double max_principal_compression = 0.0;   ///< [Pa] largest -sigma_2 seen (> 0 compression)
  bool tension_at_corner = false;       ///< the peak tension sits at a re-entrant or support corner
  bool compression_at_corner = false;   ///< the peak compression sits at such a corner
  /// The concrete checks' values: the base section's N and M over a linear (Navier) stress
  /// distribution, sigma = -N / A -+ M / W at its two edges, A = B t, W = B^2 t / 6 (N > 0
  /// compression): the largest edge tension and compression over time [Pa] and their instants.
  /// They come from the section's resultants, which converge with the mesh, where the nodal
  /// peaks above do not (docs/design-checks.md, "Concrete stresses").
  std::string section_name;               ///< the section read ("base")
  double section_tension = 0.0, section_tension_time = 0.0;           ///< [Pa], [s]
  double section_compression = 0.0, section_compression_time = 0.0;   ///< [Pa], [s]
  bool section_computed = false;          ///< false: the checks fall back to the nodal peaks
  double section_thickness = 1.0;         ///< t [m]
  /// The section's N [N] and M [N m] at the instants of the largest tension and compression.
  double section_tension_normal = 0.0, section_tension_moment = 0.0;
  double section_compression_normal = 0.0, section_compression_moment = 0.0;
  /// The base section's N [N], V [N], M [N m] over time: reported, not checked (the fixed-base
  /// elastic wall rings after each impact, so its instants say nothing of stability).
  std::vector<double> base_normal, base_shear, base_moment;
  std::vector<StaticCase> static_cases;   ///< the rocks at rest; the design volume
  ImpactResponse impact;
  double base_width = 0.0;          ///< [m]
  double wall_height = 0.0;         ///< [m] above its base
  double wall_base_level = 0.0;     ///< [m] y of the base
  double highest_rock_at_wall = 0.0;   ///< [m] y
  int rocks_passed = 0;
  double retained_volume = 0.0;     ///< [m^3 per m]
  double speed_95 = 0.0;            ///< [m/s] 95th percentile rock speed at the wall line
};

class DesignCode {
 public:
  virtual ~DesignCode() = default;
  virtual std::string name() const = 0;       ///< e.g. "ABNT NBR 11682"
  virtual std::vector<Check> checks(const DesignInputs& in, const DesignResults& r) const = 0;
};

/// "nbr11682" or "uni11211-4"; InputError listing the codes otherwise.
std::unique_ptr<DesignCode> make_design_code(const std::string& id);

// Checks shared by the codes (hand-checkable alone).
/// The base section's edge tension against fctk,0.05 / gamma_c = 0.7 fctm / gamma_c and its
/// edge compression against fcd = fck / gamma_c (EN 1992-1-1 3.1.6, table 3.1); the nodal
/// peaks go into the notes (they are local and, at a singular corner, mesh-dependent).
std::vector<Check> concrete_stress_checks(const DesignInputs& in, const DesignResults& r);
/// The stability checks of the wall as a rigid block: under the static cases, overturning about
/// the toe and sliding at the base (the smallest factor over the cases against `fs_overturning`,
/// `fs_sliding`), the resultant within the middle third of the base, and bearing (when a
/// capacity is given); under the impacts, the slide and the rocking rotation against the
/// allowed ones, and overturning as the factor on the impulses that would just tip it over
/// against `fs_overturning`. No factor is 0 and none infinite: a case without demand has 1e30,
/// and a factor below 1e-3 (a base pulled up, a resultant off the base) is shown as 1e-3 with a
/// note.
struct StabilityFactors {
  double overturning = 2.0, sliding = 1.5, bearing = 3.0;
  std::string clause_overturning, clause_sliding, clause_bearing;
  bool unconfirmed_overturning = false, unconfirmed_sliding = false, unconfirmed_bearing = false;
};
std::vector<Check> stability_checks(const DesignInputs& in, const DesignResults& r,
                                    const StabilityFactors& f);
/// Highest rock point + freeboard against the wall top; and rocks passed (must be 0).
std::vector<Check> height_checks(const DesignInputs& in, const DesignResults& r,
                                 const std::string& clause);

}  // namespace iw::standards
