// The `impactwall ensemble` subcommand: its options and help, threads on one machine and, in a
// build with MPI launched by mpirun, the ranks, whose records are gathered on rank 0 into one
// DIR/ensemble.csv, DIR/ensemble.json, the histograms and DIR/ensemble.pdf.
#pragma once

#include "core/sim/fe_analysis.h"

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace iw {

struct EnsembleCommand {
  std::string scene_path, out_dir;
  std::vector<std::string> vary, overrides;
  int samples = 0;
  std::uint64_t seed = 1;
  /// Samples run at once (-j/--jobs); 0: the machine's hardware concurrency (1 per rank under
  /// MPI). Each sample's own loops use the global --threads.
  int jobs = 0;
  int jobs_old_name = 0;      ///< the same given as `ensemble --threads` (the former name)
  bool keep_runs = false, quiet = false;
};

/// Adds `ensemble` with its options to `app`, filling `cmd` when parsed.
CLI::App* add_ensemble_command(CLI::App& app, EnsembleCommand& cmd);

/// Runs it. Throws InputError (exit 2) for bad input, before any sample runs. Returns 0, or
/// 128 + *signal when `cancel` stopped it (the outputs then hold the samples finished).
int ensemble_command(const EnsembleCommand& cmd, const CancelFlag* cancel,
                     const std::atomic<int>* signal);

}  // namespace iw
