// `impactwall study SCENE --vary ...`: what accuracy costs in time (workflows/study.h).
#include "app/cli/commands.h"

#include "workflows/study.h"
#ifdef IW_HAVE_REPORTS
#include "reports/study_plot.h"
#endif

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace iw::cli {

namespace {

struct StudyArgs {
  std::string scene_path, out_dir, reference = "finest";
  std::vector<std::string> vary, overrides;
  bool quiet = false;
};

#ifdef IW_HAVE_REPORTS
/// study.png: each quantity's error against the wall time, log-log.
void write_plot(const StudyArgs& a, const StudyResult& r, const std::string& png) {
  namespace fs = std::filesystem;
  std::vector<StudyPlotSeries> series;
  for (std::size_t q = 0; q < r.quantity_names.size(); ++q) {
    StudyPlotSeries s;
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
  write_study_plot(png, std::string("impactwall study: ").append(
                                fs::path(a.scene_path).filename().string()).append(
                                ", error against ").append(
                                a.reference == "analytic" ? "the analytic reference"
                                                        : "the finest variant"),
                       series);
}
#endif

int study(const StudyArgs& a) {
  namespace fs = std::filesystem;
  StudyOptions o;
  o.scene_path = a.scene_path;
  for (const auto& v : a.vary) o.axes.push_back(parse_study_axis(v));
  o.overrides = a.overrides;
  o.out_dir = a.out_dir;
  o.reference = a.reference == "analytic" ? StudyReference::analytic : StudyReference::finest;
  o.cancel = &stop_flag();
  if (!a.quiet) o.log = [](const std::string& s) { std::printf("%s\n", s.c_str()); std::fflush(stdout); };
  install_stop_handlers();
  const StudyResult r = run_study(o);
  fs::create_directories(a.out_dir);
  const std::string csv = (fs::path(a.out_dir) / "study.csv").string();
  r.write_csv(csv);
  [[maybe_unused]] const std::string png = (fs::path(a.out_dir) / "study.png").string();
#ifdef IW_HAVE_REPORTS
  write_plot(a, r, png);
#endif
  if (!a.quiet) {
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
                         "rows done\n", stop_signal().load(), r.variants.size(), r.total_variants,
                 csv.c_str());
    return stopped_status();
  }
  return 0;
}

}  // namespace

Command add_study(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  auto* cmd = app.add_subcommand(
      "study", "what accuracy costs in time: run every combination of the --vary values,\n"
               "measure each quantity of interest against a reference and its wall time;\n"
               "writes DIR/study.csv, DIR/study.png and DIR/variant_NN/ (each a `run` output)");
  cmd->add_option("scene", a->scene_path, "scene file (.toml)")->required();
  cmd->add_option("--vary", a->vary,
                    "KEY=v1,v2,...: a scene key as --set takes it and its values, each applied "
                    "as --set KEY=value (repeatable: the variants are the cartesian product, "
                    "the first --vary outermost, numbered variant_01, variant_02, ... in that order)")
      ->required();
  cmd->add_option("--set", a->overrides, std::string(kSetHelp).append(", applied to every variant "
                                                                     "before the --vary values"));
  cmd->add_option("--reference", a->reference,
                    "finest (default): the last combination, every --vary key at its last "
                    "value, so list values coarse to fine; analytic: Timoshenko f1, f2 of the "
                    "simply supported beam (samples/beam_modes.toml), as `validate` computes them")
      ->check(CLI::IsMember({"finest", "analytic"}));
  cmd->add_option("-o,--output", a->out_dir, "output folder (created if missing)")->required();
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing but errors");
  cmd->footer(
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
  return {cmd, [a] { return study(*a); }};
}

}  // namespace iw::cli
