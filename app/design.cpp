// The design step (see design.h).
#include "app/design.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace iw {

standards::DesignInputs design_inputs(const Scene& scene) {
  const DesignSpec& d = scene.design;
  standards::DesignInputs in;
  in.code = d.code;
  in.risk_life = standards::risk_from_name(d.risk_life);
  in.risk_property = standards::risk_from_name(d.risk_property);
  in.concrete = d.concrete;
  in.gamma_c = d.gamma_c;
  in.base_friction = d.base_friction;
  in.factor_overturning = d.factor_overturning;
  in.factor_sliding = d.factor_sliding;
  in.freeboard = d.freeboard;
  in.design_volume = d.design_volume;
  in.storage_factor = d.storage_factor;
  in.service_life_years = d.service_life_years;
  in.design_block_volume = d.block_volume;
  in.block_unit_weight = d.unit_weight;
  in.gamma_dp = d.gamma_dp;
  in.gamma_vol = d.gamma_vol;
  in.gamma_gamma = d.gamma_gamma;
  in.gamma_tr = d.gamma_tr;
  in.wall_energy_capacity = d.energy_capacity;
  return in;
}

standards::DesignResults design_results(const Scene& scene, const FeMesh& mesh,
                                        const CoupledRunResult& run) {
  standards::DesignResults r;
  r.max_principal_tension = std::max(0.0, run.max_tension);
  r.max_principal_compression = std::max(0.0, run.max_compression);
  // A corner of the wall's outline: the elastic stress there is singular.
  for (const char* corner : {"bottom_left", "bottom_right", "top_left", "top_right"}) {
    const auto it = mesh.node_sets.find(corner);
    if (it != mesh.node_sets.end() &&
        std::find(it->second.begin(), it->second.end(), run.max_tension_node) != it->second.end())
      r.tension_at_corner = true;
  }
  const SectionHistory* base = nullptr;
  std::string base_set;
  for (std::size_t k = 0; k < run.fe.sections.size(); ++k)
    if (!base || run.fe.sections[k].name == "base") {
      base = &run.fe.sections[k];
      base_set = scene.output.sections[k].set;
    }
  if (!base)
    throw InputError(scene.source_path + ": design: the stability checks need the base "
                     "resultants: add [[output.sections]] with set = \"base\"");
  r.base_normal = base->normal;
  r.base_shear = base->shear;
  r.base_moment = base->moment;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0;
  const auto nodes = mesh.node_sets.find(base_set);
  if (nodes == mesh.node_sets.end() || nodes->second.empty())
    throw InputError(scene.source_path + ": design: the base section's set '" + base_set +
                     "' has no nodes");
  for (int n : nodes->second) {
    x0 = std::min(x0, mesh.nodes(n, 0));
    x1 = std::max(x1, mesh.nodes(n, 0));
  }
  r.base_width = x1 - x0;
  r.wall_base_level = mesh.nodes.col(1).minCoeff();
  r.wall_height = mesh.nodes.col(1).maxCoeff() - r.wall_base_level;
  r.highest_rock_at_wall = std::isfinite(run.highest_at_wall) ? run.highest_at_wall
                                                               : r.wall_base_level;
  r.rocks_passed = run.passed;
  r.retained_volume = run.retained_volume;
  r.speed_95 = run.speed_95_at_wall;
  return r;
}

DesignOutcome evaluate_design(const Scene& scene, const FeMesh& mesh, const CoupledRunResult& run) {
  DesignOutcome d;
  d.inputs = design_inputs(scene);
  d.results = design_results(scene, mesh, run);
  const auto code = standards::make_design_code(d.inputs.code);
  d.code_id = d.inputs.code;
  d.code_name = code->name();
  d.checks = code->checks(d.inputs, d.results);
  d.pass = true;
  for (const auto& c : d.checks) {
    d.pass = d.pass && c.pass;
    if (d.governing.empty() || c.utilization > d.governing_utilization) {
      d.governing = c.name;
      d.governing_utilization = c.utilization;
    }
  }
  return d;
}

void add_design_to_summary(const std::string& summary_path, const DesignOutcome& d) {
  using nlohmann::json;
  json j;
  {
    std::ifstream in(summary_path);
    if (!in) throw InputError(summary_path + ": cannot read");
    in >> j;
  }
  json checks = json::array();
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto& c : d.checks)
    checks.push_back({{"name", c.name},
                      {"demand", finite(c.demand)},
                      {"capacity", finite(c.capacity)},
                      {"utilization", finite(c.utilization)},
                      {"pass", c.pass},
                      {"unit", c.unit},
                      {"clause", c.clause},
                      {"unconfirmed", c.unconfirmed},
                      {"note", c.note}});
  j["design"] = {{"code", d.code_id},
                 {"code_name", d.code_name},
                 {"verdict", d.pass ? "pass" : "fail"},
                 {"governing", d.governing},
                 {"governing_utilization", finite(d.governing_utilization)},
                 {"risk_life", standards::risk_name(d.inputs.risk_life)},
                 {"risk_property", standards::risk_name(d.inputs.risk_property)},
                 {"concrete", d.inputs.concrete},
                 {"gamma_c", d.inputs.gamma_c},
                 {"service_life_years", d.inputs.service_life_years},
                 {"checks", checks}};
  const std::string tmp = summary_path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(summary_path + ": cannot write");
    out << j.dump(2) << "\n";
  }
  if (std::rename(tmp.c_str(), summary_path.c_str()) != 0)
    throw InputError(summary_path + ": cannot rename the temporary file into place");
}

void write_probe_csv(const std::string& path, const CoupledRunResult& run) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out.precision(9);
  out << "probe,node,x_m,y_m,t_s,sigma_xx_Pa,sigma_yy_Pa,sigma_xy_Pa,von_mises_Pa\n";
  for (const auto& p : run.fe.probes)
    for (std::size_t k = 0; k < p.t.size(); ++k)
      out << p.name << ',' << p.node << ',' << p.position.x() << ',' << p.position.y() << ','
          << p.t[k] << ',' << p.sigma_xx[k] << ',' << p.sigma_yy[k] << ',' << p.sigma_xy[k] << ','
          << p.von_mises[k] << '\n';
  for (std::size_t q = 0; q < run.critical.size(); ++q) {
    const NodeHistory& h = run.critical[q];
    for (std::size_t k = 0; k < h.t.size(); ++k)
      out << "critical_" << q + 1 << ',' << h.node << ',' << h.position.x() << ','
          << h.position.y() << ',' << h.t[k] << ',' << h.sigma_xx[k] << ',' << h.sigma_yy[k]
          << ',' << h.sigma_xy[k] << ',' << h.von_mises[k] << '\n';
  }
  if (!out) throw InputError(path + ": write failed");
}

}  // namespace iw
