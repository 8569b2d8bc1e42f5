// `impactwall modes SCENE`: the natural frequencies of the scene's body.
#include "app/cli/commands.h"

#include "core/io/scene_loader.h"
#include "core/sim/fe_analysis.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace iw::cli {

namespace {

struct ModesArgs {
  std::string scene_path;
  std::vector<std::string> overrides;
  int count = 0;
};

int modes(const ModesArgs& a) {
  Scene scene = load_scene_file(a.scene_path, a.overrides);
  scene.static_analysis.enabled = false;
  scene.transient.enabled = false;
  scene.output = {};
  scene.modal.enabled = true;
  if (a.count > 0) scene.modal.n_modes = a.count;
  FeAnalysis analysis(scene, mesh_scene_body(scene));
  const FeRunResult r = analysis.run(nullptr);
  std::printf("%-6s %14s %14s\n", "mode", "frequency_Hz", "period_s");
  for (std::size_t k = 0; k < r.modes_hz.size(); ++k)
    std::printf("%-6zu %14.5f %14.6g\n", k + 1, r.modes_hz[k], 1.0 / r.modes_hz[k]);
  std::printf("(%d free DOFs, %.2f s)\n", analysis.model().n_free(), r.wall_time_s);
  return 0;
}

}  // namespace

Command add_modes(CLI::App& app) {
  auto a = std::make_shared<ModesArgs>();
  auto* cmd = app.add_subcommand("modes", "print the natural frequencies of the scene's body");
  cmd->add_option("scene", a->scene_path, "scene file (.toml)")->required();
  cmd->add_option("-n,--count", a->count, "number of modes (default: analysis.modal.modes or 6)")
      ->check(CLI::Range(1, 200));
  cmd->add_option("--set", a->overrides, kSetHelp);
  return {cmd, [a] { return modes(*a); }};
}

}  // namespace iw::cli
