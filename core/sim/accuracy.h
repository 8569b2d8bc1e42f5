// Accuracy presets applied to a scene (core/scene/accuracy_presets.h holds their table): the FE
// step DT as a fraction of the scene's own staggered contact limit 2 sqrt(m_node / k_n)
// (core/sim/coupled_analysis.h).
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/accuracy_presets.h"
#include "core/scene/scene.h"

#include <vector>

namespace iw {

/// The staggered contact limit 2 sqrt(m_node / k_n) of a coupled scene on `mesh` with `discs`
/// (built as the coupled run builds it; the scene's DT does not enter). Throws InputError as
/// CoupledAnalysis does.
double staggered_contact_limit(const Scene& scene, const FeMesh& mesh,
                               const std::vector<DiscSpec>& discs);

/// The scene with its preset applied: analysis.transient.dt = dt_factor x the staggered limit
/// (dem.safety is set by the loader already). A scene without a preset is returned as it is.
/// Throws InputError when the resulting DT does not fit the duration.
Scene resolve_accuracy(const Scene& scene, const FeMesh& mesh, const std::vector<DiscSpec>& discs);

}  // namespace iw
