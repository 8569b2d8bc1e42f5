// summary.json writer (nlohmann::json).
#include "core/results/summary.h"

#include "core/error.h"
#include "core/scene/accuracy_presets.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace iw {

std::string program_version() { return std::string("impactwall ") + IW_VERSION; }

namespace {

/// The run's own figures: program, scene, effects, mesh, run, probes, sections, the frictional
/// base's motion, modes and structural damping.
nlohmann::json fe_figures(const SummaryInputs& in, const FeRunResult& r) {
  using nlohmann::json;
  const Scene& scene = *in.scene;
  json j;
  j["program"] = {{"name", "impactwall"}, {"version", IW_VERSION}};
  j["scene"] = {{"path", scene.source_path},
                {"title", scene.title},
                {"sha256", scene.sha256},
                {"overrides", scene.overrides}};
  std::vector<std::string> effects = r.effects;
  if (in.coupled) effects = in.coupled->effects;
  else if (in.dem) effects.insert(effects.end(), in.dem->effects.begin(), in.dem->effects.end());
  j["effects"] = effects;
  if (in.mesh && in.mesh->n_nodes() > 0) {
    j["mesh"] = {{"nodes", in.mesh->n_nodes()},
                 {"elements", in.mesh->n_elements()},
                 {"element_type", in.mesh->order == 1 ? "T3" : "T6"},
                 {"dofs", 2 * in.mesh->n_nodes()}};
  }
  j["run"] = {{"duration_s", r.duration},
              {"dt_s", r.dt},
              {"steps", r.steps},
              {"steps_at_rest", r.steps_at_rest},
              {"wall_time_s", r.wall_time_s}};
  json probes = json::object();
  for (const auto& p : r.probes) {
    probes[p.name] = {{"max_von_mises_Pa", p.max_von_mises},
                      {"time_of_max_s", p.time_of_max},
                      {"x_m", p.position(0)},
                      {"y_m", p.position(1)}};
    if (p.node >= 0) probes[p.name]["node"] = p.node;
  }
  j["probes"] = probes;
  json sections = json::object();
  for (const auto& s : r.sections) {
    auto max_abs = [](const std::vector<double>& v) {
      double m = 0.0;
      for (double x : v) m = std::max(m, std::abs(x));
      return m;
    };
    sections[s.name] = {{"max_abs_N_N", max_abs(s.normal)},
                        {"max_abs_V_N", max_abs(s.shear)},
                        {"max_abs_M_Nm", max_abs(s.moment)}};
  }
  j["sections"] = sections;
  if (r.base_motion && !r.base_motion->t.empty()) {
    // A frictional base: its motion from t = 0 (/base_motion in the results file).
    const BaseMotionHistory& m = *r.base_motion;
    double slide = 0.0, tilt = 0.0, uplift = 0.0;
    for (std::size_t i = 0; i < m.t.size(); ++i) {
      slide = std::max(slide, std::abs(m.slide[i] - m.slide.front()));
      tilt = std::max(tilt, std::abs(m.rotation[i] - m.rotation.front()));
      uplift = std::max(uplift, m.uplift[i]);
    }
    j["frictional_base"] = {{"slide_max_m", slide},
                            {"slide_final_m", m.slide.back() - m.slide.front()},
                            {"tilt_max_rad", tilt},
                            {"uplift_max", uplift}};
  }
  if (!r.modes_hz.empty()) j["modes_Hz"] = r.modes_hz;
  if (r.material_damping) {
    const FeRunResult::MaterialDamping& m = *r.material_damping;
    j["structural_damping"] = {{"ratio", m.ratio},
                               {"at_modes_Hz", {m.f1_hz, m.f2_hz}},
                               {"a0_per_s", m.a0},
                               {"a1_s", m.a1}};
  }
  return j;
}

/// The DEM's figures (discs, its run when the FE took no step), its energy error and warnings.
void add_dem_figures(nlohmann::json& j, const SummaryInputs& in, const FeRunResult& r,
                     double& energy_error, std::vector<std::string>& warnings) {
  using nlohmann::json;
  const DemRunResult& d = *in.dem;
  if (r.steps == 0)
    j["run"] = {{"duration_s", d.duration},
                {"dt_s", d.dt},
                {"steps", d.steps},
                {"wall_time_s", d.wall_time_s}};
  j["discs"] = {{"count", d.discs_initial},
                {"in_domain", d.discs_initial - d.discs_removed},
                {"removed", d.discs_removed},
                {"max_speed_mps", d.max_speed}};
  j["dem"] = {{"dt_s", d.dt},
              {"dt_critical_s", d.dt_critical},
              {"steps", d.steps},
              {"normal_stiffness_N_per_m", d.normal_stiffness},
              {"stiffness_auto", d.stiffness_auto},
              {"stiffness_rule", d.stiffness_materials ? "materials"
                                 : d.stiffness_auto    ? "overlap"
                                                       : "given"},
              {"wall_time_s", d.wall_time_s}};
  if (in.scene) {
    // What a disc stands for (docs/design.md, "What a 2D rock stands for").
    j["dem"]["rocks"] = in.scene->dem.blocks ? "blocks" : "rows";
    if (in.scene->dem.blocks) j["dem"]["effective_width_m"] = in.scene->dem.effective_width;
  }
  if (!d.contact_kinds.empty()) {
    nlohmann::json kinds = nlohmann::json::array();
    for (const auto& k : d.contact_kinds)
      kinds.push_back({{"kind", k.kind},
                       {"radius_m", k.radius},
                       {"k_n_N_per_m", k.k_n},
                       {"overlap_m", k.overlap},
                       {"duration_s", k.duration},
                       {"force_N", k.force}});
    j["dem"]["impact_speed_mps"] = d.impact_speed;
    j["dem"]["contact_kinds"] = kinds;
  }
  const DemEnergy& e = d.final_energy;
  j["dem"]["energy_J"] = {{"initial", d.initial_energy},     {"kinetic", e.kinetic},
                          {"potential", e.potential},        {"spring_normal", e.spring_normal},
                          {"spring_tangential", e.spring_tangential},
                          {"damping_normal", e.damping_normal},
                          {"damping_tangential", e.damping_tangential},
                          {"friction", e.friction},          {"rolling", e.rolling},
                          {"drag", e.drag},                  {"removed", e.removed}};
  if (std::find(d.effects.begin(), d.effects.end(), "sleeping") != d.effects.end())
    j["dem"]["energy_J"]["slept"] = e.slept;
  energy_error = std::max(energy_error, d.max_relative_energy_error);
  warnings.insert(warnings.end(), d.warnings.begin(), d.warnings.end());
}

/// The coupling's figures (rocks at the wall, the coupling, the accuracy preset) and the
/// coupled energy error.
void add_coupled_figures(nlohmann::json& j, const SummaryInputs& in, double& energy_error) {
  using nlohmann::json;
  const Scene& scene = *in.scene;
  const CoupledRunResult& c = *in.coupled;
  j["discs"]["retained"] = c.retained;
  j["discs"]["passed"] = c.passed;
  j["discs"]["highest_point_at_wall_m"] = c.highest_at_wall;
  j["discs"]["retained_volume_m3"] = c.retained_volume;
  j["discs"]["at_wall"] = c.rocks_at_wall;
  j["discs"]["speed_95_at_wall_mps"] = c.speed_95_at_wall;
  j["discs"]["max_speed_at_wall_mps"] = c.max_speed_at_wall;
  j["dem"]["energy_J"]["transferred_to_fe"] = c.dem.final_energy.transferred;
  j["coupling"] = {{"mode", c.mode},
                   {"pinballs", c.pinballs},
                   {"pinballs_per_edge", in.scene->coupling.pinballs_per_edge},
                   {"pinball_surface", in.scene->coupling.pinball_spheres ? "spheres" : "polyline"},
                   {"pinball_radius_m", {c.pinball_radius_min, c.pinball_radius_max}},
                   {"node_mass_min_kg", c.node_mass_min},
                   {"staggered_limit_s", c.staggered_limit},
                   {"substeps", c.substeps},
                   {"fe_dt_s", c.fe_dt},
                   {"dem_dt_s", c.dem_dt},
                   {"work_on_fe_J", c.transferred},
                   {"work_received_by_fe_J", c.received},
                   {"max_relative_balance_error", c.max_relative_energy_error}};
  j["coupling"]["interface"] = c.interface_solved ? "solved" : "predicted";
  if (c.interface_solved)
    j["coupling"]["interface_solve"] = {{"steps", c.interface.solves},
                                        {"trials", c.interface.iterations},
                                        {"max_trials_in_a_step", c.interface.max_iterations},
                                        {"steps_unconverged", c.interface.unconverged},
                                        {"max_residual_m", c.interface.max_residual},
                                        {"pinballs_with_columns", c.interface.columns},
                                        {"contacts_deferred", c.interface.deferred}};
  json critical = json::array();
  for (std::size_t q = 0; q < c.critical.size(); ++q) {
    const NodeHistory& h = c.critical[q];
    critical.push_back({{"name", "critical_" + std::to_string(q + 1)},
                        {"node", h.node},
                        {"x_m", h.position.x()},
                        {"y_m", h.position.y()},
                        {"max_von_mises_Pa", h.max_von_mises},
                        {"time_of_max_s", h.time_of_max}});
  }
  j["critical_nodes"] = critical;
  const CoupledPhases& ph = c.phases;
  j["run"]["phases_s"] = {{"detection", ph.detection},
                          {"contact_forces", ph.contact_forces},
                          {"dem_integration", ph.dem_integration},
                          {"fe_solve", ph.fe_solve},
                          {"coupling", ph.coupling},
                          {"output", ph.output},
                          {"steps", ph.steps}};
  // The step the run used and where it came from: a preset (with the figures measured for it
  // on the paper's scenes) or the scene's own keys ("custom").
  json acc = {{"preset", scene.accuracy.empty() ? std::string("custom") : scene.accuracy},
              {"fe_dt_s", c.fe_dt},
              {"dem_safety", scene.dem.safety},
              {"staggered_limit_s", c.staggered_limit},
              {"dt_factor", c.staggered_limit > 0.0 ? c.fe_dt / c.staggered_limit : 0.0}};
  if (const AccuracyPreset* p = find_accuracy_preset(scene.accuracy)) {
    auto figures = [](const AccuracyMeasurement& m) {
      return json{{"ledger_error", m.ledger_error},
                  {"peak_change_vs_fine", m.peak_change},
                  {"cost_ratio_vs_fine", m.cost_ratio}};
    };
    acc["measured"] = {{"impact_wall", figures(p->impact_wall)},
                       {"beam_impact", figures(p->beam_impact)}};
  }
  j["accuracy"] = acc;
  // The coupled ledger covers the FE body and the discs together; the FE ledger alone is
  // relative to the (small) energy in the wall and counts SS22's numerical dissipation
  // (theta > 1/2) as imbalance, so it is reported beside, not folded in.
  energy_error = std::max(c.max_relative_energy_error, c.dem.max_relative_energy_error);
}

}  // namespace

void write_summary(const std::string& path, const SummaryInputs& in) {
  using nlohmann::json;
  static const FeRunResult no_fe;
  const FeRunResult& r = in.result ? *in.result : no_fe;
  json j = fe_figures(in, r);
  double energy_error = r.max_relative_energy_error;
  std::vector<std::string> warnings = r.warnings;
  if (in.dem) add_dem_figures(j, in, r, energy_error, warnings);
  if (in.coupled) add_coupled_figures(j, in, energy_error);
  // A cancelled run: its figures cover [0, time_reached] only.
  bool cancelled = r.cancelled;
  double reached = r.time_reached;
  if (in.dem && r.steps == 0) {
    cancelled = in.dem->cancelled;
    reached = in.dem->time_reached;
  }
  if (in.coupled) {
    cancelled = in.coupled->cancelled;
    reached = in.coupled->time_reached;
  }
  j["run"]["cancelled"] = cancelled;
  j["run"]["time_reached_s"] = reached;
  if (in.resumed_from >= 0.0) j["run"]["resumed_from_s"] = in.resumed_from;
  if (cancelled)
    warnings.push_back(std::string("the run was cancelled at t = ")
                           .append(std::to_string(reached))
                           .append(" s: every figure covers the time up to there only"));
  j["energy"] = {{"max_relative_balance_error", energy_error}};
  if (in.coupled) {
    j["energy"]["fe_relative_balance_error"] = r.max_relative_energy_error;
    j["energy"]["dem_relative_balance_error"] = in.coupled->dem.max_relative_energy_error;
    j["energy"]["coupled_relative_balance_error"] = in.coupled->max_relative_energy_error;
    j["energy"]["wall_relative_balance_error"] = in.coupled->wall_relative_energy_error;
    j["energy"]["wall_relative_balance_error_max"] = in.coupled->wall_relative_energy_error_max;
    j["energy"]["fe_numerical_dissipation_J"] = in.coupled->fe_numerical_dissipation;
  }
  j["results_file"] = in.results_file;
  j["warnings"] = warnings;

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path + ": cannot write (does the folder exist and is it writable?)");
    out << j.dump(2) << "\n";
    if (!out) throw InputError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw InputError(path + ": cannot rename the temporary file into place");
}

}  // namespace iw
