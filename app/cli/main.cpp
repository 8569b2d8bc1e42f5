// impactwall: the headless command-line front end. Each subcommand lives in its own file
// (app/cli/commands.h); main parses the command line, runs the one given and turns errors into
// one line and an exit code (0 ok, 1 program error, 2 bad input, 3 the computation failed in a
// way the message explains, 128 + signal when stopped by SIGINT or SIGTERM, the results then
// ending where the run stopped).
#include "app/cli/commands.h"

#include "core/error.h"
#include "core/results/summary.h"
#include "core/parallel.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <vector>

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

  int threads = 0;
  app.add_option("--threads", threads,
                 "threads of the engine's parallel loops (default: the machine's hardware "
                 "threads); the results are the same, bit for bit, on any number")
      ->check(CLI::Range(1, 1024));
  app.fallthrough();

  namespace cli = iw::cli;
  const std::vector<cli::Command> commands = {
      cli::add_run(app),      cli::add_design(app), cli::add_report(app),
      cli::add_modes(app),    cli::add_mesh(app),   cli::add_validate(app),
      cli::add_study(app),    cli::add_export(app), cli::add_ensemble(app)};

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
    for (const cli::Command& c : commands)
      if (*c.app) return c.run();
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
