// The `[design]` table of a scene: the designer's inputs for the design checks, read as its
// field list says (core/scene/scene_fields.h; docs/scene-format.md; the checks are in
// standards/).
#include <toml++/toml.h>

#include "core/io/scene_toml.h"
#include "core/scene/scene.h"
#include "core/scene/scene_fields.h"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <variant>

#include <optional>
#include <string>

namespace iw::scene_toml {
namespace {

const Quantity kVolumePerLength{"m3/m", {{"m3/m", 1.0}}};
const Quantity kVolume{"m3", {{"m3", 1.0}, {"l", 1e-3}}};
const Quantity kUnitWeight{"N/m3", {{"N/m3", 1.0}, {"kN/m3", 1e3}}};
const Quantity kEnergy{"J", {{"J", 1.0}, {"kJ", 1e3}, {"MJ", 1e6}}};
const Quantity kAngle{"rad", {{"rad", 1.0}, {"deg", 0.017453292519943295}}};

// The quantity (accepted unit words) of a [design] field's unit.
const Quantity& design_quantity(std::string_view unit) {
  static const std::pair<std::string_view, const Quantity*> kUnits[] = {
      {"", &kRatio},          {"years", &kRatio},   {"m", &kLength},      {"m3/m", &kVolumePerLength},
      {"m3", &kVolume},       {"N/m3", &kUnitWeight}, {"J", &kEnergy},    {"rad", &kAngle},
      {"Pa", &kPressure}};
  for (const auto& [name, q] : kUnits)
    if (name == unit) return *q;
  throw std::logic_error("scene loader: no quantity for the design unit " + std::string(unit));
}

// One [design] key into its member, as its field says.
void read_design_field(const TomlTable& d, const SceneField<DesignSpec>& f, DesignSpec& g) {
  const Range range{f.range.lo, f.range.hi, f.range.lo_open, f.range.hi_open};
  if (auto* m = std::get_if<double DesignSpec::*>(&f.member)) {
    g.*(*m) = d.num_or(f.key, design_quantity(f.unit), range, f.default_number);
  } else if (auto* o = std::get_if<std::optional<double> DesignSpec::*>(&f.member)) {
    if (d.has(f.key)) g.*(*o) = d.num(f.key, design_quantity(f.unit), range);
  } else {
    const Names names(f.choices.begin(), f.choices.end());
    const auto def = static_cast<std::size_t>(
        std::find(f.choices.begin(), f.choices.end(), f.default_text) - f.choices.begin());
    g.*std::get<std::string DesignSpec::*>(f.member) =
        std::string(names[d.choice_or(f.key, names, def)]);
  }
}

}  // namespace

void read_design(const TomlTable& root, Scene& s) {
  const std::optional<TomlTable> d = root.table("design");
  if (!d) return;
  Names keys;
  for (const auto& f : design_fields()) keys.push_back(f.key);
  d->only(keys);
  DesignSpec& g = s.design;
  g.enabled = true;
  for (const auto& f : design_fields()) read_design_field(*d, f, g);
  if (!s.coupling.enabled)
    root.fail("design", "the design checks need a coupled run: an FE wall ([[bodies]]) and rocks "
                        "([[dem.discs]] or [[dem.sources]])");
}

}  // namespace iw::scene_toml
