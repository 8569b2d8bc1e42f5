// `impactwall validate`: the validation suite's table (workflows/validation.h).
#include "app/cli/commands.h"

#include "workflows/validation.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace iw::cli {

namespace {

struct ValidateArgs {
  bool quick = false, json = false;
  std::string samples;
};

int validate(const ValidateArgs& a) {
  ValidationOptions options;
  options.quick = a.quick;
  options.samples_dir = a.samples.empty() ? default_samples_dir() : a.samples;
  if (!a.json) options.log = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  const ValidationReport report = run_validation(options);
  std::printf("%s", a.json ? (report.json() + "\n").c_str() : report.table().c_str());
  return report.all_pass() ? 0 : 1;
}

}  // namespace

Command add_validate(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  auto* cmd = app.add_subcommand(
      "validate", "run the validation suite (beam modes against Euler-Bernoulli, Timoshenko and\n"
                  "the mesh-converged 2D value) and print the table; exit 1 if any row fails");
  cmd->add_flag("--quick", a->quick, "coarser mesh sequence and a shorter transient");
  cmd->add_flag("--json", a->json, "print the table as JSON");
  cmd->add_option("--samples", a->samples, "folder with the sample scenes (default: found)");
  return {cmd, [a] { return validate(*a); }};
}

}  // namespace iw::cli
