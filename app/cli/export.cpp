// `impactwall export RUN_DIR --format calculix -o DIR`: the wall of a run as a CalculiX deck
// (workflows/export_calculix.h, docs/calculix.md).
#include "app/cli/commands.h"

#include "workflows/export_calculix.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace iw::cli {

namespace {

struct ExportArgs {
  std::string run_dir, format, out_dir;
  CalculixOptions options;
  bool quiet = false;
};

int export_deck(const ExportArgs& a) {
  const std::string& out_dir = a.out_dir;
  const CalculixOptions& options = a.options;
  const CalculixDeck d = export_run(a.run_dir, a.format, out_dir, options);
  if (a.quiet) return 0;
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

}  // namespace

Command add_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export", "write the wall of a run as a CalculiX deck (DIR/wall.inp) with the interface\n"
                "load the run recorded, to check its stresses in an independent FE code");
  cmd->add_option("run_dir", a->run_dir, "output folder of `impactwall run` or `design`")
      ->required();
  cmd->add_option("--format", a->format, "the deck's format: calculix")->required();
  cmd->add_option("-o,--output", a->out_dir, "folder for wall.inp (created if missing)")
      ->required();
  cmd->add_flag("--static", a->options.static_step,
                       "one *STATIC step with the scene's loads at full magnitude (impactwall's "
                       "static analysis) instead of the transient; needs no interface load");
  cmd
      ->add_option("--print-elements", a->options.print_elements,
                   "elements (0-based, as in results.h5) whose stresses go to wall.dat at every "
                   "increment, e.g. 12,40 (default: the elements at the scene's probes)")
      ->delimiter(',');
  cmd
      ->add_option("--print-nodes", a->options.print_nodes,
                   "nodes (0-based) whose displacements go to wall.dat at every increment "
                   "(default: the scene's probe nodes)")
      ->delimiter(',');
  cmd->add_flag("--frd", a->options.frd,
                       "also write the fields (displacements U, stresses S) to wall.frd, at the "
                       "output increments (large: pair it with --every)");
  cmd
      ->add_option("--every", a->options.every,
                   "write the outputs (wall.dat and wall.frd) every N increments (default 1; "
                   "CalculiX has one output frequency for both)")
      ->check(CLI::Range(1, 1000000000));
  cmd->add_flag("--exact", a->options.exact,
                       "T3 meshes: CalculiX solves impactwall's own discrete model: each T3 as a "
                       "CPE6/CPS6 with its mid-edge nodes tied to the corners (CalculiX then "
                       "integrates the T3's consistent mass exactly; a CPE3 uses one point, "
                       "another mass matrix), plane stress as plane strain with the equivalent "
                       "material; slower to run");
  cmd
      ->add_option("--plane-stress-section", a->options.plane_stress_thickness,
                   "plane stress: the section CalculiX gets [m] (default 0.01; every force is "
                   "scaled by it over the scene's thickness): its 2D elements are a layer of 3D "
                   "ones, not quite in plane stress when thick (docs/calculix.md)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--from-zero", a->options.from_zero,
                       "start the step at t = 0 even when the wall rests until the first "
                       "interface load (no loads of its own, or static equilibrium under "
                       "constant ones; default: start there, in the same state)");
  cmd
      ->add_option("--increment-steps", a->options.increment_steps,
                   "CalculiX's increment as K of the run's FE steps (default 1; K must divide the "
                   "step's FE steps): a long record runs K times faster in CalculiX; the load's "
                   "table is the same, and the average acceleration rule stays stable, but a "
                   "mode of frequency omega is off in period by about (omega K DT)^2 / 12 and the "
                   "modes above 1 / (K DT) are not resolved (docs/calculix.md: on the sample's "
                   "base corners K = 5 moved the peaks by 5-23 %)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("-q,--quiet", a->quiet, "print nothing but errors");
  cmd->footer(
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
  return {cmd, [a] { return export_deck(*a); }};
}

}  // namespace iw::cli
