// What the CLI's subcommands share (app/cli/*.cpp): the stop signal, the progress bar, the
// printed run summary, the sample folder and the help texts used by several subcommands.
#pragma once

#include "workflows/pipeline.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace iw {
struct ValidationReport;
}

namespace iw::cli {

/// A subcommand: its CLI11 node, and what runs it once the command line is parsed (returning
/// the exit status). Each subcommand's file adds one (app/cli/commands.h).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Set by the first SIGINT / SIGTERM once install_stop_handlers() ran: every driver polls it
/// and stops at its next step. The handler also restores the default action, so a second
/// signal ends the program at once.
std::atomic<bool>& stop_flag();
/// The signal that set stop_flag() (0 while none did).
std::atomic<int>& stop_signal();
void install_stop_handlers();
/// Exit status of a run stopped by a signal: 128 + the signal, as a shell reports it.
int stopped_status();

/// "%.3g".
std::string fmt_g(double v);

/// The sample scenes: beside the build tree first (build/bin/../../samples), then the
/// installed share folder, then the source tree.
std::string default_samples_dir();

/// Help shared by the subcommands that take --set, and by those that take --resume.
extern const char* const kSetHelp;
extern const char* const kResumeHelp;

/// A one-line progress bar on stdout, only when stdout is a terminal and only once the run has
/// taken more than a second (short runs stay quiet).
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  void operator()(double fraction);
  void finish();

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Runs a scene (or resumes one) into out_dir with the progress bar, the stop signal and a
/// checkpoint on stop, and prints what it did unless quiet. `command` names the subcommand
/// the resume hint gives.
RunOutcome run_and_report(const Scene& scene, const std::string& out_dir, bool quiet,
                          ResumePoint* resume = nullptr, const char* command = "run");

#ifdef IW_HAVE_REPORTS
/// Now, as the report writes dates ("2026-12-24 10:00 UTC").
std::string today();
/// "2024-05-01T12:34:56Z" (results.h5's /meta@created) as the report writes dates.
std::string report_date(const std::string& iso);
/// The quick validation table the report carries as its appendix.
ValidationReport report_validation();
#endif

}  // namespace iw::cli
