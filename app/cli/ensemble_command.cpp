// The `impactwall ensemble` subcommand (see ensemble_command.h).
#include "app/cli/ensemble_command.h"

#include "app/cli/commands.h"

#include "workflows/ensemble.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/results/summary.h"
#ifdef IW_HAVE_REPORTS
#include "reports/ensemble_report.h"
#endif
#ifdef IW_HAVE_MPI
// The C API only: OpenMPI's mpi.h pulls in the removed C++ bindings otherwise.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <thread>

namespace iw {

namespace {

/// Launched by mpirun / mpiexec (OpenMPI, or a PMI launcher): the size of the job, else 0.
int launcher_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return std::getenv("PMIX_RANK") ? 1 : 0;
}

std::string now_utc() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buf;
}

/// MPI for the lifetime of the command, when built with it and launched by mpirun.
class MpiSession {
 public:
  MpiSession() {
#ifdef IW_HAVE_MPI
    if (launcher_size() > 0) {
      MPI_Init(nullptr, nullptr);
      active_ = true;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#else
    if (launcher_size() > 1)
      throw InputError("ensemble: launched as one of " + std::to_string(launcher_size()) +
                       " MPI ranks, but this build has no MPI (CMake found none): install "
                       "libopenmpi-dev openmpi-bin (scripts/install-deps) and rebuild, or run "
                       "without mpirun and use --jobs");
#endif
  }
  ~MpiSession() {
#ifdef IW_HAVE_MPI
    if (active_) MPI_Finalize();
#endif
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// An error on some ranks only: the others would wait for it at the gather.
  [[noreturn]] void abort(int code) const {
#ifdef IW_HAVE_MPI
    if (active_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
    std::exit(code);
  }
  /// Every rank's text, in rank order, on rank 0 (the others get their own only).
  std::vector<std::string> gather(const std::string& mine) const {
    std::vector<std::string> all{mine};
#ifdef IW_HAVE_MPI
    if (!active_ || size_ == 1) return all;
    const int n = static_cast<int>(mine.size());
    std::vector<int> sizes(static_cast<std::size_t>(size_)), offsets(sizes.size(), 0);
    MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<char> buf;
    if (rank_ == 0) {
      long total = 0;
      for (std::size_t r = 0; r < sizes.size(); ++r) {
        offsets[r] = static_cast<int>(total);
        total += sizes[r];
      }
      buf.resize(static_cast<std::size_t>(std::max<long>(total, 1)));
    }
    MPI_Gatherv(mine.data(), n, MPI_CHAR, buf.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    if (rank_ == 0) {
      all.clear();
      for (std::size_t r = 0; r < sizes.size(); ++r)
        all.emplace_back(buf.data() + offsets[r], static_cast<std::size_t>(sizes[r]));
    }
#endif
    return all;
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace

CLI::App* add_ensemble_command(CLI::App& app, EnsembleCommand& cmd) {
  auto* e = app.add_subcommand(
      "ensemble",
      "Monte Carlo over a coupled scene: --samples runs, each with its values of the --vary\n"
      "keys drawn from their distributions; percentiles (50, 90, 95, 99) of the peak von\n"
      "Mises, base moment, rock energy at the wall and passing height, and the design checks\n"
      "on the 95th-percentile actions; DIR/ensemble.csv, ensemble.json, ensemble.pdf and\n"
      "ensemble_hist_*.png. Threads here, ranks with `mpirun -n N impactwall ensemble ...`");
  e->add_option("scene", cmd.scene_path, "coupled scene file (.toml): an FE wall, rocks and a "
                                         "base section")->required();
  e->add_option("-n,--samples", cmd.samples, "number of samples")->required()
      ->check(CLI::Range(1, 1000000));
  e->add_option("--seed", cmd.seed,
                "seed S (default 1): sample i's values come from a generator seeded by (S, i, "
                "the --vary's position) only, so they do not depend on threads, ranks or order");
  e->add_option("--vary", cmd.vary,
                "KEY=DISTRIBUTION (repeatable), KEY as --set takes it; the drawn value is applied "
                "as --set KEY=value (see below)")->required();
  e->add_option("--set", cmd.overrides,
                "override a scene key for every sample, before the drawn values (TOML value; "
                "repeatable)");
  e->add_option("-j,--jobs", cmd.jobs,
                "samples run at once on this machine (default: the hardware concurrency; 1 per "
                "rank under mpirun); each sample's own loops take the global --threads, given "
                "before the subcommand")->check(CLI::Range(1, 1024));
  // The former name of --jobs: still accepted, with a note (not listed in the help).
  e->add_option("--threads", cmd.jobs_old_name)->check(CLI::Range(1, 1024))->group("");
  e->add_flag("--keep-runs", cmd.keep_runs,
              "also write each sample's `run` output to DIR/runs/sample_NNNN (results.h5, "
              "xdmf, summary.json); large, and one sample at a time (HDF5 is not thread-safe)");
  e->add_option("-o,--output", cmd.out_dir, "output folder (created if missing)")->required();
  e->add_flag("-q,--quiet", cmd.quiet, "print nothing but errors");
  e->footer(
      "Distributions (the drawn number replaces the call; text around it is kept, so a\n"
      "range can be varied by one end: 'dem.sources[0].radius=[0.05, uniform(0.1,0.2)]'):\n"
      "  uniform(a,b)            a <= x < b, a < b\n"
      "  normal(mu,sigma)        sigma > 0; normal(mu,sigma,lo,hi) truncated to [lo, hi]\n"
      "                          (redrawn until inside)\n"
      "  integer(a,b)            whole numbers a..b, both included (e.g. a packing seed)\n"
      "  choice(v1,v2,...)       TOML values, equally likely (arrays allowed: choice([..],[..]))\n"
      "Keys of samples/impact_wall.toml: rock sizes dem.sources[0].radius, release positions\n"
      "dem.sources[0].seed (the packer's seed) or dem.sources[0].polygon (choice of polygons),\n"
      "restitution dem.materials[0].e_n, coupling.e_n, friction dem.materials[0].mu,\n"
      "coupling.mu, dem.boundaries[0].mu (docs/scene-format.md lists every key).\n"
      "Each sample records: vm_peak (critical node 1), tension_max, compression_max, M_base,\n"
      "V_base (with N at their peaks), energy_at_wall (largest kinetic energy of one rock at\n"
      "the wall line), height_at_wall (passing height above the wall base), speed_95_at_wall,\n"
      "rocks_passed, retained_volume. Percentiles by nearest rank (rank ceil(p/100 n) of the\n"
      "n finished samples, Hyndman and Fan 1996 type 1). The design code of the scene's\n"
      "[design] checks the 95th-percentile actions (ensemble.json design, ensemble.pdf).\n"
      "ensemble.csv and ensemble.json do not depend on --jobs, --threads or the number of ranks; wall\n"
      "times are printed only. A bad distribution or key is an error before any sample runs\n"
      "(exit 2); a sample that cannot be computed is a row with status failed. Ctrl-C stops\n"
      "the running samples; the outputs hold the finished ones (exit 130). docs/ensemble.md.\n"
      "Examples:\n"
      "  impactwall ensemble samples/impact_wall.toml -o out/mc -n 40 --seed 7\n"
      "      --set analysis.transient.duration=1.5 --set \"output.snapshots=[0.0]\"\n"
      "      --vary 'dem.sources[0].radius=[0.05, uniform(0.1,0.2)]'\n"
      "      --vary 'dem.sources[0].seed=integer(1,100000)' --vary 'dem.materials[0].mu=uniform(0.6,0.9)'\n"
      "  mpirun -n 4 impactwall ensemble samples/impact_wall.toml -o out/mc -n 400 ...");
  return e;
}

namespace {

// The samples at once on this rank: --jobs, or its former name --threads (with a note), else
// one under mpirun and the hardware concurrency without.
int samples_at_once(const EnsembleCommand& cmd, const EnsembleOptions& o) {
  int jobs = cmd.jobs;
  if (cmd.jobs_old_name > 0) {
    if (jobs > 0 && jobs != cmd.jobs_old_name)
      throw InputError("ensemble: --jobs " + std::to_string(jobs) + " and --threads " +
                       std::to_string(cmd.jobs_old_name) + " disagree: --threads after "
                       "`ensemble` is the former name of --jobs (samples at once); give --jobs only");
    jobs = cmd.jobs_old_name;
    if (o.rank == 0)
      std::fprintf(stderr, "impactwall: note: `ensemble --threads N` is now `ensemble --jobs N` "
                           "(samples at once); the threads of each sample's loops are the "
                           "global option: impactwall --threads N ensemble ...\n");
  }
  return jobs > 0         ? jobs
         : o.ranks > 1    ? 1
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// This rank's samples, after rank 0 (or every rank keeping runs) has made the output folder.
// Bad input under mpirun stops every rank (exit 2), the message printed once.
std::vector<EnsembleSample> run_rank_samples(const EnsembleOptions& o, bool quiet,
                                             const MpiSession& mpi) {
  namespace fs = std::filesystem;
  try {
    if (o.rank == 0 || o.keep_runs) {
      std::error_code ec;
      fs::create_directories(o.out_dir, ec);
      if (ec) throw InputError(o.out_dir + ": cannot create the output folder: " + ec.message());
    }
    if (!quiet && o.rank == 0)
      std::printf("ensemble  %d samples, seed %llu, %d rank(s) x %d sample(s) at once\n", o.samples,
                  static_cast<unsigned long long>(o.seed), o.ranks, o.threads);
    return run_ensemble_samples(o);
  } catch (const InputError& e) {
    if (o.ranks > 1) {
      // The same on every rank for bad input; an output folder only rank 0 creates: abort all.
      if (o.rank == 0) std::fprintf(stderr, "error: %s\n", e.what());
      std::fflush(stderr);
      mpi.abort(2);
    }
    throw;
  }
}

// The files an ensemble wrote (pngs: the histograms, with reports).
struct EnsembleFiles {
  std::string csv, json, pdf;
  std::vector<std::string> pngs;
};

// The console summary: the percentiles' table, the samples, the design checks on the
// 95th-percentile actions and the files written.
void print_ensemble_summary(const EnsembleResult& r, const EnsembleOptions& o, double wall,
                            const EnsembleFiles& files) {
  std::printf("\n%s", ensemble_table(r).c_str());
  std::printf("samples   %d finished, %d failed, %d not finished; %.2f s wall time on %d "
              "rank(s) x %d sample(s) at once\n",
              r.ok, r.failed, r.cancelled, wall, o.ranks, o.threads);
  if (r.design) {
    const DesignOutcome& d = *r.design;
    std::printf("design    %s on the 95th-percentile actions: %s (governing: %s, utilization "
                "%.3g)\n",
                d.code_name.c_str(), d.pass ? "PASS" : "FAIL", d.governing.c_str(),
                d.governing_utilization);
    for (const auto& c : d.checks)
      std::printf("  %-24s %-4s  demand %-12.4g capacity %-12.4g %-6s u = %.3g\n",
                  c.name.c_str(), c.pass ? "ok" : "FAIL", c.demand, c.capacity, c.unit.c_str(),
                  c.utilization);
  } else {
    std::printf("design    %s\n", r.design_note.c_str());
  }
  std::printf("table     %s\nsummary   %s\n", files.csv.c_str(), files.json.c_str());
#ifdef IW_HAVE_REPORTS
  std::printf("report    %s\n", files.pdf.c_str());
  for (const auto& p : files.pngs) std::printf("histogram %s\n", p.c_str());
#else
  std::printf("report    skipped: this build has no Qt 6 (ensemble.pdf and the histograms need it)\n");
#endif
}

}  // namespace

int ensemble_command(const EnsembleCommand& cmd, const CancelFlag* cancel,
                     const std::atomic<int>* signal) {
  namespace fs = std::filesystem;
  EnsembleOptions o;
  o.scene_path = cmd.scene_path;
  for (const auto& v : cmd.vary) o.variables.push_back(parse_ensemble_variable(v));
  o.overrides = cmd.overrides;
  o.samples = cmd.samples;
  o.seed = cmd.seed;
  o.out_dir = cmd.out_dir;
  o.keep_runs = cmd.keep_runs;
  o.cancel = cancel;
  const MpiSession mpi;
  o.rank = mpi.rank();
  o.ranks = mpi.size();
  o.threads = samples_at_once(cmd, o);
  const std::string tag = o.ranks > 1 ? "[rank " + std::to_string(o.rank) + "] " : "";
  if (!cmd.quiet)
    o.log = [tag](const std::string& s) {
      std::printf("%s%s\n", tag.c_str(), s.c_str());
      std::fflush(stdout);
    };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<EnsembleSample> mine = run_rank_samples(o, cmd.quiet, mpi);
  bool stopped = false;
  for (const auto& s : mine) stopped = stopped || (s.status != "ok" && s.status != "failed");
  const std::vector<std::string> texts = mpi.gather(ensemble_samples_to_text(mine));
  const int stop_code = 128 + (signal ? signal->load() : 0);
  if (o.rank != 0) return stopped ? stop_code : 0;

  std::vector<EnsembleSample> all;
  for (const auto& t : texts)
    for (auto& s : ensemble_samples_from_text(t)) all.push_back(std::move(s));
  const Scene base = load_scene_file(o.scene_path, o.overrides);
  const EnsembleResult r = summarize_ensemble(base, std::move(all));
  for (const auto& s : r.samples) stopped = stopped || (s.status != "ok" && s.status != "failed");
  EnsembleFiles files;
  files.csv = (fs::path(o.out_dir) / "ensemble.csv").string();
  files.json = (fs::path(o.out_dir) / "ensemble.json").string();
  write_ensemble_csv(files.csv, o, r);
  write_ensemble_json(files.json, o, r);
  files.pdf = (fs::path(o.out_dir) / "ensemble.pdf").string();
#ifdef IW_HAVE_REPORTS
  EnsembleReportInputs ri;
  ri.options = &o;
  ri.result = &r;
  ri.program_version = program_version();
  ri.date = now_utc();
  files.pngs = write_ensemble_histograms(o.out_dir, ri);
  write_ensemble_pdf(files.pdf, ri);
#endif
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cmd.quiet) print_ensemble_summary(r, o, wall, files);
  if (stopped) {
    std::fprintf(stderr, "impactwall: stopped by signal %d; %s has the samples finished\n",
                 signal ? signal->load() : 0, files.csv.c_str());
    return stop_code;
  }
  return 0;
}

}  // namespace iw

namespace iw::cli {

Command add_ensemble(CLI::App& app) {
  auto cmd = std::make_shared<EnsembleCommand>();
  CLI::App* sub = add_ensemble_command(app, *cmd);
  return {sub, [cmd] {
            install_stop_handlers();
            return ensemble_command(*cmd, &stop_flag(), &stop_signal());
          }};
}

}  // namespace iw::cli
