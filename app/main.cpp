// impactwall: the headless command-line front end. Parses arguments, calls the libraries,
// turns errors into one line and an exit code (0 ok, 1 program error, 2 bad input, 3 the
// computation failed in a way the message explains, 128 + signal when stopped by SIGINT or
// SIGTERM, the results then ending where the run stopped).
#include "app/design.h"
#include "app/ensemble.h"
#include "app/ensemble_command.h"
#include "app/sensitivity.h"
#include "app/export_calculix.h"
#include "app/pipeline.h"
#include "app/study.h"
#include "app/validation.h"
#ifdef IW_HAVE_REPORTS
#include "reports/report.h"
#include "reports/study_plot.h"
#endif
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/io/summary.h"
#include "core/parallel.h"
#include "meshing/wall_mesher.h"

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <functional>
#include <optional>
#include <thread>
#include <unistd.h>

namespace {

// SIGINT / SIGTERM: the first asks the run to stop at its next step (results.h5 and summary.json
// then end at the time reached); the handler also restores the default action, so a second
// signal ends the program at once.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) {
  g_stop.store(true);
  g_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

/// Exit status of a run stopped by a signal: 128 + the signal, as a shell reports it.
int stopped_status() { return 128 + g_signal.load(); }

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// A one-line progress bar on stdout, only when stdout is a terminal and only once the run has
/// taken more than a second (short runs stay quiet).
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && isatty(STDOUT_FILENO)) {}
  void operator()(double fraction) {
    if (!enabled_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 1.0 && fraction < 1.0) return;
    const int width = 40, filled = static_cast<int>(fraction * width);
    const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::printf("\r[%s%s] %5.1f %%  %6.1f s elapsed, %6.1f s left", std::string(filled, '#').c_str(),
                std::string(width - filled, '.').c_str(), 100.0 * fraction, elapsed, eta);
    std::fflush(stdout);
    shown_ = true;
    if (fraction >= 1.0) finish();
  }
  void finish() {
    if (shown_) std::printf("\n");
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

std::string default_samples_dir() {
  // Next to the executable's build tree first (build/bin/../../samples), then the source tree.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (auto p : {exe.parent_path() / "../../samples", exe.parent_path() / "../share/impactwall/samples"})
      if (std::filesystem::exists(p / "beam_modes.toml")) return std::filesystem::weakly_canonical(p).string();
  }
  return IW_SOURCE_SAMPLES;
}

iw::RunOutcome run_and_report(const iw::Scene& scene, const std::string& out_dir, bool quiet,
                              iw::ResumePoint* resume = nullptr, const char* command = "run") {
  ProgressBar bar(!quiet);
  iw::RunOptions options;
  options.out_dir = out_dir;
  options.progress = [&bar](double f) { bar(f); };
  options.cancel = &g_stop;
  options.checkpoint = true;
  install_stop_handlers();
  if (resume && !quiet)
    std::printf("resume    %s at t = %.6g s\n", resume->checkpoint_path.c_str(),
                resume->header.time);
  const iw::RunOutcome out = iw::run_scene(scene, options, resume);
  bar.finish();
  if (!quiet) {
    const auto& r = out.result;
    std::printf("scene     %s (%s)\n", scene.source_path.c_str(), scene.title.c_str());
    if (out.mesh.n_nodes() > 0)
      std::printf("mesh      %d nodes, %d %s elements\n", out.mesh.n_nodes(),
                  out.mesh.n_elements(), out.mesh.order == 1 ? "T3" : "T6");
    std::printf("effects  ");
    if (out.coupled) {
      for (const auto& e : out.coupled->effects) std::printf(" %s", e.c_str());
    } else {
      for (const auto& e : r.effects) std::printf(" %s", e.c_str());
      if (out.dem)
        for (const auto& e : out.dem->effects) std::printf(" %s", e.c_str());
    }
    std::printf("\n");
    if (!r.modes_hz.empty()) {
      std::printf("modes    ");
      for (double f : r.modes_hz) std::printf(" %.3f", f);
      std::printf(" Hz\n");
    }
    // In a coupled run the FE ledger alone counts the rocks' work as imbalance; the coupled
    // ledger (printed with the coupling) is the one that closes.
    char rest[96] = "";
    if (r.steps_at_rest > 0)
      std::snprintf(rest, sizeof rest, " (%ld at rest, not solved)", r.steps_at_rest);
    if (r.steps > 0 && out.coupled)
      std::printf("transient %ld steps%s of %.3g s (%.4g s simulated)\n", r.steps, rest, r.dt,
                  r.duration);
    else if (r.steps > 0)
      std::printf("transient %ld steps%s of %.3g s (%.4g s simulated), energy balance error %.2e\n",
                  r.steps, rest, r.dt, r.duration, r.max_relative_energy_error);
    if (out.dem) {
      const auto& d = *out.dem;
      std::printf("discs     %d, %d left the domain, max speed %.3g m/s\n", d.discs_initial,
                  d.discs_removed, d.max_speed);
      std::printf("dem       %ld steps of %.3g s (critical %.3g s, k_n %.3g N/m%s), %.4g s "
                  "simulated, energy balance error %.2e\n",
                  d.steps, d.dt, d.dt_critical, d.normal_stiffness,
                  d.stiffness_auto ? " auto" : "", d.duration, d.max_relative_energy_error);
      if (!out.coupled)
        for (const auto& w : d.warnings) std::printf("warning   %s\n", w.c_str());
    }
    if (out.coupled) {
      const auto& c = *out.coupled;
      std::printf("coupling  %d pinballs, %d DEM steps per FE step, coupled energy balance error "
                  "%.2e\n",
                  c.pinballs, c.substeps, c.max_relative_energy_error);
      const iw::CoupledPhases& ph = c.phases;
      const double steps = std::max<double>(1.0, static_cast<double>(ph.steps));
      std::printf("time      per FE step (us): detection %.2f, contact forces %.2f, DEM "
                  "integration %.2f, FE solve %.2f, coupling %.2f, output %.2f (%.0f steps, "
                  "%.2f s)\n",
                  1e6 * ph.detection / steps, 1e6 * ph.contact_forces / steps,
                  1e6 * ph.dem_integration / steps, 1e6 * ph.fe_solve / steps,
                  1e6 * ph.coupling / steps, 1e6 * ph.output / steps, steps, ph.total());
      std::printf("rocks     %d retained, %d passed over the wall, highest point at the wall "
                  "%.3g m\n",
                  c.retained, c.passed, c.highest_at_wall);
      for (std::size_t q = 0; q < c.critical.size(); ++q)
        std::printf("critical  node %-5d (%.3g, %.3g) m: max von Mises %.4g MPa at t = %.4g s\n",
                    c.critical[q].node, c.critical[q].position.x(), c.critical[q].position.y(),
                    c.critical[q].max_von_mises / 1e6, c.critical[q].time_of_max);
    }
    for (const auto& p : r.probes)
      std::printf("probe     %-16s max von Mises %.4g MPa at t = %.4g s\n", p.name.c_str(),
                  p.max_von_mises / 1e6, p.time_of_max);
    for (const auto& w : out.coupled ? out.coupled->warnings : r.warnings)
      std::printf("warning   %s\n", w.c_str());
    const double wall = out.dem ? out.dem->wall_time_s : r.wall_time_s;
    const char* xdmf = out.coupled ? "results.xdmf and results_discs.xdmf"
                       : out.dem   ? "results_discs.xdmf"
                                   : "results.xdmf";
    std::printf("results   %s, %s, %s (%.2f s)\n", out.results_path.c_str(),
                (std::filesystem::path(out_dir) / xdmf).c_str(), out.summary_path.c_str(), wall);
  }
  if (out.cancelled)
    std::fprintf(stderr,
                 "impactwall: stopped by signal %d at t = %.6g s; the results end there "
                 "(summary.json run.cancelled = true)\n",
                 g_signal.load(), out.coupled ? out.coupled->time_reached
                                  : out.dem   ? out.dem->time_reached
                                              : out.result.time_reached);
  if (out.cancelled && !out.checkpoint_path.empty())
    std::fprintf(stderr, "impactwall: checkpoint %s written; continue with `impactwall %s "
                 "--resume %s`\n", out.checkpoint_path.c_str(), command, out_dir.c_str());
  return out;
}

int run_command(const std::string& scene_path, const std::vector<std::string>& overrides,
                const std::string& out_dir, bool quiet) {
  const iw::RunOutcome out = run_and_report(iw::load_scene_file(scene_path, overrides), out_dir,
                                            quiet);
  return out.cancelled ? stopped_status() : 0;
}

int resume_command(const std::string& dir, bool quiet) {
  iw::ResumePoint point = iw::resume_point(dir);
  const iw::RunOutcome out = run_and_report(point.scene, dir, quiet, &point);
  return out.cancelled ? stopped_status() : 0;
}

int modes_command(const std::string& scene_path, std::vector<std::string> overrides, int count) {
  iw::Scene scene = iw::load_scene_file(scene_path, overrides);
  scene.static_analysis.enabled = false;
  scene.transient.enabled = false;
  scene.output = {};
  scene.modal.enabled = true;
  if (count > 0) scene.modal.n_modes = count;
  iw::FeAnalysis analysis(scene, iw::mesh_scene_body(scene));
  const iw::FeRunResult r = analysis.run(nullptr);
  std::printf("%-6s %14s %14s\n", "mode", "frequency_Hz", "period_s");
  for (std::size_t k = 0; k < r.modes_hz.size(); ++k)
    std::printf("%-6zu %14.5f %14.6g\n", k + 1, r.modes_hz[k], 1.0 / r.modes_hz[k]);
  std::printf("(%d free DOFs, %.2f s)\n", analysis.model().n_free(), r.wall_time_s);
  return 0;
}

int mesh_command(const std::string& scene_path, const std::vector<std::string>& overrides,
                 const std::string& out) {
  const iw::Scene scene = iw::load_scene_file(scene_path, overrides);
  const iw::FeMesh mesh = iw::mesh_scene_body(scene);
  iw::write_msh(mesh, out);
  std::printf("%s: %d nodes, %d %s elements, area %.6g m^2; sets:", out.c_str(), mesh.n_nodes(),
              mesh.n_elements(), mesh.order == 1 ? "T3" : "T6", iw::mesh_area(mesh));
  for (const auto& [name, set] : mesh.node_sets) std::printf(" %s", name.c_str());
  std::printf("\n");
  return 0;
}

#ifdef IW_HAVE_REPORTS
std::string today() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buf;
}

/// "2024-05-01T12:34:56Z" (results.h5's /meta@created) as the report writes dates.
std::string report_date(const std::string& iso) {
  if (iso.size() < 16 || iso[10] != 'T') return iso;
  return iso.substr(0, 10) + " " + iso.substr(11, 5) + " UTC";
}

/// The quick validation table the report carries as its appendix.
iw::ValidationReport report_validation() {
  iw::ValidationOptions vo;
  vo.quick = true;
  vo.samples_dir = default_samples_dir();
  return iw::run_validation(vo);
}
#endif

int design_command(const std::string& scene_path, const std::vector<std::string>& overrides,
                   const std::string& out_dir_given, bool quiet, bool fail_on_check,
                   const std::string& resume_dir, int ensemble, std::uint64_t ensemble_seed,
                   bool sensitivity) {
  if (ensemble != 0 && !resume_dir.empty())
    throw iw::InputError("--ensemble with --resume: resume the run, then rerun the design with "
                         "--ensemble");
  std::optional<iw::ResumePoint> point;
  if (!resume_dir.empty()) point.emplace(iw::resume_point(resume_dir));
  const std::string out_dir = point ? resume_dir : out_dir_given;
  const iw::Scene scene = point ? point->scene : iw::load_scene_file(scene_path, overrides);
  if (!scene.coupling.enabled)
    throw iw::InputError(scene_path + ": design needs a scene with an FE wall ([[bodies]]) and "
                         "rocks ([[dem.discs]] or [[dem.sources]]); use `impactwall run` for "
                         "other scenes");
  if (!scene.design.enabled && !quiet)
    std::printf("design    no [design] table: NBR 11682 with its defaults (risk high/high, "
                "C30/37, gamma_c 1.4)\n");
  const iw::RunOutcome out =
      run_and_report(scene, out_dir, quiet, point ? &*point : nullptr, "design");
  if (out.cancelled) {
    // Checks on part of the run would pass off a partial history as the design's.
    std::fprintf(stderr, "impactwall: design checks and report skipped (the run was stopped)\n");
    return stopped_status();
  }
  iw::DesignOutcome d = iw::evaluate_design(scene, out.mesh, *out.coupled);
  std::function<void(const std::string&)> log_line;
  if (!quiet)
    log_line = [](const std::string& s) {
      std::printf("          %s\n", s.c_str());
      std::fflush(stdout);
    };
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (sensitivity && point) {
    if (!quiet)
      std::printf("sensitivity skipped (a resumed run: rerun `impactwall design SCENE` for it)\n");
  } else if (sensitivity && ensemble == 0) {
    if (!quiet)
      std::printf("sensitivity  3 reruns: DT/2; DT/2 and h/2; DT/2 and 2 k_n "
                  "(--no-sensitivity skips them)\n");
    d.sensitivity = iw::run_design_sensitivity(scene_path, overrides, d, out.coupled->fe.dt,
                                               out.coupled->wall_time_s, cores, &g_stop,
                                               log_line);
    if (g_stop.load()) {
      std::fprintf(stderr, "impactwall: the sensitivity reruns were stopped: design checks and "
                           "report skipped\n");
      return stopped_status();
    }
  }
  if (ensemble != 0) {
    const std::string dir = (std::filesystem::path(out_dir) / "ensemble").string();
    if (!quiet)
      std::printf("ensemble  %d rock paths (the packing seeds drawn from seed %llu) -> %s\n",
                  ensemble, static_cast<unsigned long long>(ensemble_seed), dir.c_str());
    d.ensemble = iw::run_design_ensemble(scene_path, overrides, ensemble, ensemble_seed, cores,
                                         dir, &g_stop, log_line);
    if (g_stop.load()) {
      std::fprintf(stderr, "impactwall: the ensemble was stopped: design checks and report "
                           "skipped\n");
      return stopped_status();
    }
    if (sensitivity && !point) {
      // On a chaotic rock path the reruns change the path with the step or the mesh; on the
      // ensemble's percentiles they measure the discretization (docs/accuracy.md).
      if (!quiet)
        std::printf("sensitivity  3 reruns of the %d-path ensemble: DT/2; DT/2 and h/2; DT/2 and "
                    "2 k_n (--no-sensitivity skips them)\n", ensemble);
      d.sensitivity = iw::run_design_sensitivity_ensemble(scene_path, overrides, *d.ensemble,
                                                          ensemble_seed, out.coupled->fe.dt,
                                                          cores, dir, &g_stop, log_line);
      if (g_stop.load()) {
        std::fprintf(stderr, "impactwall: the sensitivity reruns were stopped: design checks "
                             "and report skipped\n");
        return stopped_status();
      }
    }
  }
  iw::add_design_to_summary(out.summary_path, d);
  const std::string csv = (std::filesystem::path(out_dir) / "probes.csv").string();
  iw::write_probe_csv(csv, *out.coupled);
  if (!quiet) {
    std::printf("design    %s: %s (governing: %s, utilization %.3g)\n", d.code_name.c_str(),
                d.pass ? "PASS" : "FAIL", d.governing.c_str(), d.governing_utilization);
    for (const auto& c : d.checks) {
      // A check without its input (a bearing capacity not given...) says so, not "ok".
      if (c.note.rfind("not checked: ", 0) == 0) {
        std::printf("  %-22s %-4s  %s\n", c.name.c_str(), "-", c.note.c_str());
        continue;
      }
      std::printf("  %-22s %-4s  demand %-12.4g capacity %-12.4g %-6s u = %-8.3g %s%s\n",
                  c.name.c_str(), c.pass ? "ok" : "FAIL", c.demand, c.capacity, c.unit.c_str(),
                  c.utilization, c.clause.c_str(), c.unconfirmed ? " [UNCONFIRMED default]" : "");
    }
    std::printf("          probe histories: %s\n", csv.c_str());
    if (d.sensitivity) {
      const iw::DesignSensitivity& sv = *d.sensitivity;
      std::printf("sensitivity  each check's value in the %s and the reruns; change to halve "
                  "DT, to halve h, to double k_n (%.0f %% tolerance), %.1f s\n",
                  sv.ensemble_samples > 0
                      ? ("ensemble's 95th percentiles (" + std::to_string(sv.ensemble_samples) +
                         " rock paths each)").c_str()
                      : "run",
                  100.0 * sv.tolerance, sv.wall_time_s);
      auto pct = [&](int axis, std::size_t c) {
        const std::optional<double> x = sv.change(axis, c);
        if (!x) return std::string("-");
        if (std::isinf(*x)) return std::string("from 0");
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * *x);
        return std::string(buf);
      };
      for (std::size_t c = 0; c < sv.checks.size(); ++c) {
        std::string values = fmt_g(sv.run[c]);
        for (const auto& v : sv.variants)
          values += "  " + (c < v.values.size() ? fmt_g(v.values[c]) : std::string("-"));
        std::printf("  %-22s %-11s %-40s %8s %8s %8s  %s\n", sv.checks[c].c_str(),
                    sv.quantity[c].c_str(), values.c_str(), pct(0, c).c_str(), pct(1, c).c_str(),
                    pct(2, c).c_str(), sv.converged(c) ? "converged" : "NOT converged");
      }
      if (sv.replay && sv.replay->status == "ok") {
        const iw::WallReplay& w = *sv.replay;
        std::printf("  the wall under the run's own rock loads, one way (the rock path kept): "
                    "run, DT/2, DT/2 and h/2; change to halve DT, to halve h (%.1f s)\n",
                    w.wall_time_s);
        auto wpct = [&](int axis, std::size_t c) {
          const std::optional<double> x = w.change(axis, c);
          if (!x) return std::string("-");
          char buf[32];
          std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * *x);
          return std::string(buf);
        };
        for (std::size_t c = 0; c < w.checks.size(); ++c)
          std::printf("  %-22s %-11s %-40s %8s %8s\n", w.checks[c].c_str(), "utilization",
                      (fmt_g(w.run[c]) + "  " + fmt_g(w.dt_half[c]) + "  " + fmt_g(w.h_half[c]))
                          .c_str(),
                      wpct(0, c).c_str(), wpct(1, c).c_str());
      } else if (sv.replay) {
        std::printf("  the wall under the run's own rock loads: %s%s\n", sv.replay->status.c_str(),
                    sv.replay->message.empty() ? "" : (": " + sv.replay->message).c_str());
      }
    }
    if (d.ensemble) {
      const iw::DesignEnsemble& e = *d.ensemble;
      std::printf("ensemble  %s over %d of %d rock paths (95th percentiles, rank %d; 95 %% "
                  "interval ranks %d-%s), %.1f s\n",
                  e.pass ? "PASS" : "FAIL", e.finished, e.samples, e.rank_p95, e.rank_low,
                  e.rank_high > e.finished ? "none" : std::to_string(e.rank_high).c_str(),
                  e.wall_time_s);
      for (const auto& c : e.checks)
        std::printf("  %-22s %-4s  u = %-8.3g interval %s .. %s\n", c.name.c_str(),
                    c.pass ? "ok" : "FAIL", c.utilization,
                    c.utilization_low ? fmt_g(*c.utilization_low).c_str() : "-",
                    c.utilization_high ? fmt_g(*c.utilization_high).c_str() : "(too few samples)");
    }
  }
#ifdef IW_HAVE_REPORTS
  {
    const iw::ValidationReport validation = report_validation();
    iw::ReportInputs ri;
    ri.scene = &scene;
    ri.mesh = &out.mesh;
    ri.run = &*out.coupled;
    ri.design = &d;
    ri.validation = &validation;
    ri.program_version = iw::program_version();
    ri.date = today();
    ri.results_dir = out_dir;
    const std::string pdf = (std::filesystem::path(out_dir) / "report.pdf").string();
    iw::write_report_pdf(pdf, ri);
    if (!quiet) std::printf("report    %s\n", pdf.c_str());
  }
#else
  if (!quiet) std::printf("report    skipped: this build has no Qt 6 (the PDF report needs it)\n");
#endif
  return (fail_on_check && !d.pass) ? 3 : 0;
}

int report_command(const std::string& dir, bool quiet, bool validation) {
#ifndef IW_HAVE_REPORTS
  (void)dir, (void)quiet, (void)validation;
  throw iw::InputError("this build has no PDF report (it was built without Qt 6, which the "
                       "report needs): install qt6-base-dev and rebuild");
#else
  namespace fs = std::filesystem;
  const iw::StoredDesignRun stored = iw::load_design_run(dir);
  iw::DesignOutcome d = iw::evaluate_design(stored.scene, stored.mesh, stored.run);
  d.ensemble = stored.ensemble;
  d.sensitivity = stored.sensitivity;
  if ((d.pass ? "pass" : "fail") != stored.stored_verdict || d.governing != stored.stored_governing)
    std::fprintf(stderr,
                 "warning: the checks recomputed by %s give %s (governing %s) where %s has %s "
                 "(governing %s); the report shows the recomputed checks\n",
                 iw::program_version().c_str(), d.pass ? "pass" : "fail", d.governing.c_str(),
                 stored.summary_path.c_str(), stored.stored_verdict.c_str(),
                 stored.stored_governing.c_str());
  // Both files are written beside their targets and renamed only once both are complete, so a
  // failure leaves the earlier ones untouched.
  const std::string pdf = (fs::path(dir) / "report.pdf").string();
  const std::string csv = (fs::path(dir) / "probes.csv").string();
  const std::string pdf_tmp = pdf + ".tmp", csv_tmp = csv + ".tmp";
  try {
    iw::write_probe_csv(csv_tmp, stored.run);
    const std::optional<iw::ValidationReport> table =
        validation ? std::optional<iw::ValidationReport>(report_validation()) : std::nullopt;
    iw::ReportInputs ri;
    ri.scene = &stored.scene;
    ri.mesh = &stored.mesh;
    ri.run = &stored.run;
    ri.design = &d;
    ri.validation = table ? &*table : nullptr;
    ri.program_version = stored.program_version;
    ri.date = report_date(stored.created);
    ri.results_dir = dir;
    ri.rebuilt = "by " + iw::program_version() + " (impactwall report) on " + today() +
                 " from results.h5 and summary.json, without rerunning";
    iw::write_report_pdf(pdf_tmp, ri);
    fs::rename(csv_tmp, csv);
    fs::rename(pdf_tmp, pdf);
  } catch (...) {
    std::error_code ec;
    fs::remove(csv_tmp, ec);
    fs::remove(pdf_tmp, ec);
    throw;
  }
  if (!quiet) {
    std::printf("design    %s: %s (governing: %s, utilization %.3g)\n", d.code_name.c_str(),
                d.pass ? "PASS" : "FAIL", d.governing.c_str(), d.governing_utilization);
    std::printf("report    %s (rebuilt from %s and %s)\n", pdf.c_str(),
                stored.results_path.c_str(), stored.summary_path.c_str());
    std::printf("          probe histories: %s\n", csv.c_str());
  }
  return 0;
#endif
}

int study_command(const std::string& scene_path, const std::vector<std::string>& vary,
                  const std::vector<std::string>& overrides, const std::string& reference,
                  const std::string& out_dir, bool quiet) {
  namespace fs = std::filesystem;
  iw::StudyOptions o;
  o.scene_path = scene_path;
  for (const auto& v : vary) o.axes.push_back(iw::parse_study_axis(v));
  o.overrides = overrides;
  o.out_dir = out_dir;
  o.reference = reference == "analytic" ? iw::StudyReference::analytic : iw::StudyReference::finest;
  o.cancel = &g_stop;
  if (!quiet) o.log = [](const std::string& s) { std::printf("%s\n", s.c_str()); std::fflush(stdout); };
  install_stop_handlers();
  const iw::StudyResult r = iw::run_study(o);
  fs::create_directories(out_dir);
  const std::string csv = (fs::path(out_dir) / "study.csv").string();
  r.write_csv(csv);
  [[maybe_unused]] const std::string png = (fs::path(out_dir) / "study.png").string();
#ifdef IW_HAVE_REPORTS
  {
    std::vector<iw::StudyPlotSeries> series;
    for (std::size_t q = 0; q < r.quantity_names.size(); ++q) {
      iw::StudyPlotSeries s;
      s.name = r.quantity_names[q];
      for (const auto& v : r.variants)
        for (std::size_t k = 0; k < v.quantities.size(); ++k)
          if (v.quantities[k].name == s.name && k < v.errors.size() && v.errors[k]) {
            s.x.push_back(v.wall_time_s);
            s.y.push_back(*v.errors[k]);
            s.labels.push_back(std::to_string(v.index));
          }
      if (!s.x.empty()) series.push_back(std::move(s));
    }
    iw::write_study_plot(png, std::string("impactwall study: ").append(
                                  fs::path(scene_path).filename().string()).append(
                                  ", error against ").append(
                                  reference == "analytic" ? "the analytic reference"
                                                          : "the finest variant"),
                         series);
  }
#endif
  if (!quiet) {
    std::printf("\n%s", r.table().c_str());
    std::printf("table     %s\n", csv.c_str());
#ifdef IW_HAVE_REPORTS
    std::printf("plot      %s\n", png.c_str());
#else
    std::printf("plot      skipped: this build has no Qt 6 (study.png needs it)\n");
#endif
  }
  if (r.cancelled) {
    std::fprintf(stderr, "impactwall: stopped by signal %d after %zu of %d variants; %s has the "
                         "rows done\n", g_signal.load(), r.variants.size(), r.total_variants,
                 csv.c_str());
    return stopped_status();
  }
  return 0;
}

int export_command(const std::string& run_dir, const std::string& format,
                   const std::string& out_dir, const iw::CalculixOptions& options, bool quiet) {
  const iw::CalculixDeck d = iw::export_run(run_dir, format, out_dir, options);
  if (quiet) return 0;
  const std::string deck = (std::filesystem::path(out_dir) / "wall.inp").string();
  std::printf("deck      %s: %d nodes, %d %s elements, section %.4g m\n", deck.c_str(), d.nodes,
              d.elements, d.element_type.c_str(), d.thickness);
  if (options.static_step) {
    std::printf("step      *STATIC: the scene's loads at full magnitude\n");
  } else {
    std::printf("step      *DYNAMIC, DIRECT, ALPHA=0: %ld increments of %.6g s from run time "
                "%.6g s (%.6g s)\n",
                d.increments, d.dt, d.origin, d.duration);
    std::printf("load      interface load on %d nodes, %d amplitude tables (%ld points), impulse "
                "%.6g, %.6g N s (x, y)\n",
                d.loaded_nodes, d.amplitudes, d.amplitude_points, d.impulse_x, d.impulse_y);
  }
  std::printf("printed   %zu elements (stresses) and %zu nodes (displacements) in wall.dat%s\n",
              d.printed_elements.size(), d.printed_nodes.size(),
              options.static_step || options.frd ? ", the fields in wall.frd" : "");
  for (const std::string& n : d.notes) std::printf("note      %s\n", n.c_str());
  std::printf("next      cd %s && ccx -i wall   (docs/calculix.md)\n", out_dir.c_str());
  return 0;
}

int validate_command(bool quick, bool json, const std::string& samples) {
  iw::ValidationOptions options;
  options.quick = quick;
  options.samples_dir = samples.empty() ? default_samples_dir() : samples;
  if (!json) options.log = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  const iw::ValidationReport report = iw::run_validation(options);
  std::printf("%s", json ? (report.json() + "\n").c_str() : report.table().c_str());
  return report.all_pass() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "impactwall: coupled FEM-DEM design tool for rockfall impact walls.\n"
      "Scenes are TOML files (docs/scene-format.md); results go to DIR/results.h5 with\n"
      "DIR/results.xdmf for ParaView and DIR/summary.json.",
      "impactwall"};
  app.set_version_flag("--version", iw::program_version());
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  impactwall run samples/beam_modes.toml -o out/beam\n"
      "  impactwall design samples/impact_wall.toml -o out/wall\n"
      "  impactwall report out/wall\n"
      "  impactwall run samples/beam_modes.toml -o out/t3 --set bodies[0].order=1\n"
      "  impactwall modes samples/beam_modes.toml --count 6\n"
      "  impactwall mesh samples/beam_modes.toml -o beam.msh\n"
      "  impactwall export out/wall --format calculix -o out/wall/ccx --exact\n"
      "  impactwall validate --quick\n"
      "  impactwall study samples/beam_modes.toml -o out/study --vary bodies[0].order=1,2\n"
      "      --vary bodies[0].geometry.element_size=0.5,0.25,0.125\n"
      "  impactwall ensemble samples/impact_wall.toml -o out/mc -n 40 --vary 'dem.materials[0].mu=uniform(0.6,0.9)'\n"
      "Exit codes: 0 ok, 1 program error or failed validation, 2 bad input (the message names\n"
      "file:line:col and the key), 3 the computation failed (the message says why),\n"
      "130 / 143 stopped by Ctrl-C (SIGINT) / SIGTERM: run and design stop at the next step and\n"
      "leave results.h5 and summary.json valid up to the time reached (run.cancelled = true);\n"
      "a second Ctrl-C ends the program at once.");

  std::string scene_path, out_dir, out_file, samples;
  std::vector<std::string> overrides;
  bool quiet = false, quick = false, json = false;
  int count = 0;
  const char* set_help =
      "override a scene key before validation, e.g. --set bodies[0].geometry.element_size=0.1 "
      "(value in TOML syntax; repeatable)";

  int threads = 0;
  app.add_option("--threads", threads,
                 "threads of the engine's parallel loops (default: the machine's hardware "
                 "threads); the results are the same, bit for bit, on any number")
      ->check(CLI::Range(1, 1024));
  app.fallthrough();

  std::string resume_dir;
  const char* resume_help =
      "continue the run stopped in DIR (by Ctrl-C or SIGTERM, which write DIR/checkpoint.iwck) "
      "to the scene's end; the scene and its --set overrides come from the checkpoint, so give "
      "neither, nor -o";
  auto* run = app.add_subcommand("run", "run the analyses of a scene and write the results");
  auto* run_scene_opt = run->add_option("scene", scene_path, "scene file (.toml)");
  auto* run_out_opt = run->add_option("-o,--output", out_dir, "output folder (created if missing)");
  auto* run_set_opt = run->add_option("--set", overrides, set_help);
  run->add_flag("-q,--quiet", quiet, "print nothing but errors");
  run->add_option("--resume", resume_dir, resume_help)
      ->type_name("DIR")
      ->excludes(run_scene_opt)
      ->excludes(run_out_opt)
      ->excludes(run_set_opt);
  run->footer(
      "Stopping and resuming: Ctrl-C (SIGINT) or SIGTERM stops the run at its next step;\n"
      "results.h5 and summary.json end at the time reached and DIR/checkpoint.iwck holds the\n"
      "whole state. `impactwall run --resume DIR` reopens results.h5, drops what was written\n"
      "after the checkpoint, restores the state and runs to the scene's end: every dataset\n"
      "then equals the uninterrupted run's exactly (same build; summary.json differs only in\n"
      "wall times and run.resumed_from_s). A missing, damaged or foreign checkpoint (another\n"
      "scene or build) is refused with exit 2 and DIR is left as it was.\n"
      "Examples:\n"
      "  impactwall run samples/impact_wall.toml -o out/wall     (then Ctrl-C)\n"
      "  impactwall run --resume out/wall");

  bool fail_on_check = false;
  auto* design = app.add_subcommand(
      "design", "run a coupled scene and check the wall against its design code ([design]:\n"
                "NBR 11682 or UNI 11211-4); adds the checks and the verdict to summary.json and\n"
                "writes probes.csv. A failing check is a verdict: exit 0 (3 with --fail-on-check)");
  auto* design_scene_opt =
      design->add_option("scene", scene_path, "scene file (.toml) with an FE wall and rocks");
  auto* design_out_opt =
      design->add_option("-o,--output", out_dir, "output folder (created if missing)");
  auto* design_set_opt = design->add_option("--set", overrides, set_help);
  design->add_option("--resume", resume_dir,
                     std::string(resume_help) + "; then the checks and the report as usual")
      ->type_name("DIR")
      ->excludes(design_scene_opt)
      ->excludes(design_out_opt)
      ->excludes(design_set_opt);
  design->add_flag("-q,--quiet", quiet, "print nothing but errors");
  design->add_flag("--fail-on-check", fail_on_check, "exit 3 when a check fails (for pipelines)");
  int design_ensemble = 0;
  std::uint64_t design_ensemble_seed = 1;
  design->add_option("--ensemble", design_ensemble,
                     "also run N rock paths (each [[dem.sources]] packing seed drawn) and check "
                     "the 95th-percentile actions, with a 95 % confidence interval from the order "
                     "statistics (DIR/ensemble/; a 95 % upper bound needs N >= 72)")
      ->check(CLI::Range(2, 100000))
      ->type_name("N");
  design->add_option("--ensemble-seed", design_ensemble_seed, "seed of the drawn packing seeds")
      ->type_name("S");
  bool no_sensitivity = false;
  design->add_flag("--no-sensitivity", no_sensitivity,
                   "skip the sensitivity reruns (DT/2; DT/2 and h/2; DT/2 and 2 k_n: about 5x "
                   "the run's time on 2 cores) that show whether each check's value converges");

  std::string report_dir;
  bool no_validation = false;
  auto* report = app.add_subcommand(
      "report", "rebuild DIR/report.pdf and DIR/probes.csv from DIR/results.h5 and\n"
                "DIR/summary.json of an earlier `impactwall design` run, without rerunning it");
  report->add_option("dir", report_dir, "output folder of `impactwall design`")->required();
  report->add_flag("--no-validation", no_validation,
                   "leave out the validation appendix (otherwise `validate --quick` runs again, "
                   "a few seconds)");
  report->add_flag("-q,--quiet", quiet, "print nothing but errors");
  report->footer(
      "The scene comes from results.h5 (/meta/scene_text with the overrides in summary.json),\n"
      "the mesh, snapshots and histories from results.h5, the run's figures from summary.json;\n"
      "the design checks are evaluated again from them (summary.json is not changed). The\n"
      "report is the one `impactwall design` wrote, save the provenance table, which adds when\n"
      "it was rebuilt. Exit 2 when DIR, results.h5 or summary.json is missing or damaged or the\n"
      "run was not a design run (the message names the file and what is missing); the\n"
      "earlier report.pdf and probes.csv are then left as they were.\n"
      "Example:\n"
      "  impactwall design samples/impact_wall.toml -o out/wall\n"
      "  impactwall report out/wall");

  auto* modes = app.add_subcommand("modes", "print the natural frequencies of the scene's body");
  modes->add_option("scene", scene_path, "scene file (.toml)")->required();
  modes->add_option("-n,--count", count, "number of modes (default: analysis.modal.modes or 6)")
      ->check(CLI::Range(1, 200));
  modes->add_option("--set", overrides, set_help);

  auto* mesh = app.add_subcommand("mesh", "mesh the scene's body and write it as Gmsh .msh v4.1");
  mesh->add_option("scene", scene_path, "scene file (.toml)")->required();
  mesh->add_option("-o,--output", out_file, "output .msh file")->required();
  mesh->add_option("--set", overrides, set_help);

  auto* validate = app.add_subcommand(
      "validate", "run the validation suite (beam modes against Euler-Bernoulli, Timoshenko and\n"
                  "the mesh-converged 2D value) and print the table; exit 1 if any row fails");
  validate->add_flag("--quick", quick, "coarser mesh sequence and a shorter transient");
  validate->add_flag("--json", json, "print the table as JSON");
  validate->add_option("--samples", samples, "folder with the sample scenes (default: found)");

  std::vector<std::string> vary;
  std::string reference = "finest";
  auto* study = app.add_subcommand(
      "study", "what accuracy costs in time: run every combination of the --vary values,\n"
               "measure each quantity of interest against a reference and its wall time;\n"
               "writes DIR/study.csv, DIR/study.png and DIR/variant_NN/ (each a `run` output)");
  study->add_option("scene", scene_path, "scene file (.toml)")->required();
  study->add_option("--vary", vary,
                    "KEY=v1,v2,...: a scene key as --set takes it and its values, each applied "
                    "as --set KEY=value (repeatable: the variants are the cartesian product, "
                    "the first --vary outermost, numbered variant_01, variant_02, ... in that order)")
      ->required();
  study->add_option("--set", overrides, std::string(set_help).append(", applied to every variant "
                                                                     "before the --vary values"));
  study->add_option("--reference", reference,
                    "finest (default): the last combination, every --vary key at its last "
                    "value, so list values coarse to fine; analytic: Timoshenko f1, f2 of the "
                    "simply supported beam (samples/beam_modes.toml), as `validate` computes them")
      ->check(CLI::IsMember({"finest", "analytic"}));
  study->add_option("-o,--output", out_dir, "output folder (created if missing)")->required();
  study->add_flag("-q,--quiet", quiet, "print nothing but errors");
  study->footer(
      "Quantities, those the scene has: f1, f2 [Hz] (modal); the peak von Mises of each probe\n"
      "(vm_NAME) and of critical node 1 (vm_critical1, coupled), the max |M| of each section\n"
      "(M_NAME) [Pa, N m] (transient); rocks_passed (coupled). Each row also has the run's\n"
      "energy balance error, its steps and wall time (meshing + analyses + writing) and the\n"
      "ratio of that to the reference run's. Error = |q - q_ref| / |q_ref| (empty when the\n"
      "reference is 0 or missing). The coupled peaks follow the rock paths, which are chaotic:\n"
      "their 'error' between variants is partly the scatter of the paths, not convergence.\n"
      "Values: split at commas outside [ ] { } and quotes, so arrays work:\n"
      "  --vary \"loads[0].at=[2.5, 1.0],[5.0, 1.0]\"\n"
      "A bad key or value is reported before anything runs, naming the variant (exit 2). A\n"
      "variant that cannot be computed is a row with status failed and its message; the\n"
      "study goes on. Ctrl-C stops the running variant and the study; study.csv keeps the\n"
      "rows done (exit 130; 143 for SIGTERM). study.png (error against wall time, log-log, one series per\n"
      "quantity) needs Qt 6; without it it is skipped with a message.\n"
      "Examples:\n"
      "  impactwall study samples/beam_modes.toml -o out/mesh --vary bodies[0].order=1,2\n"
      "      --vary bodies[0].geometry.element_size=0.5,0.25,0.125\n"
      "  impactwall study samples/beam_modes.toml -o out/ana --reference analytic\n"
      "      --vary bodies[0].geometry.element_size=0.5,0.25,0.125\n"
      "      --set analysis.transient.duration=0.002 --set \"output.snapshots=[0.0]\"\n"
      "  impactwall study samples/impact_wall.toml -o out/dt --set analysis.transient.duration=1.2\n"
      "      --set \"output.snapshots=[0.0, 1.2]\" --vary analysis.transient.dt=1.6e-5,8e-6,4e-6");

  std::string export_dir, export_format;
  iw::CalculixOptions export_options;
  auto* export_cmd = app.add_subcommand(
      "export", "write the wall of a run as a CalculiX deck (DIR/wall.inp) with the interface\n"
                "load the run recorded, to check its stresses in an independent FE code");
  export_cmd->add_option("run_dir", export_dir, "output folder of `impactwall run` or `design`")
      ->required();
  export_cmd->add_option("--format", export_format, "the deck's format: calculix")->required();
  export_cmd->add_option("-o,--output", out_dir, "folder for wall.inp (created if missing)")
      ->required();
  export_cmd->add_flag("--static", export_options.static_step,
                       "one *STATIC step with the scene's loads at full magnitude (impactwall's "
                       "static analysis) instead of the transient; needs no interface load");
  export_cmd
      ->add_option("--print-elements", export_options.print_elements,
                   "elements (0-based, as in results.h5) whose stresses go to wall.dat at every "
                   "increment, e.g. 12,40 (default: the elements at the scene's probes)")
      ->delimiter(',');
  export_cmd
      ->add_option("--print-nodes", export_options.print_nodes,
                   "nodes (0-based) whose displacements go to wall.dat at every increment "
                   "(default: the scene's probe nodes)")
      ->delimiter(',');
  export_cmd->add_flag("--frd", export_options.frd,
                       "also write the fields (displacements U, stresses S) to wall.frd, at the "
                       "output increments (large: pair it with --every)");
  export_cmd
      ->add_option("--every", export_options.every,
                   "write the outputs (wall.dat and wall.frd) every N increments (default 1; "
                   "CalculiX has one output frequency for both)")
      ->check(CLI::Range(1, 1000000000));
  export_cmd->add_flag("--exact", export_options.exact,
                       "T3 meshes: CalculiX solves impactwall's own discrete model: each T3 as a "
                       "CPE6/CPS6 with its mid-edge nodes tied to the corners (CalculiX then "
                       "integrates the T3's consistent mass exactly; a CPE3 uses one point, "
                       "another mass matrix), plane stress as plane strain with the equivalent "
                       "material; slower to run");
  export_cmd
      ->add_option("--plane-stress-section", export_options.plane_stress_thickness,
                   "plane stress: the section CalculiX gets [m] (default 0.01; every force is "
                   "scaled by it over the scene's thickness): its 2D elements are a layer of 3D "
                   "ones, not quite in plane stress when thick (docs/calculix.md)")
      ->check(CLI::PositiveNumber);
  export_cmd->add_flag("--from-zero", export_options.from_zero,
                       "start the step at t = 0 even when the wall rests until the first "
                       "interface load (no loads of its own, or static equilibrium under "
                       "constant ones; default: start there, in the same state)");
  export_cmd
      ->add_option("--increment-steps", export_options.increment_steps,
                   "CalculiX's increment as K of the run's FE steps (default 1; K must divide the "
                   "step's FE steps): a long record runs K times faster in CalculiX; the load's "
                   "table is the same, and the average acceleration rule stays stable, but a "
                   "mode of frequency omega is off in period by about (omega K DT)^2 / 12 and the "
                   "modes above 1 / (K DT) are not resolved (docs/calculix.md: on the sample's "
                   "base corners K = 5 moved the peaks by 5-23 %)")
      ->check(CLI::Range(1, 1000000));
  export_cmd->add_flag("-q,--quiet", quiet, "print nothing but errors");
  export_cmd->footer(
      "The run must have recorded its interface load: the load the rocks put on the wall at\n"
      "every FE step (scene option output.interface_loads, results.h5 /interface_loads). The\n"
      "deck holds the mesh (CalculiX numbers = impactwall's + 1), the material, the section, the\n"
      "supports, the scene's own loads, Rayleigh damping, one *AMPLITUDE per loaded node and\n"
      "direction and a *DYNAMIC step with ALPHA=0 (the average acceleration rule SS22 uses with\n"
      "theta1 = theta2 = 1/2) at the run's DT. Units SI. Plane stress gets a 0.01 m section and\n"
      "forces scaled to it (CalculiX's 2D elements are a layer of 3D ones). Exit 2 when RUN_DIR\n"
      "has no results.h5 or no interface load, or the format is unknown.\n"
      "Which deck: --exact (T3 meshes) makes CalculiX solve impactwall's own discrete model\n"
      "(the T3's consistent mass, plane stress as plane strain with the equivalent material):\n"
      "the stresses then agree within 0.03 % of the peak on the one-rock impact (what the\n"
      "load's table does in time). The default CPE3 deck keeps CalculiX's one-point mass: the\n"
      "same impact's stress histories differ by 15-18 % of the peak, its peaks by 1.5 % at most.\n"
      "Examples:\n"
      "  impactwall run samples/one_rock.toml -o out/rock --set output.interface_loads=true\n"
      "  impactwall export out/rock --format calculix -o out/rock/ccx\n"
      "  cd out/rock/ccx && ccx -i wall     (wall.dat: the printed stresses, every increment)\n"
      "  impactwall export out/rock --format calculix -o out/rock/exact --exact --print-elements 196,111\n"
      "  impactwall export out/rock --format calculix -o out/rock/ccx --frd --every 20\n"
      "See docs/calculix.md for the checks and the agreement measured.");

  iw::EnsembleCommand ensemble_cmd;
  auto* ensemble = iw::add_ensemble_command(app, ensemble_cmd);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "impactwall: %s (see impactwall --help)\n", e.what());
    return 2;
  }

  iw::set_thread_count(threads > 0 ? threads : iw::default_thread_count());
  try {
    const auto need_scene = [&](const char* command) {
      if (scene_path.empty() || out_dir.empty())
        throw iw::InputError(std::string(command) + ": give a scene file and -o DIR, or "
                             "--resume DIR (see impactwall " + command + " --help)");
    };
    if (*run) {
      if (!resume_dir.empty()) return resume_command(resume_dir, quiet);
      need_scene("run");
      return run_command(scene_path, overrides, out_dir, quiet);
    }
    if (*design) {
      if (resume_dir.empty()) need_scene("design");
      return design_command(scene_path, overrides, out_dir, quiet, fail_on_check, resume_dir,
                            design_ensemble, design_ensemble_seed, !no_sensitivity);
    }
    if (*report) return report_command(report_dir, quiet, !no_validation);
    if (*modes) return modes_command(scene_path, overrides, count);
    if (*mesh) return mesh_command(scene_path, overrides, out_file);
    if (*validate) return validate_command(quick, json, samples);
    if (*export_cmd)
      return export_command(export_dir, export_format, out_dir, export_options, quiet);
    if (*study) return study_command(scene_path, vary, overrides, reference, out_dir, quiet);
    if (*ensemble) return install_stop_handlers(), iw::ensemble_command(ensemble_cmd, &g_stop, &g_signal);
  } catch (const iw::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const iw::SolverError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
