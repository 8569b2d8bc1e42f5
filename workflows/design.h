// The design step: a coupled run's figures turned into the design code's checks (standards/),
// the verdict, summary.json's `design` block and probes.csv beside the results; and the run
// read back from results.h5 and summary.json, for rebuilding the report without rerunning.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"
#include "core/stability/rigid_block.h"
#include "standards/design_code.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace iw {

/// How the stress at a singular corner changes with the mesh, measured on the design's own wall:
/// two static solves with the scene's supports and 1 MPa on the impact face, one on the run's
/// mesh and one at half its element size. Nodal von Mises at the corner, and at the point of the
/// node one element away (interpolated on the finer mesh). Linear: the ratios do not depend on
/// the 1 MPa.
struct CornerMeshCheck {
  int node = -1;                        ///< the corner node of the run's mesh
  std::string where;                    ///< as SingularCorner::where
  Eigen::Vector2d inside = Eigen::Vector2d::Zero();   ///< the point one element away [m]
  int elements_coarse = 0, elements_fine = 0;
  double corner_coarse = 0.0, corner_fine = 0.0;   ///< [Pa]
  double inside_coarse = 0.0, inside_fine = 0.0;   ///< [Pa]
};

/// The checks for the singular corners among `nodes` (others are skipped). Empty, with the
/// reason in `why_not`, for a wall read from a .msh file (no element size to halve) or without
/// an `impact_face` edge set.
std::vector<CornerMeshCheck> corner_mesh_checks(const Scene& scene, const FeMesh& mesh,
                                                const std::vector<int>& nodes,
                                                std::string* why_not = nullptr);

/// The wall as a rigid block on its foundation, under the run's rocks (docs/design-checks.md,
/// "Stability"): the two static cases and the response to the load history.
struct StabilityDetail {
  RigidBlock block;
  double base_friction = 0.0;      ///< mu of the wall on its foundation
  double rest_window = 0.0;        ///< [s] the end of the run averaged for the rocks at rest
  double rest_spread = 0.0;        ///< [N] largest |fx - mean| over that window
  ResultantLoad rest_load;         ///< the rocks at rest at the end of the run
  StaticStability rest;
  // Rankine's active thrust of a level, cohesionless fill, beside the simulated one.
  double friction_angle = 0.0;     ///< phi = atan(mu) of rock on rock [rad]
  double ka = 0.0;                 ///< (1 - sin phi) / (1 + sin phi)
  double solid_fraction = 0.82;    ///< of the pile (2D random close packing of discs)
  double unit_weight = 0.0;        ///< gamma = rho g c [N/m^3]
  double pile_height = 0.0;        ///< the rocks' highest point at the wall's back at the end [m]
  double rankine_rest = 0.0;       ///< 1/2 Ka gamma h^2 t at that height [N]
  // The design accumulation volume as a level fill against the wall (Rankine).
  bool design_case = false;
  double design_bulk_volume = 0.0; ///< design volume x storage factor [m^3 per m]
  double design_height = 0.0;      ///< the fill's height at the wall [m]
  bool design_overtops = false;    ///< the fill would stand above the wall's top
  ResultantLoad design_load;
  StaticStability design;
  SlidingResponse slide;
  RockingResponse rock;
  bool impact_computed = false;
  std::string impact_note;
  /// The wall stood on a frictional base in the run ([[supports]] type = "frictional"): its
  /// own slide and tilt under the impacts (run.fe.base_motion, taken from t = 0), which the
  /// impact checks read; the rigid-block figures above stay beside them.
  bool run_base = false;
  double run_slide_max = 0.0, run_slide_final = 0.0;   ///< largest |slide|, and at the end [m]
  double run_tilt_right = 0.0, run_tilt_left = 0.0;    ///< largest tilt toward +x, -x [rad]
  double run_uplift_max = 0.0;                         ///< largest lifted share of the base
};
/// Computed from the run's wall load history (run.wall_load), its last snapshot, the scene's
/// DEM boundaries (the ground, for the design fill) and its [design] inputs.
StabilityDetail stability_detail(const Scene& scene, const FeMesh& mesh,
                                 const CoupledRunResult& run);

/// One check of a verdict from an ensemble of rock paths (`impactwall design --ensemble N`).
struct DesignEnsembleCheck {
  std::string name;
  double demand = 0.0, capacity = 0.0, utilization = 0.0;   ///< on the 95th-percentile actions
  bool pass = false;
  /// The utilization on the actions at the ranks bounding the 95th percentile with 95 %
  /// confidence (order statistics); `high` absent when the ensemble is too small for that bound.
  std::optional<double> utilization_low, utilization_high;
};

struct DesignEnsemble {
  int samples = 0, finished = 0, failed = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> varied;      ///< the keys drawn per sample (the packing seeds)
  double wall_time_s = 0.0;
  int rank_p95 = 0, rank_low = 0, rank_high = 0;   ///< 1-based; rank_high = finished + 1: none
  double coverage = 0.0;                ///< of the [rank_low, rank_high] interval
  bool pass = false;
  std::string governing;
  double governing_utilization = 0.0;
  std::vector<DesignEnsembleCheck> checks;
};

/// One rerun of the design's sensitivity study (docs/accuracy.md, "The design's own
/// sensitivity"): the scene with a few keys changed, its checks evaluated as the design's.
struct SensitivityVariant {
  std::string name;                    ///< "DT/2", "DT/2, h/2", "DT/2, 2 k_n"
  std::vector<std::string> overrides;  ///< the `--set` it applied, beside the design's own
  std::string status = "ok";           ///< "ok" | "failed" | "not run" | "cancelled"
  std::string message;                 ///< why it failed or did not run
  long steps = 0;                      ///< FE steps
  double wall_time_s = 0.0;
  std::vector<double> values;          ///< per check, DesignSensitivity::checks order
  int finished = 0;                    ///< an ensemble's samples that finished
};

/// The wall's own discretization on the design run's rock path (docs/accuracy.md, "The wall
/// under the run's own loads"): the rocks' load on the wall, FE step by FE step, applied one
/// way to the same wall at DT/2 and to the wall with h/2 at DT/2, and the concrete checks (the
/// ones that read the wall's response; the others read the rocks' loads, which are the run's)
/// compared with the run's. A rerun of the whole scene changes the chaotic rock path with the
/// step or the mesh; this keeps the path.
struct WallReplay {
  std::string status = "ok";           ///< "ok" | "failed" | "not run" | "cancelled"
  std::string message;
  double wall_time_s = 0.0;
  std::vector<std::string> checks;     ///< the concrete checks, by name
  std::vector<double> run, dt_half, h_half;   ///< their utilizations
  /// |DT/2 - run| / |run| (axis 0) and |h/2 - DT/2| / |DT/2| (axis 1); nullopt when not ok.
  [[nodiscard]] std::optional<double> change(int axis, std::size_t c) const;
};

/// How each check's governing value moves when the step is halved, the element size is halved
/// and the contact stiffness is doubled. The reruns share DT/2 (the staggered interface's limit
/// falls with the lightest node's mass and with k_n), so the element size and k_n are compared
/// with the DT/2 run, and DT/2 with the design's own run.
struct DesignSensitivity {
  double tolerance = 0.05;             ///< a value "converges" when every change is below it
  /// 0: one rock path (the design's run and single reruns); N: each an ensemble of the same N
  /// rock paths (the same packing seeds), compared by the checks on their 95th percentiles.
  int ensemble_samples = 0;
  /// With an ensemble: each check's 95th-percentile utilization interval at 95 % confidence,
  /// relative to its value (half the interval's width over the value; NaN where unbounded).
  std::vector<double> sampling;
  double wall_time_s = 0.0;            ///< the reruns, together
  double run_wall_time_s = 0.0;        ///< the design's own run, for the cost ratio
  std::vector<std::string> checks;     ///< names, in the verdict's order
  std::vector<std::string> quantity;   ///< what is compared: "utilization", or the demand's unit
  std::vector<double> run;             ///< the design run's value of each
  std::vector<SensitivityVariant> variants;   ///< [0] DT/2, [1] DT/2, h/2, [2] DT/2, 2 k_n
  std::optional<WallReplay> replay;    ///< the wall under the run's own loads (single path)
  /// The relative change of check c on axis a (0: DT, 1: element size, 2: k_n); nullopt when
  /// a run it needs did not finish; +inf when the value leaves 0.
  [[nodiscard]] std::optional<double> change(int axis, std::size_t c) const;
  /// Every change of check c is known and below the tolerance.
  [[nodiscard]] bool converged(std::size_t c) const;
};

struct DesignOutcome {
  std::string code_id, code_name;
  standards::DesignInputs inputs;
  standards::DesignResults results;
  std::vector<standards::Check> checks;
  bool pass = false;             ///< every check passes
  std::string governing;         ///< the check with the highest utilization
  double governing_utilization = 0.0;
  /// The run's peak principal stresses (CoupledRunResult::max_tension ...), kept in
  /// summary.json (`design.peak_stress`) because results.h5 does not hold them.
  double max_tension = 0.0, max_tension_time = 0.0;           ///< [Pa], [s]
  double max_compression = 0.0, max_compression_time = 0.0;   ///< [Pa], [s]
  int max_tension_node = -1, max_compression_node = -1;
  /// The peak nodes that sit at singular corners, measured against the mesh.
  std::vector<CornerMeshCheck> corner_mesh;
  std::string corner_mesh_not_measured;   ///< why, when a peak is at a corner but not measured
  StabilityDetail stability;
  /// The verdict over an ensemble of rock paths, when the design ran one.
  std::optional<DesignEnsemble> ensemble;
  /// The checks' sensitivity to the step, the mesh and k_n, when the design ran it.
  std::optional<DesignSensitivity> sensitivity;
};

/// A node where the elastic stress is singular, so that its peak grows without bound as the
/// mesh is refined: an end of a supported stretch of the boundary (a fixed edge meeting a free
/// one, e.g. the corners of the wall's base) or a re-entrant corner (interior angle above 180
/// degrees) between free edges.
struct SingularCorner {
  int node = -1;
  std::string where;   ///< e.g. "an end of the support on 'base' (bottom_left)"
};
/// The singular corners of the scene's FE body, by node index.
std::vector<SingularCorner> singular_corners(const Scene& scene, const FeMesh& mesh);
/// The corner nodes of the elements around `node` (itself and singular corners excluded),
/// nearest first: the nodes one element away.
std::vector<int> nodes_one_element_away(const Scene& scene, const FeMesh& mesh, int node);

/// The scene's design inputs (its [design] table, or the NBR 11682 defaults).
standards::DesignInputs design_inputs(const Scene& scene);
/// The figures of a coupled run the checks read. Throws InputError when the scene has no
/// section on the wall's base (the stability checks need its N, V, M).
standards::DesignResults design_results(const Scene& scene, const FeMesh& mesh,
                                        const CoupledRunResult& run);
/// Fills the static cases and the impact response of `r` from `st`.
void add_stability(standards::DesignResults& r, const StabilityDetail& st);
DesignOutcome evaluate_design(const Scene& scene, const FeMesh& mesh, const CoupledRunResult& run);

/// d.pass (every check passes) and the governing check: the one of highest utilization (the
/// first of them on a tie).
void set_verdict(DesignOutcome& d);

/// Adds the `design` block to an existing summary.json (atomically rewritten).
void add_design_to_summary(const std::string& summary_path, const DesignOutcome& d);
/// Every probe history (scene probes and critical nodes) as CSV: probe, node, x, y, t,
/// sigma_xx, sigma_yy, sigma_xy, von_mises (SI units).
void write_probe_csv(const std::string& path, const CoupledRunResult& run);

/// One check explained for its page of the report: what governs it (the load case and the
/// value) and what the designer could change for it to pass (docs/design-checks.md, "One page
/// per check").
struct CheckExplanation {
  std::string name;
  std::string governing;
  std::string remedy;
};
/// Every check of `d`, in order. The remedies re-solve the rigid block under run.wall_load:
/// the base friction that keeps the slide within the allowed one (bisection), the share of the
/// rocks' load the block holds within the allowed rotation or with the required factor.
std::vector<CheckExplanation> explain_checks(const CoupledRunResult& run, const DesignOutcome& d);

/// A finished `impactwall design` run read back from its output folder.
struct StoredDesignRun {
  Scene scene;              ///< from /meta/scene_text and summary.json's overrides
  FeMesh mesh;              ///< /mesh
  CoupledRunResult run;     ///< the fields the design step and the report read, with
                            ///< cancelled and time_reached (summary.json's run block)
  std::string program_version;   ///< the program that ran it (/meta)
  std::string created;           ///< when it ran, ISO 8601 UTC (/meta@created)
  std::string results_path, summary_path;
  /// summary.json's verdict and governing check, to compare with evaluate_design's.
  std::string stored_verdict, stored_governing;
  /// summary.json's `design.ensemble`, when the run had one (evaluate_design does not rerun it).
  std::optional<DesignEnsemble> ensemble;
  /// summary.json's `design.sensitivity`, when the run had one.
  std::optional<DesignSensitivity> sensitivity;
};

/// Reads DIR/results.h5 and DIR/summary.json. Throws InputError naming the file and what is
/// missing when DIR does not exist, a file is missing or damaged, the run was not a coupled one,
/// or summary.json has no `design` block with `peak_stress` (an older `impactwall design`).
/// A run that was stopped early (run.cancelled) loads, with run.cancelled set.
StoredDesignRun load_design_run(const std::string& dir);

}  // namespace iw
