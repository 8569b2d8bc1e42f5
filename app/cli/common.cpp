// What the CLI's subcommands share (common.h).
#include "app/cli/common.h"

#include "workflows/validation.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <unistd.h>

namespace iw::cli {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) {
  g_stop.store(true);
  g_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

/// What a run did, as `impactwall run` prints it.
void print_run_summary(const Scene& scene, const RunOutcome& out, const std::string& out_dir) {
  const auto& r = out.result;
  std::printf("scene     %s (%s)\n", scene.source_path.c_str(), scene.title.c_str());
  if (out.mesh.n_nodes() > 0)
    std::printf("mesh      %d nodes, %d %s elements\n", out.mesh.n_nodes(),
                out.mesh.n_elements(), out.mesh.order == 1 ? "T3" : "T6");
  std::printf("effects  ");
  if (out.coupled) {
    for (const auto& e : out.coupled->effects) std::printf(" %s", e.c_str());
  } else {
    for (const auto& e : r.effects) std::printf(" %s", e.c_str());
    if (out.dem)
      for (const auto& e : out.dem->effects) std::printf(" %s", e.c_str());
  }
  std::printf("\n");
  if (!r.modes_hz.empty()) {
    std::printf("modes    ");
    for (double f : r.modes_hz) std::printf(" %.3f", f);
    std::printf(" Hz\n");
  }
  // In a coupled run the FE ledger alone counts the rocks' work as imbalance; the coupled
  // ledger (printed with the coupling) is the one that closes.
  char rest[96] = "";
  if (r.steps_at_rest > 0)
    std::snprintf(rest, sizeof rest, " (%ld at rest, not solved)", r.steps_at_rest);
  if (r.steps > 0 && out.coupled)
    std::printf("transient %ld steps%s of %.3g s (%.4g s simulated)\n", r.steps, rest, r.dt,
                r.duration);
  else if (r.steps > 0)
    std::printf("transient %ld steps%s of %.3g s (%.4g s simulated), energy balance error %.2e\n",
                r.steps, rest, r.dt, r.duration, r.max_relative_energy_error);
  if (out.dem) {
    const auto& d = *out.dem;
    std::printf("discs     %d, %d left the domain, max speed %.3g m/s\n", d.discs_initial,
                d.discs_removed, d.max_speed);
    std::printf("dem       %ld steps of %.3g s (critical %.3g s, k_n %.3g N/m%s), %.4g s "
                "simulated, energy balance error %.2e\n",
                d.steps, d.dt, d.dt_critical, d.normal_stiffness,
                d.stiffness_auto ? " auto" : "", d.duration, d.max_relative_energy_error);
    if (!out.coupled)
      for (const auto& w : d.warnings) std::printf("warning   %s\n", w.c_str());
  }
  if (out.coupled) {
    const auto& c = *out.coupled;
    std::printf("coupling  %d pinballs, %d DEM steps per FE step, coupled energy balance error "
                "%.2e\n",
                c.pinballs, c.substeps, c.max_relative_energy_error);
    const CoupledPhases& ph = c.phases;
    const double steps = std::max<double>(1.0, static_cast<double>(ph.steps));
    std::printf("time      per FE step (us): detection %.2f, contact forces %.2f, DEM "
                "integration %.2f, FE solve %.2f, coupling %.2f, output %.2f (%.0f steps, "
                "%.2f s)\n",
                1e6 * ph.detection / steps, 1e6 * ph.contact_forces / steps,
                1e6 * ph.dem_integration / steps, 1e6 * ph.fe_solve / steps,
                1e6 * ph.coupling / steps, 1e6 * ph.output / steps, steps, ph.total());
    std::printf("rocks     %d retained, %d passed over the wall, highest point at the wall "
                "%.3g m\n",
                c.retained, c.passed, c.highest_at_wall);
    for (std::size_t q = 0; q < c.critical.size(); ++q)
      std::printf("critical  node %-5d (%.3g, %.3g) m: max von Mises %.4g MPa at t = %.4g s\n",
                  c.critical[q].node, c.critical[q].position.x(), c.critical[q].position.y(),
                  c.critical[q].max_von_mises / 1e6, c.critical[q].time_of_max);
  }
  for (const auto& p : r.probes)
    std::printf("probe     %-16s max von Mises %.4g MPa at t = %.4g s\n", p.name.c_str(),
                p.max_von_mises / 1e6, p.time_of_max);
  for (const auto& w : out.coupled ? out.coupled->warnings : r.warnings)
    std::printf("warning   %s\n", w.c_str());
  const double wall = out.dem ? out.dem->wall_time_s : r.wall_time_s;
  const char* xdmf = out.coupled ? "results.xdmf and results_discs.xdmf"
                     : out.dem   ? "results_discs.xdmf"
                                 : "results.xdmf";
  std::printf("results   %s, %s, %s (%.2f s)\n", out.results_path.c_str(),
              (std::filesystem::path(out_dir) / xdmf).c_str(), out.summary_path.c_str(), wall);
}

}  // namespace

std::atomic<bool>& stop_flag() { return g_stop; }
std::atomic<int>& stop_signal() { return g_signal; }

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

int stopped_status() { return 128 + g_signal.load(); }

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

const char* const kSetHelp =
    "override a scene key before validation, e.g. --set bodies[0].geometry.element_size=0.1 "
    "(value in TOML syntax; repeatable)";
const char* const kResumeHelp =
    "continue the run stopped in DIR (by Ctrl-C or SIGTERM, which write DIR/checkpoint.iwck) "
    "to the scene's end; the scene and its --set overrides come from the checkpoint, so give "
    "neither, nor -o";

std::string default_samples_dir() {
  // Next to the executable's build tree first (build/bin/../../samples), then the source tree.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (auto p : {exe.parent_path() / "../../samples", exe.parent_path() / "../share/impactwall/samples"})
      if (std::filesystem::exists(p / "beam_modes.toml")) return std::filesystem::weakly_canonical(p).string();
  }
  return IW_SOURCE_SAMPLES;
}

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled && isatty(STDOUT_FILENO)) {}

void ProgressBar::operator()(double fraction) {
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < 1.0 && fraction < 1.0) return;
  const int width = 40, filled = static_cast<int>(fraction * width);
  const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::printf("\r[%s%s] %5.1f %%  %6.1f s elapsed, %6.1f s left", std::string(filled, '#').c_str(),
              std::string(width - filled, '.').c_str(), 100.0 * fraction, elapsed, eta);
  std::fflush(stdout);
  shown_ = true;
  if (fraction >= 1.0) finish();
}

void ProgressBar::finish() {
  if (shown_) std::printf("\n");
  shown_ = false;
}

RunOutcome run_and_report(const Scene& scene, const std::string& out_dir, bool quiet,
                          ResumePoint* resume, const char* command) {
  ProgressBar bar(!quiet);
  RunOptions options;
  options.out_dir = out_dir;
  options.progress = [&bar](double f) { bar(f); };
  options.cancel = &stop_flag();
  options.checkpoint = true;
  install_stop_handlers();
  if (resume && !quiet)
    std::printf("resume    %s at t = %.6g s\n", resume->checkpoint_path.c_str(),
                resume->header.time);
  const RunOutcome out = run_scene(scene, options, resume);
  bar.finish();
  if (!quiet) print_run_summary(scene, out, out_dir);
  if (out.cancelled)
    std::fprintf(stderr,
                 "impactwall: stopped by signal %d at t = %.6g s; the results end there "
                 "(summary.json run.cancelled = true)\n",
                 stop_signal().load(), out.coupled ? out.coupled->time_reached
                                  : out.dem   ? out.dem->time_reached
                                              : out.result.time_reached);
  if (out.cancelled && !out.checkpoint_path.empty())
    std::fprintf(stderr, "impactwall: checkpoint %s written; continue with `impactwall %s "
                 "--resume %s`\n", out.checkpoint_path.c_str(), command, out_dir.c_str());
  return out;
}

#ifdef IW_HAVE_REPORTS
std::string today() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buf;
}

/// "2024-05-01T12:34:56Z" (results.h5's /meta@created) as the report writes dates.
std::string report_date(const std::string& iso) {
  if (iso.size() < 16 || iso[10] != 'T') return iso;
  return iso.substr(0, 10) + " " + iso.substr(11, 5) + " UTC";
}

/// The quick validation table the report carries as its appendix.
ValidationReport report_validation() {
  ValidationOptions vo;
  vo.quick = true;
  vo.samples_dir = default_samples_dir();
  return run_validation(vo);
}
#endif

}  // namespace iw::cli
