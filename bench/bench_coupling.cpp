// What multi-rate stepping costs and buys on one rock striking the paper's impact wall (5.2
// geometry, 240 T3): the DEM step dt is fixed (0.2 x its critical step), the FE step is
// DT = n dt, and n runs over 1, 2, 4, 8, 16. For each n and each coupling mode: the peak von
// Mises at the critical node and at the bottom-right node, the peak base moment, their change
// against n = 1, the coupled energy error and the wall time, printed side by side (ratios in one
// run). Usage: bench_coupling. Timings are wall clock on the machine it runs on.
#include "app/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

const char* kScene = R"(
title = "one rock against the impact wall"
[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400.0
[[bodies]]
name = "wall"
material = "concrete"
plane = "strain"
order = 1
[bodies.geometry]
type = "trapezoid"
origin = [7.0, 0.0]
height = 1.0
base_width = 0.5
top_width = 0.3
vertical = "back"
element_count = 240
[[supports]]
set = "base"
fix = ["x", "y"]
[dem]
stiffness = "auto"
max_overlap = 0.01
[[dem.materials]]
name = "rock"
rho = 2600
e_n = 0.5
e_t = 0.9
mu = 0.8
[[dem.discs]]
position = [6.9, 0.5]
velocity = [5.0, 0.0]
radius = 0.15
[coupling]
e_n = 0.5
e_t = 0.9
mu = 0.8
critical_nodes = 1
[analysis.transient]
duration = 0.02
dt = 1e-6
[output]
probe_every = 1
[[output.probes]]
name = "bottom_right"
set = "bottom_right"
[[output.sections]]
name = "base"
set = "base"
)";

struct Row {
  std::string mode;
  int n;
  double big_dt, vm_critical, vm_corner, moment, energy_error, wall_s;
  std::string failure;
};

}  // namespace

int main() {
  std::vector<Row> rows;
  for (const std::string mode : {"pinballs", "edges"}) {
    iw::Scene base = iw::load_scene_text(kScene, "bench_coupling.toml",
                                         {"coupling.mode=\"" + mode + "\""});
    const iw::FeMesh mesh = iw::mesh_scene_body(base);
    // The DEM step of n = 1 with auto substeps at a tiny DT: dt = safety x dt_crit, then fixed.
    double dt = 0.0;
    {
      iw::Scene probe = base;
      probe.transient.dt = 1.0e-3;
      iw::CoupledAnalysis a(probe, mesh, probe.dem.discs);
      dt = a.dem().system().parameters().dt;
    }
    for (int n : {1, 2, 4, 8, 16}) {
      iw::Scene s = base;
      s.transient.dt = n * dt;
      s.coupling.substeps = n;
      s.dem.energy_tolerance = 1.0;   // measure, do not stop
      const auto t0 = std::chrono::steady_clock::now();
      try {
        iw::CoupledAnalysis a(s, mesh, s.dem.discs);
        const iw::CoupledRunResult r = a.run(nullptr);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        double moment = 0.0;
        for (double m : r.fe.sections.at(0).moment) moment = std::max(moment, std::abs(m));
        rows.push_back({mode, n, s.transient.dt, r.critical.at(0).max_von_mises,
                        r.fe.probes.at(0).max_von_mises, moment, r.max_relative_energy_error,
                        wall, ""});
      } catch (const iw::SolverError& e) {
        rows.push_back({mode, n, s.transient.dt, 0, 0, 0, 0, 0, e.what()});
      }
    }
  }
  std::printf("One rock (r = 0.15 m, 5 m/s) on the 1 m impact wall, 0.02 s; dt fixed, DT = n dt\n");
  std::printf("%-9s %3s %10s %12s %8s %12s %8s %11s %8s %9s %8s %7s\n", "mode", "n", "DT [s]",
              "vm crit MPa", "chg %", "vm corner", "chg %", "|M| kNm/m", "chg %", "energy %",
              "wall s", "x n=1");
  const Row* ref = nullptr;
  for (const Row& r : rows) {
    if (r.n == 1) ref = &r;
    if (!r.failure.empty()) {
      std::printf("%-9s %3d %10.3g  stopped: %.90s...\n", r.mode.c_str(), r.n, r.big_dt,
                  r.failure.substr(r.failure.find(':') + 2).c_str());
      continue;
    }
    auto chg = [](double a, double b) { return 100.0 * (a - b) / b; };
    std::printf("%-9s %3d %10.3g %12.4g %8.2f %12.4g %8.2f %11.4g %8.2f %9.3f %8.2f %7.2f\n",
                r.mode.c_str(), r.n, r.big_dt, r.vm_critical / 1e6, chg(r.vm_critical, ref->vm_critical),
                r.vm_corner / 1e6, chg(r.vm_corner, ref->vm_corner), r.moment / 1e3,
                chg(r.moment, ref->moment), 100.0 * r.energy_error, r.wall_s, r.wall_s / ref->wall_s);
  }
  return 0;
}
