// The design step: a coupled run's figures turned into the design code's checks (standards/),
// the verdict, summary.json's `design` block and probes.csv beside the results.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"
#include "standards/design_code.h"

#include <string>
#include <vector>

namespace iw {

struct DesignOutcome {
  std::string code_id, code_name;
  standards::DesignInputs inputs;
  standards::DesignResults results;
  std::vector<standards::Check> checks;
  bool pass = false;             ///< every check passes
  std::string governing;         ///< the check with the highest utilization
  double governing_utilization = 0.0;
};

/// The scene's design inputs (its [design] table, or the NBR 11682 defaults).
standards::DesignInputs design_inputs(const Scene& scene);
/// The figures of a coupled run the checks read. Throws InputError when the scene has no
/// section on the wall's base (the stability checks need its N, V, M).
standards::DesignResults design_results(const Scene& scene, const FeMesh& mesh,
                                        const CoupledRunResult& run);
DesignOutcome evaluate_design(const Scene& scene, const FeMesh& mesh, const CoupledRunResult& run);

/// Adds the `design` block to an existing summary.json (atomically rewritten).
void add_design_to_summary(const std::string& summary_path, const DesignOutcome& d);
/// Every probe history (scene probes and critical nodes) as CSV: probe, node, x, y, t,
/// sigma_xx, sigma_yy, sigma_xy, von_mises (SI units).
void write_probe_csv(const std::string& path, const CoupledRunResult& run);

}  // namespace iw
