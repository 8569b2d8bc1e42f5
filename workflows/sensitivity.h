// The design's own sensitivity study (docs/accuracy.md, "The design's own sensitivity"): the
// design scene rerun with the FE step halved, then also the element size halved, then instead
// the contact stiffness doubled, each rerun's checks evaluated as the design's, and every
// check's value compared.
#pragma once

#include "workflows/design.h"
#include "core/sim/fe_analysis.h"

#include <functional>
#include <string>
#include <vector>

namespace iw {

/// The value a check is compared by: its utilization where the capacity is positive and the
/// utilization finite (for a factor of safety, the required factor over the factor), else its
/// demand (a count of rocks passed, against a capacity of 0). `quantity` names which.
double sensitivity_value(const standards::Check& c, std::string* quantity = nullptr);

/// The three reruns' `--set` lines for `scene` (the design's scene with its overrides applied)
/// whose run took the FE step `dt`: DT/2; DT/2 and h/2 (the body's element_size halved, or
/// element_count times 4); DT/2 and 2 k_n (dem.stiffness doubled, or dem.max_overlap / sqrt 2
/// under "auto"). The DT/2 line comes first; the runner sets that step on the loaded scene
/// itself (an accuracy preset, which sets DT from the mesh, refuses a given DT). A variant that
/// cannot be built (a wall read from a .msh file has no element size; k_n from the materials
/// has no key to double) has status "not run" and the reason.
std::vector<SensitivityVariant> sensitivity_variants(const Scene& scene, double dt);

/// Runs the variants of `scene_path` with `overrides` (the design's own, first) at half the
/// design run's step `run_dt`, at most
/// `threads` at a time, and compares them with `design` (the run's checks). Meshing and
/// packing happen on the calling thread (Gmsh and the packer are not thread safe). A rerun
/// whose analysis fails is kept as a failed variant; the cancel flag stops the running ones.
DesignSensitivity run_design_sensitivity(const std::string& scene_path,
                                         const std::vector<std::string>& overrides,
                                         const DesignOutcome& design, double run_dt,
                                         double run_wall_time_s,
                                         int threads, const CancelFlag* cancel,
                                         const std::function<void(const std::string&)>& log);

/// The same study on ensembles (`impactwall design --ensemble N`): the design's ensemble
/// `base` and, for each rerun, an ensemble of the same samples and seed with the rerun's keys,
/// at half the run's step `run_dt`; every check compared by its value on the 95th percentiles.
/// Each rerun's records go to out_dir/sensitivity_K (K = 1, 2, 3). A chaotic rock path changes
/// with any change of the step or the mesh, so a single path cannot separate the
/// discretization's effect from the path's; the percentiles of an ensemble can
/// (docs/accuracy.md, "The design's own sensitivity").
DesignSensitivity run_design_sensitivity_ensemble(
    const std::string& scene_path, const std::vector<std::string>& overrides,
    const DesignEnsemble& base, std::uint64_t seed, double run_dt, int threads,
    const std::string& out_dir, const CancelFlag* cancel,
    const std::function<void(const std::string&)>& log);

}  // namespace iw
