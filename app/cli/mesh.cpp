// `impactwall mesh SCENE -o FILE.msh`: the scene's body meshed, as Gmsh .msh v4.1.
#include "app/cli/commands.h"

#include "core/io/scene_loader.h"
#include "meshing/wall_mesher.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace iw::cli {

namespace {

struct MeshArgs {
  std::string scene_path, out_file;
  std::vector<std::string> overrides;
};

int mesh(const MeshArgs& a) {
  const Scene scene = load_scene_file(a.scene_path, a.overrides);
  const FeMesh m = mesh_scene_body(scene);
  write_msh(m, a.out_file);
  std::printf("%s: %d nodes, %d %s elements, area %.6g m^2; sets:", a.out_file.c_str(),
              m.n_nodes(), m.n_elements(), m.order == 1 ? "T3" : "T6", mesh_area(m));
  for (const auto& [name, set] : m.node_sets) std::printf(" %s", name.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

Command add_mesh(CLI::App& app) {
  auto a = std::make_shared<MeshArgs>();
  auto* cmd = app.add_subcommand("mesh", "mesh the scene's body and write it as Gmsh .msh v4.1");
  cmd->add_option("scene", a->scene_path, "scene file (.toml)")->required();
  cmd->add_option("-o,--output", a->out_file, "output .msh file")->required();
  cmd->add_option("--set", a->overrides, kSetHelp);
  return {cmd, [a] { return mesh(*a); }};
}

}  // namespace iw::cli
