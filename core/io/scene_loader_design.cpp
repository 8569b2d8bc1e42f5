// The `[design]` table of a scene: the designer's inputs for the design checks (documented in
// docs/scene-format.md; the checks themselves are in standards/).
#include <toml++/toml.h>

#include "core/io/scene_toml.h"
#include "core/scene/scene.h"

#include <optional>
#include <string>

namespace iw::scene_toml {
namespace {

const Quantity kVolumePerLength{"m3/m", {{"m3/m", 1.0}}};
const Quantity kVolume{"m3", {{"m3", 1.0}, {"l", 1e-3}}};
const Quantity kUnitWeight{"N/m3", {{"N/m3", 1.0}, {"kN/m3", 1e3}}};
const Quantity kEnergy{"J", {{"J", 1.0}, {"kJ", 1e3}, {"MJ", 1e6}}};
const Quantity kAngle{"rad", {{"rad", 1.0}, {"deg", 0.017453292519943295}}};

}  // namespace

void read_design(const TomlTable& root, Scene& s) {
  const std::optional<TomlTable> d = root.table("design");
  if (!d) return;
  d->only({"code", "risk_life", "risk_property", "concrete", "gamma_c", "base_friction",
           "factor_overturning", "factor_sliding", "freeboard", "design_volume", "storage_factor",
           "service_life", "block_volume", "unit_weight", "gamma_dp", "gamma_vol", "gamma_gamma",
           "gamma_tr", "energy_capacity", "allowed_slide", "allowed_rotation", "bearing_capacity",
           "factor_bearing"});
  DesignSpec& g = s.design;
  g.enabled = true;
  const Names codes{"nbr11682", "uni11211-4"};
  const Names risks{"high", "medium", "low"};
  Names classes;
  for (const char* c : kConcreteClasses) classes.emplace_back(c);
  g.code = std::string(codes[d->choice_or("code", codes, 0)]);
  g.risk_life = std::string(risks[d->choice_or("risk_life", risks, 0)]);
  g.risk_property = std::string(risks[d->choice_or("risk_property", risks, 0)]);
  g.concrete = std::string(classes[d->choice_or("concrete", classes, 2)]);
  g.gamma_c = d->num_or("gamma_c", kRatio, closed(1.0, 3.0), 1.4);
  g.base_friction = d->num_or("base_friction", kRatio, positive(2.0), 0.6);
  if (d->has("factor_overturning"))
    g.factor_overturning = d->num("factor_overturning", kRatio, closed(1.0, 20.0));
  if (d->has("factor_sliding"))
    g.factor_sliding = d->num("factor_sliding", kRatio, closed(1.0, 20.0));
  g.freeboard = d->num_or("freeboard", kLength, closed(0.0, 100.0), 0.5);
  g.design_volume = d->num_or("design_volume", kVolumePerLength, closed(0.0, 1e6), 0.0);
  g.storage_factor = d->num_or("storage_factor", kRatio, closed(1.0, 100.0), 1.0);
  g.service_life_years = d->num_or("service_life", kRatio, closed(1.0, 1000.0), 50.0);
  g.block_volume = d->num_or("block_volume", kVolume, closed(0.0, 1e4), 0.0);
  g.unit_weight = d->num_or("unit_weight", kUnitWeight, positive(1e6), 26e3);
  g.gamma_dp = d->num_or("gamma_dp", kRatio, closed(1.0, 3.0), 1.10);
  g.gamma_vol = d->num_or("gamma_vol", kRatio, closed(1.0, 3.0), 1.10);
  g.gamma_gamma = d->num_or("gamma_gamma", kRatio, closed(1.0, 3.0), 1.0);
  g.gamma_tr = d->num_or("gamma_tr", kRatio, closed(1.0, 3.0), 1.10);
  g.energy_capacity = d->num_or("energy_capacity", kEnergy, closed(0.0, 1e12), 0.0);
  g.allowed_slide = d->num_or("allowed_slide", kLength, positive(100.0), 0.025);
  g.allowed_rotation = d->num_or("allowed_rotation", kAngle, positive(1.5), 0.01);
  g.bearing_capacity = d->num_or("bearing_capacity", kPressure, closed(0.0, 1e10), 0.0);
  if (d->has("factor_bearing"))
    g.factor_bearing = d->num("factor_bearing", kRatio, closed(1.0, 20.0));
  if (!s.coupling.enabled)
    root.fail("design", "the design checks need a coupled run: an FE wall ([[bodies]]) and rocks "
                        "([[dem.discs]] or [[dem.sources]])");
}

}  // namespace iw::scene_toml
