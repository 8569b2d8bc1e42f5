// The CLI's subcommands, one file each under app/cli/; main.cpp adds them in this order.
#pragma once

#include "app/cli/common.h"

namespace iw::cli {

Command add_run(CLI::App& app);       // run.cpp: run, and run --resume
Command add_design(CLI::App& app);    // design.cpp
Command add_report(CLI::App& app);    // report.cpp
Command add_modes(CLI::App& app);     // modes.cpp
Command add_mesh(CLI::App& app);      // mesh.cpp
Command add_validate(CLI::App& app);  // validate.cpp
Command add_study(CLI::App& app);     // study.cpp
Command add_export(CLI::App& app);    // export.cpp
Command add_ensemble(CLI::App& app);  // ensemble_command.cpp

}  // namespace iw::cli
