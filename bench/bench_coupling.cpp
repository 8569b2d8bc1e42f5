// What multi-rate stepping costs and buys on one rock striking the paper's impact wall (5.2
// geometry, 240 T3). The DEM step dt is fixed, the FE step is DT = n dt, n = 1, 2, 4, 8, 16.
// Two DEM steps: dt0 = dem.safety x the DEM's critical step (the rock against the lightest node,
// "auto"), and dt0 / 4 (a DEM step set finer, as smaller rocks or an accuracy target set it).
// For each dt, n and coupling mode: the peak von Mises at the critical node and at the
// bottom-right node, the peak base moment, their change against n = 1 of the same dt, the
// coupled energy error, the wall time and its ratio to n = 1, and whether DT is within the
// interface limit dem.safety x 2 sqrt(m_node / k_n) (the staggered contact on the lightest
// node; CoupledAnalysis warns above it). Printed side by side, ratios within one run.
// Usage: bench_coupling [--quick] (--quick: dt0 only, pinballs only). Timings are wall clock
// on the machine it runs on.
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/coupled_analysis.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

#ifndef IW_SOURCE_SAMPLES
#define IW_SOURCE_SAMPLES "samples"
#endif
const std::string kScene = std::string(IW_SOURCE_SAMPLES) + "/one_rock.toml";

struct Row {
  std::string mode;
  double dt;
  int n;
  double big_dt, vm_critical, vm_corner, moment, energy_error, wall_s;
  bool within_limit;
  std::string failure;
};

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--quick") {
      quick = true;
    } else {
      std::fprintf(stderr, "usage: bench_coupling [--quick]\n  --quick  the DEM step dt0 only, "
                           "pinball mode only\nunknown option: %s\n", arg.c_str());
      return 2;
    }
  }
  std::vector<Row> rows;
  const std::vector<std::string> modes =
      quick ? std::vector<std::string>{"pinballs"} : std::vector<std::string>{"pinballs", "edges"};
  const std::vector<double> fractions = quick ? std::vector<double>{1.0} : std::vector<double>{1.0, 0.25};
  for (const std::string& mode : modes) {
    iw::Scene base = iw::load_scene_file(kScene, {"coupling.mode=\"" + mode + "\""});
    const iw::FeMesh mesh = iw::mesh_scene_body(base);
    // The DEM step of n = 1 with auto substeps at a tiny DT: dt = safety x dt_crit, then fixed.
    double dt0 = 0.0, limit = 0.0;
    {
      iw::Scene probe = base;
      probe.transient.dt = 1.0e-3;
      iw::CoupledAnalysis a(probe, mesh, probe.dem.discs);
      dt0 = a.dem().system().parameters().dt;
      limit = base.dem.safety * a.staggered_limit();
    }
    {
      // Warm-up (page faults, caches): the first timed row is not to pay for them.
      iw::Scene s = base;
      s.transient.dt = dt0;
      s.transient.duration = 0.002;
      s.coupling.substeps = 1;
      iw::CoupledAnalysis a(s, mesh, s.dem.discs);
      (void)a.run(nullptr);
    }
    for (double fraction : fractions) {
      const double dt = fraction * dt0;
      for (int n : {1, 2, 4, 8, 16}) {
        iw::Scene s = base;
        s.transient.dt = n * dt;
        s.coupling.substeps = n;
        s.dem.energy_tolerance = 1.0;   // measure, do not stop
        const bool within = s.transient.dt <= limit * (1.0 + 1e-9);
        const auto t0 = std::chrono::steady_clock::now();
        try {
          iw::CoupledAnalysis a(s, mesh, s.dem.discs);
          const iw::CoupledRunResult r = a.run(nullptr);
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          double moment = 0.0;
          for (double m : r.fe.sections.at(0).moment) moment = std::max(moment, std::abs(m));
          rows.push_back({mode, dt, n, s.transient.dt, r.critical.at(0).max_von_mises,
                          r.fe.probes.at(0).max_von_mises, moment, r.max_relative_energy_error,
                          wall, within, ""});
        } catch (const iw::SolverError& e) {
          rows.push_back({mode, dt, n, s.transient.dt, 0, 0, 0, 0, 0, within, e.what()});
        }
      }
    }
  }
  std::printf("One rock (r = 0.15 m, 5 m/s) on the 1 m impact wall, 0.02 s; dt fixed, DT = n dt;\n"
              "changes against n = 1 of the same dt and mode; 'limit' = DT within dem.safety x "
              "2 sqrt(m_node / k_n)\n");
  std::printf("%-9s %9s %3s %10s %5s %12s %8s %10s %8s %10s %8s %9s %8s %7s\n", "mode", "dt [s]",
              "n", "DT [s]", "limit", "vm crit MPa", "chg %", "vm corner", "chg %", "|M| kNm/m",
              "chg %", "energy %", "wall s", "x n=1");
  const Row* ref = nullptr;
  for (const Row& r : rows) {
    if (r.n == 1) ref = r.failure.empty() ? &r : nullptr;
    const char* lim = r.within_limit ? "yes" : "no";
    if (!r.failure.empty()) {
      std::printf("%-9s %9.3g %3d %10.3g %5s  stopped: %.80s...\n", r.mode.c_str(), r.dt, r.n,
                  r.big_dt, lim, r.failure.substr(r.failure.find(':') + 2).c_str());
      continue;
    }
    if (ref == nullptr) continue;
    auto chg = [](double a, double b) { return 100.0 * (a - b) / b; };
    std::printf("%-9s %9.3g %3d %10.3g %5s %12.4g %8.2f %10.4g %8.2f %10.4g %8.2f %9.3f %8.2f %7.2f\n",
                r.mode.c_str(), r.dt, r.n, r.big_dt, lim, r.vm_critical / 1e6,
                chg(r.vm_critical, ref->vm_critical), r.vm_corner / 1e6,
                chg(r.vm_corner, ref->vm_corner), r.moment / 1e3, chg(r.moment, ref->moment),
                100.0 * r.energy_error, r.wall_s, r.wall_s / ref->wall_s);
  }
  return 0;
}
