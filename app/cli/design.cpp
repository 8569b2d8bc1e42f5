// `impactwall design SCENE -o DIR`: the coupled run, its design checks (workflows/design.h),
// their sensitivity reruns or ensemble, the console table and report.pdf.
#include "app/cli/commands.h"

#include "workflows/design.h"
#include "workflows/ensemble.h"
#include "workflows/sensitivity.h"
#include "workflows/validation.h"
#ifdef IW_HAVE_REPORTS
#include "reports/report.h"
#endif
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/results/summary.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace iw::cli {

namespace {

struct DesignArgs {
  std::string scene_path, out_dir, resume_dir;
  std::vector<std::string> overrides;
  bool quiet = false, fail_on_check = false, no_sensitivity = false;
  int ensemble = 0;
  std::uint64_t ensemble_seed = 1;
};

/// True (after saying so) when a signal stopped the reruns: the checks are then not written.
bool stopped(const char* what) {
  if (!stop_flag().load()) return false;
  std::fprintf(stderr, "impactwall: %s stopped: design checks and report skipped\n", what);
  return true;
}

/// The reruns beside the run: the sensitivity (DT/2; DT/2 and h/2; DT/2 and 2 k_n) on the run
/// or, with --ensemble, the ensemble and the sensitivity on its percentiles. False when a
/// signal stopped them.
bool run_reruns(const DesignArgs& a, const RunOutcome& out, bool resumed, DesignOutcome& d) {
  std::function<void(const std::string&)> log_line;
  if (!a.quiet)
    log_line = [](const std::string& s) {
      std::printf("          %s\n", s.c_str());
      std::fflush(stdout);
    };
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool sensitivity = !a.no_sensitivity;
  if (sensitivity && resumed) {
    if (!a.quiet)
      std::printf("sensitivity skipped (a resumed run: rerun `impactwall design SCENE` for it)\n");
  } else if (sensitivity && a.ensemble == 0) {
    if (!a.quiet)
      std::printf("sensitivity  3 reruns: DT/2; DT/2 and h/2; DT/2 and 2 k_n "
                  "(--no-sensitivity skips them)\n");
    d.sensitivity = run_design_sensitivity(a.scene_path, a.overrides, d, out.coupled->fe.dt,
                                           out.coupled->wall_time_s, cores, &stop_flag(),
                                           log_line);
    if (stopped("the sensitivity reruns were")) return false;
  }
  if (a.ensemble == 0) return true;
  const std::string dir = (std::filesystem::path(a.out_dir) / "ensemble").string();
  if (!a.quiet)
    std::printf("ensemble  %d rock paths (the packing seeds drawn from seed %llu) -> %s\n",
                a.ensemble, static_cast<unsigned long long>(a.ensemble_seed), dir.c_str());
  d.ensemble = run_design_ensemble(a.scene_path, a.overrides, a.ensemble, a.ensemble_seed, cores,
                                   dir, &stop_flag(), log_line);
  if (stopped("the ensemble was")) return false;
  if (!sensitivity) return true;
  // On a chaotic rock path the reruns change the path with the step or the mesh; on the
  // ensemble's percentiles they measure the discretization (docs/accuracy.md).
  if (!a.quiet)
    std::printf("sensitivity  3 reruns of the %d-path ensemble: DT/2; DT/2 and h/2; DT/2 and "
                "2 k_n (--no-sensitivity skips them)\n", a.ensemble);
  d.sensitivity = run_design_sensitivity_ensemble(a.scene_path, a.overrides, *d.ensemble,
                                                  a.ensemble_seed, out.coupled->fe.dt, cores,
                                                  dir, &stop_flag(), log_line);
  return !stopped("the sensitivity reruns were");
}

/// The verdict and each check, as the console shows them.
void print_checks(const DesignOutcome& d, const std::string& csv) {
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
}

/// The sensitivity table: each check in the run and the reruns, and the wall replay.
void print_sensitivity(const DesignSensitivity& sv) {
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
    const WallReplay& w = *sv.replay;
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

/// The ensemble's verdict on the 95th percentiles.
void print_ensemble(const DesignEnsemble& e) {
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

/// report.pdf, where this build has the report (Qt 6).
void write_report(const Scene& scene, const RunOutcome& out, const DesignOutcome& d,
                  const std::string& out_dir, bool quiet) {
#ifdef IW_HAVE_REPORTS
  const ValidationReport validation = report_validation();
  ReportInputs ri;
  ri.scene = &scene;
  ri.mesh = &out.mesh;
  ri.run = &*out.coupled;
  ri.design = &d;
  ri.validation = &validation;
  ri.program_version = program_version();
  ri.date = today();
  ri.results_dir = out_dir;
  const std::string pdf = (std::filesystem::path(out_dir) / "report.pdf").string();
  write_report_pdf(pdf, ri);
  if (!quiet) std::printf("report    %s\n", pdf.c_str());
#else
  (void)scene, (void)out, (void)d, (void)out_dir;
  if (!quiet) std::printf("report    skipped: this build has no Qt 6 (the PDF report needs it)\n");
#endif
}

int design(const DesignArgs& a) {
  if (a.ensemble != 0 && !a.resume_dir.empty())
    throw InputError("--ensemble with --resume: resume the run, then rerun the design with "
                     "--ensemble");
  if (a.resume_dir.empty() && (a.scene_path.empty() || a.out_dir.empty()))
    throw InputError("design: give a scene file and -o DIR, or --resume DIR (see impactwall "
                     "design --help)");
  std::optional<ResumePoint> point;
  if (!a.resume_dir.empty()) point.emplace(resume_point(a.resume_dir));
  DesignArgs args = a;
  if (point) args.out_dir = a.resume_dir;
  const std::string& out_dir = args.out_dir;
  const Scene scene = point ? point->scene : load_scene_file(a.scene_path, a.overrides);
  if (!scene.coupling.enabled)
    throw InputError(a.scene_path + ": design needs a scene with an FE wall ([[bodies]]) and "
                     "rocks ([[dem.discs]] or [[dem.sources]]); use `impactwall run` for "
                     "other scenes");
  if (!scene.design.enabled && !a.quiet)
    std::printf("design    no [design] table: NBR 11682 with its defaults (risk high/high, "
                "C30/37, gamma_c 1.4)\n");
  const RunOutcome out = run_and_report(scene, out_dir, a.quiet, point ? &*point : nullptr,
                                        "design");
  if (out.cancelled) {
    // Checks on part of the run would pass off a partial history as the design's.
    std::fprintf(stderr, "impactwall: design checks and report skipped (the run was stopped)\n");
    return stopped_status();
  }
  DesignOutcome d = evaluate_design(scene, out.mesh, *out.coupled);
  if (!run_reruns(args, out, point.has_value(), d)) return stopped_status();
  add_design_to_summary(out.summary_path, d);
  const std::string csv = (std::filesystem::path(out_dir) / "probes.csv").string();
  write_probe_csv(csv, *out.coupled);
  if (!a.quiet) {
    print_checks(d, csv);
    if (d.sensitivity) print_sensitivity(*d.sensitivity);
    if (d.ensemble) print_ensemble(*d.ensemble);
  }
  write_report(scene, out, d, out_dir, a.quiet);
  return (a.fail_on_check && !d.pass) ? 3 : 0;
}

}  // namespace

Command add_design(CLI::App& app) {
  auto a = std::make_shared<DesignArgs>();
  auto* cmd = app.add_subcommand(
      "design", "run a coupled scene and check the wall against its design code ([design]:\n"
                "NBR 11682 or UNI 11211-4); adds the checks and the verdict to summary.json and\n"
                "writes probes.csv. A failing check is a verdict: exit 0 (3 with --fail-on-check)");
  auto* scene_opt =
      cmd->add_option("scene", a->scene_path, "scene file (.toml) with an FE wall and rocks");
  auto* out_opt =
      cmd->add_option("-o,--output", a->out_dir, "output folder (created if missing)");
  auto* set_opt = cmd->add_option("--set", a->overrides, kSetHelp);
  cmd->add_option("--resume", a->resume_dir,
                     std::string(kResumeHelp) + "; then the checks and the report as usual")
      ->type_name("DIR")
      ->excludes(scene_opt)
      ->excludes(out_opt)
      ->excludes(set_opt);
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing but errors");
  cmd->add_flag("--fail-on-check", a->fail_on_check, "exit 3 when a check fails (for pipelines)");
  cmd->add_option("--ensemble", a->ensemble,
                     "also run N rock paths (each [[dem.sources]] packing seed drawn) and check "
                     "the 95th-percentile actions, with a 95 % confidence interval from the order "
                     "statistics (DIR/ensemble/; a 95 % upper bound needs N >= 72)")
      ->check(CLI::Range(2, 100000))
      ->type_name("N");
  cmd->add_option("--ensemble-seed", a->ensemble_seed, "seed of the drawn packing seeds")
      ->type_name("S");
  cmd->add_flag("--no-sensitivity", a->no_sensitivity,
                   "skip the sensitivity reruns (DT/2; DT/2 and h/2; DT/2 and 2 k_n: about 5x "
                   "the run's time on 2 cores) that show whether each check's value converges");
  return {cmd, [a] { return design(*a); }};
}

}  // namespace iw::cli
