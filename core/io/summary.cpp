// summary.json writer (nlohmann::json).
#include "core/io/summary.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace iw {

std::string program_version() { return std::string("impactwall ") + IW_VERSION; }

void write_summary(const std::string& path, const SummaryInputs& in) {
  using nlohmann::json;
  const Scene& scene = *in.scene;
  const FeRunResult& r = *in.result;
  json j;
  j["program"] = {{"name", "impactwall"}, {"version", IW_VERSION}};
  j["scene"] = {{"path", scene.source_path},
                {"title", scene.title},
                {"sha256", scene.sha256},
                {"overrides", scene.overrides}};
  j["effects"] = r.effects;
  if (in.mesh) {
    j["mesh"] = {{"nodes", in.mesh->n_nodes()},
                 {"elements", in.mesh->n_elements()},
                 {"element_type", in.mesh->order == 1 ? "T3" : "T6"},
                 {"dofs", 2 * in.mesh->n_nodes()}};
  }
  j["run"] = {{"duration_s", r.duration},
              {"dt_s", r.dt},
              {"steps", r.steps},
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
  if (!r.modes_hz.empty()) j["modes_Hz"] = r.modes_hz;
  j["energy"] = {{"max_relative_balance_error", r.max_relative_energy_error}};
  j["results_file"] = in.results_file;
  j["warnings"] = r.warnings;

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
