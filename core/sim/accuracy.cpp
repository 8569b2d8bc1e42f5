// Accuracy presets (see accuracy.h).
#include "core/sim/accuracy.h"

#include "core/error.h"
#include "core/sim/coupled_analysis.h"

#include <array>
#include <cmath>
#include <sstream>

namespace iw {

namespace {

// DT factors: the sample wall's own DT choices expressed against its staggered limit
// (2.68e-5 s): the driver's warning threshold dem.safety x limit at safety 0.2 for fast (DT at
// 0.37 x limit created 5 % of the energy by 0.79 s), the sample's 4e-6 s for standard, and half
// of that for fine. The safety only sets the DEM substeps (n = 1 on both paper scenes at all three
// presets).
// Figures: `impactwall study --vary accuracy=fast,standard,fine` (docs/accuracy.md, "The accuracy
// presets"), 2-core VM, Release, the other core idle, the pinballs' polyline surface, the
// wall's 5 % structural damping (the beam's figures: before it, with a CalculiX run on the other
// core): ledger error = the run's energy.max_relative_balance_error; peak change = the largest
// relative change against fine of the probe and critical-node von Mises peaks and the section
// moment; cost = wall time / fine's. On the wall the peaks are chaotic in the rock paths: that
// change is not a discretization error.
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

double staggered_contact_limit(const Scene& scene, const FeMesh& mesh,
                               const std::vector<DiscSpec>& discs) {
  // The limit depends on the lightest node behind a pinball and on k_n, not on DT: a DT far
  // below any contact step builds the same set-up without tripping the DEM's step checks.
  Scene probe = scene;
  probe.transient.dt = 1e-12;
  const CoupledAnalysis analysis(probe, mesh, discs);
  return analysis.staggered_limit();
}

Scene resolve_accuracy(const Scene& scene, const FeMesh& mesh, const std::vector<DiscSpec>& discs) {
  Scene out = scene;
  if (scene.accuracy.empty()) return out;
  const AccuracyPreset* preset = find_accuracy_preset(scene.accuracy);
  if (preset == nullptr)
    throw InputError(scene.source_path + ": accuracy: unknown preset \"" + scene.accuracy + "\"");
  const double limit = staggered_contact_limit(scene, mesh, discs);
  const double dt = preset->dt_factor * limit;
  const double duration = scene.transient.duration;
  if (!(dt > 0.0) || dt > duration || duration / dt > 1e9) {
    std::ostringstream msg;
    msg.precision(4);
    msg << scene.source_path << ": accuracy = \"" << scene.accuracy << "\" gives DT = "
        << preset->dt_factor << " x the staggered contact limit " << limit << " s = " << dt
        << " s, which does not fit analysis.transient.duration = " << duration
        << " s (at least 1 and at most 1e9 steps); give analysis.transient.dt instead";
    throw InputError(msg.str());
  }
  out.transient.dt = dt;
  out.dem.safety = preset->dem_safety;
  return out;
}

}  // namespace iw
