// The accuracy presets' table (accuracy_presets.h).
#include "core/scene/accuracy_presets.h"

#include <array>

namespace iw {

namespace {

// DT factors: the sample wall's own DT choices expressed against its staggered limit
// (2.68e-5 s): the driver's warning threshold dem.safety x limit at safety 0.2 for fast (DT at
// 0.37 x limit created 5 % of the energy by 0.79 s), the sample's 4e-6 s for standard, and half
// of that for fine. The safety only sets the DEM substeps (n = 1 on both paper scenes at all three
// presets).
// The measured figures come from `impactwall study --vary accuracy=fast,standard,fine`; where,
// how and on which machine they were measured is in docs/accuracy.md ("The accuracy presets").
constexpr std::array<AccuracyPreset, 3> kPresets = {{
    {"fast", 0.2, 0.25, {7.7e-5, 0.520, 0.33}, {6.00e-3, 0.0738, 0.46}, 19.23e6, 2.83},
    {"standard", 0.15, 0.2, {2.4e-4, 1.72, 0.52}, {4.30e-3, 0.0184, 0.58}, 35.95e6, 4.44},
    {"fine", 0.075, 0.2, {5.9e-5, 0.0, 1.0}, {2.16e-3, 0.0, 1.0}, 22.21e6, 8.63},
}};

}  // namespace

std::span<const AccuracyPreset> accuracy_presets() { return kPresets; }

const AccuracyPreset* find_accuracy_preset(std::string_view name) {
  for (const AccuracyPreset& p : kPresets)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> accuracy_preset_names() {
  std::vector<std::string> names;
  for (const AccuracyPreset& p : kPresets) names.emplace_back(p.name);
  return names;
}

}  // namespace iw
