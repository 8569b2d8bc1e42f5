// The field lists of the scene tables (see scene_fields.h).
#include "core/scene/scene_fields.h"

#include <array>

namespace iw {
namespace {

constexpr std::array<std::string_view, 2> kCodes{"nbr11682", "uni11211-4"};
constexpr std::array<std::string_view, 3> kRisks{"high", "medium", "low"};
constexpr std::array<std::string_view, std::size(kConcreteClasses)> concrete_classes() {
  std::array<std::string_view, std::size(kConcreteClasses)> out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = kConcreteClasses[i];
  return out;
}
constexpr std::array<std::string_view, std::size(kConcreteClasses)> kConcrete = concrete_classes();

using D = DesignSpec;
using F = SceneField<DesignSpec>;

// A number with a default.
constexpr F number(std::string_view key, std::string_view unit, double D::*m, FieldRange r,
                   double def, std::string_view help, std::string_view note = {}) {
  F f{key, unit, m};
  f.range = r;
  f.default_number = def;
  f.default_note = note;
  f.help = help;
  return f;
}
// A number that may be left out: the design code's default applies.
constexpr F code_factor(std::string_view key, std::optional<double> D::*m, std::string_view help) {
  F f{key, "", m};
  f.range = between(1.0, 20.0);
  f.default_text = "code default";
  f.help = help;
  return f;
}
// One of `choices`.
constexpr F choice(std::string_view key, std::string D::*m,
                   std::span<const std::string_view> choices, std::size_t def,
                   std::string_view help) {
  F f{key, "", m};
  f.choices = choices;
  f.default_text = choices[def];
  f.help = help;
  return f;
}

const F kDesignFields[] = {
    choice("code", &D::code, kCodes, 0, "the design code"),
    choice("risk_life", &D::risk_life, kRisks, 0,
           "NBR 11682 risk level to life (degree of safety)"),
    choice("risk_property", &D::risk_property, kRisks, 0,
           "NBR 11682 risk level to property (degree of safety)"),
    choice("concrete", &D::concrete, kConcrete, 2, "EN 1992-1-1 table 3.1 concrete class"),
    number("gamma_c", "", &D::gamma_c, between(1.0, 3.0), 1.4, "concrete partial factor"),
    number("base_friction", "", &D::base_friction, positive_up_to(2.0), 0.6,
           "wall-foundation friction coefficient for sliding"),
    code_factor("factor_overturning", &D::factor_overturning,
                "required factor against overturning (NBR 11682: 2.0, unconfirmed; UNI: 1.5, "
                "designer's)"),
    code_factor("factor_sliding", &D::factor_sliding,
                "required factor against sliding (NBR 11682: 1.5, unconfirmed; UNI: 1.3, "
                "designer's)"),
    number("freeboard", "m", &D::freeboard, between(0.0, 100.0), 0.5,
           "height above the highest rock point at the wall (UNI: at least 0.5)"),
    number("design_volume", "m3/m", &D::design_volume, between(0.0, 1e6), 0.0,
           "rock volume the accumulation zone must hold", "not checked"),
    number("storage_factor", "", &D::storage_factor, between(1.0, 100.0), 1.0,
           "NBR 11682 total storage factor (designer's input; no public value)"),
    number("service_life", "years", &D::service_life_years, between(1.0, 1000.0), 50.0,
           "service life, stated in the report"),
    number("block_volume", "m3", &D::block_volume, between(0.0, 1e4), 0.0,
           "UNI design block volume", "not checked"),
    number("unit_weight", "N/m3", &D::unit_weight, positive_up_to(1e6), 26e3,
           "unit weight of the design block"),
    number("gamma_dp", "", &D::gamma_dp, between(1.0, 3.0), 1.10,
           "UNI partial factor on the design speed (v_d = v_95 gamma_Tr gamma_Dp)"),
    number("gamma_vol", "", &D::gamma_vol, between(1.0, 3.0), 1.10,
           "UNI partial factor on the block volume (m_d = V gamma gamma_vol gamma_gamma / g)"),
    number("gamma_gamma", "", &D::gamma_gamma, between(1.0, 3.0), 1.0,
           "UNI partial factor on the unit weight (m_d = V gamma gamma_vol gamma_gamma / g)"),
    number("gamma_tr", "", &D::gamma_tr, between(1.0, 3.0), 1.10,
           "UNI partial factor on the design speed (v_d = v_95 gamma_Tr gamma_Dp)"),
    number("energy_capacity", "J", &D::energy_capacity, between(0.0, 1e12), 0.0,
           "the wall's stated energy capacity (UNI)", "not checked"),
    number("allowed_slide", "m", &D::allowed_slide, positive_up_to(100.0), 0.025,
           "the slide the wall may take under the impacts, as a rigid block on its base "
           "(designer's value; docs/design-checks.md)"),
    number("allowed_rotation", "rad", &D::allowed_rotation, positive_up_to(1.5), 0.01,
           "the rocking rotation the wall may take under the impacts (designer's value; "
           "also in deg)"),
    number("bearing_capacity", "Pa", &D::bearing_capacity, between(0.0, 1e10), 0.0,
           "ultimate bearing pressure of the foundation (designer's input)", "not checked"),
    code_factor("factor_bearing", &D::factor_bearing,
                "required factor on bearing (NBR 11682: 3.0, unconfirmed; UNI: 3.0, designer's)"),
};

}  // namespace

std::span<const SceneField<DesignSpec>> design_fields() {
  return kDesignFields;
}

}  // namespace iw
