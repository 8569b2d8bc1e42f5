// `impactwall report DIR`: the PDF report and probes.csv rebuilt from an earlier design run.
#include "app/cli/commands.h"

#include "workflows/design.h"
#include "workflows/validation.h"
#ifdef IW_HAVE_REPORTS
#include "reports/report.h"
#endif
#include "core/error.h"
#include "core/results/summary.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace iw::cli {

namespace {

struct ReportArgs {
  std::string dir;
  bool no_validation = false, quiet = false;
};

int report(const ReportArgs& a) {
#ifndef IW_HAVE_REPORTS
  (void)a;
  throw InputError("this build has no PDF report (it was built without Qt 6, which the "
                       "report needs): install qt6-base-dev and rebuild");
#else
  namespace fs = std::filesystem;
  const std::string& dir = a.dir;
  const bool quiet = a.quiet, validation = !a.no_validation;
  const StoredDesignRun stored = load_design_run(dir);
  DesignOutcome d = evaluate_design(stored.scene, stored.mesh, stored.run);
  d.ensemble = stored.ensemble;
  d.sensitivity = stored.sensitivity;
  if ((d.pass ? "pass" : "fail") != stored.stored_verdict || d.governing != stored.stored_governing)
    std::fprintf(stderr,
                 "warning: the checks recomputed by %s give %s (governing %s) where %s has %s "
                 "(governing %s); the report shows the recomputed checks\n",
                 program_version().c_str(), d.pass ? "pass" : "fail", d.governing.c_str(),
                 stored.summary_path.c_str(), stored.stored_verdict.c_str(),
                 stored.stored_governing.c_str());
  // Both files are written beside their targets and renamed only once both are complete, so a
  // failure leaves the earlier ones untouched.
  const std::string pdf = (fs::path(dir) / "report.pdf").string();
  const std::string csv = (fs::path(dir) / "probes.csv").string();
  const std::string pdf_tmp = pdf + ".tmp", csv_tmp = csv + ".tmp";
  try {
    write_probe_csv(csv_tmp, stored.run);
    const std::optional<ValidationReport> table =
        validation ? std::optional<ValidationReport>(report_validation()) : std::nullopt;
    ReportInputs ri;
    ri.scene = &stored.scene;
    ri.mesh = &stored.mesh;
    ri.run = &stored.run;
    ri.design = &d;
    ri.validation = table ? &*table : nullptr;
    ri.program_version = stored.program_version;
    ri.date = report_date(stored.created);
    ri.results_dir = dir;
    ri.rebuilt = "by " + program_version() + " (impactwall report) on " + today() +
                 " from results.h5 and summary.json, without rerunning";
    write_report_pdf(pdf_tmp, ri);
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

}  // namespace

Command add_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand(
      "report", "rebuild DIR/report.pdf and DIR/probes.csv from DIR/results.h5 and\n"
                "DIR/summary.json of an earlier `impactwall design` run, without rerunning it");
  cmd->add_option("dir", a->dir, "output folder of `impactwall design`")->required();
  cmd->add_flag("--no-validation", a->no_validation,
                   "leave out the validation appendix (otherwise `validate --quick` runs again, "
                   "a few seconds)");
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing but errors");
  cmd->footer(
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
  return {cmd, [a] { return report(*a); }};
}

}  // namespace iw::cli
