// Accuracy presets (see accuracy.h).
#include "core/sim/accuracy.h"

#include "core/error.h"
#include "core/sim/coupled_analysis.h"

#include <array>
#include <cmath>
#include <sstream>

namespace iw {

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
