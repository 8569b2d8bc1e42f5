// `impactwall run SCENE -o DIR` and `impactwall run --resume DIR`.
#include "app/cli/commands.h"

#include "core/io/scene_loader.h"
#include "core/error.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace iw::cli {

namespace {

struct RunArgs {
  std::string scene_path, out_dir, resume_dir;
  std::vector<std::string> overrides;
  bool quiet = false;
};

int run(const RunArgs& a) {
  if (!a.resume_dir.empty()) {
    ResumePoint point = resume_point(a.resume_dir);
    const RunOutcome out = run_and_report(point.scene, a.resume_dir, a.quiet, &point);
    return out.cancelled ? stopped_status() : 0;
  }
  if (a.scene_path.empty() || a.out_dir.empty())
    throw InputError("run: give a scene file and -o DIR, or --resume DIR (see impactwall run "
                     "--help)");
  const RunOutcome out =
      run_and_report(load_scene_file(a.scene_path, a.overrides), a.out_dir, a.quiet);
  return out.cancelled ? stopped_status() : 0;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* run_cmd = app.add_subcommand("run", "run the analyses of a scene and write the results");
  auto* scene_opt = run_cmd->add_option("scene", a->scene_path, "scene file (.toml)");
  auto* out_opt = run_cmd->add_option("-o,--output", a->out_dir, "output folder (created if missing)");
  auto* set_opt = run_cmd->add_option("--set", a->overrides, kSetHelp);
  run_cmd->add_flag("-q,--quiet", a->quiet, "print nothing but errors");
  run_cmd->add_option("--resume", a->resume_dir, kResumeHelp)
      ->type_name("DIR")
      ->excludes(scene_opt)
      ->excludes(out_opt)
      ->excludes(set_opt);
  run_cmd->footer(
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
  return {run_cmd, [a] { return run(*a); }};
}

}  // namespace iw::cli
