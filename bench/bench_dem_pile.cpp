// DEM throughput on a settled, dense polydisperse 2D pile (DemSystem), side by side with LAMMPS
// where `lmp` is installed, and the per-disc cost and memory over a range of sizes.
//
//  1. The pile: N discs (default 20,000), r uniform in [0.05, 0.15] m, rho = 2600 kg/m^3,
//     thickness 1 m, k_n = 1e7 N/m, k_t = 2/7 k_n, mu = 0.8, e_n = 0.5, e_t = 0.9, dt = 2e-5 s,
//     gravity, floor and side walls 30 m apart. Built with pack_discs (a gravity deposit in the
//     box, 1 um clearance), settled under gravity for --settle steps, then --steps steps timed.
//     Prints its solid fraction (disc area / area under the top surface, and in an interior
//     window), contacts per disc, disc-steps/s and ns per disc-step.
//  2. LAMMPS (skipped with a printed line when `lmp` is absent): the settled discs (positions,
//     velocities, spins, radii) go to a data file, atom_style sphere, dimension 2, fix enforce2d,
//     set density/disc (m = rho pi r^2), fix nve/sphere disc (I = m r^2 / 2), pair_style
//     gran/hooke/history and fix wall/gran for the floor and the side walls with the same k_n,
//     k_t, mu, dt and gravity, and gamma_n, gamma_t mapped from impactwall's dashpots (below).
//     Run single-threaded (OMP_NUM_THREADS=1, one MPI rank); its own "Loop time" of the timed
//     run is compared.
//  1b. Threads: the settled pile continued for --steps steps on 1 and on 2 threads in turn,
//     --thread-repeats times (default 3), each speed-up the ratio of two neighbouring runs.
//  1c. Sleep: the settled pile continued with the sleep rule (DemParameters::sleep, its
//     defaults: v_s 0.01 m/s, T_s 0.1 s, v_w 0.02 m/s) and without it, two copies of the same
//     state: both run --sleep-warm steps (the rule needs T_s to put discs to sleep), then
//     --steps steps each, A B A B (--sleep-rounds rounds), one thread. Prints ns per disc-step of
//     both, their ratio and the fraction asleep.
//  3. Scaling: strips 5 m high, width chosen for each size, --sizes (default 1e3,1e4,1e5; add
//     1e6 with --large), packed in each order of --scale-orders (default spatial; e.g.
//     placement,spatial for an A/B, the orders in turn within each size), settled for
//     --scale-settle steps (5000: the list is then rebuilt a few times per 1000 steps), then
//     clamp(2e7 / N, 100, 2000) steps (or --scale-steps T for every size) timed on one thread,
//     each in a forked child so that its
//     VmRSS difference (before the DemSystem is built, after the timed steps) per disc is its
//     own. --scale-repeats R times the window R times, each from the same settled state (saved
//     and restored, so the same steps bit for bit), and the ratios use the minimum: this VM's
//     speed drifts by up to 1.5x within minutes, which a single 0.3 s window of the smallest
//     size does not average out. --scale-lammps runs LAMMPS (as in 2.) on the same settled
//     strip, as many times, for its own growth with size side by side. One table with the list
//     rebuilds in the timed steps, the CPU time per disc-step (getrusage; less sensitive to
//     other jobs than the wall clock), the share of the RSS in transparent huge pages, the
//     minor page faults of the timed steps, and ratios to the smallest size.
//  --order placement|spatial|auto: the disc order of the pile of sections 1 and 1b (auto: the
//     packer's default, spatial from kSpatialOrderMin = 20,000 discs).
//
// Damping mapping. impactwall: F_n = k_n delta + c_n delta', c_n = 2 zeta_n sqrt(m_eff k_n),
// zeta_n from e_n (clipped law), m_eff = m1 m2 / (m1 + m2); tangential c_t = 2 zeta_t
// sqrt(m_t k_t), m_t = m_eff / 3 for two solid discs. LAMMPS gran/hooke/history: F_n = k_n delta
// - m_eff gamma_n v_n, F_t damping m_eff gamma_t v_t. So gamma_n = c_n / m_eff
// = 2 zeta_n sqrt(k_n / m_eff) and gamma_t = c_t / m_eff, which depend on m_eff where LAMMPS
// takes one constant: they are evaluated for two discs of the mean disc mass. (LAMMPS's wall
// contacts, m_eff = m, then see sqrt(2) less zeta than impactwall's; its normal dashpot is not
// clipped at zero force.)
//
// Usage: bench_dem_pile [--pile N] [--settle S] [--steps T] [--sizes a,b,c] [--large]
//                       [--scale-settle S] [--scale-steps T] [--scale-repeats R] [--scale-lammps]
//                       [--order O] [--scale-orders O1,O2]
//                       [--thread-repeats R] [--no-lammps] [--no-scaling] [--keep-lammps DIR]
//                       [--no-threads] [--no-sleep] [--sleep-warm W] [--sleep-rounds R]
// Timings are the wall clock of one run on the machine it runs on.
#include "core/contact/boundary_contact.h"
#include "core/contact/contact_laws.h"
#include "core/dem/cell_grid.h"
#include "core/dem/dem_system.h"
#include "core/parallel.h"
#include "core/sim/checkpoint.h"
#include "core/dem/discs.h"
#include "meshing/packing.h"

#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

namespace {

constexpr double kRMin = 0.05, kRMax = 0.15, kRho = 2600.0, kKn = 1e7, kKt = 2.0 / 7.0 * kKn;
constexpr double kMu = 0.8, kEn = 0.5, kEt = 0.9, kDt = 2e-5, kG = 9.81, kGap = 1e-6;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long vm_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return 1024L * std::atol(line.c_str() + 6);
  return 0;
}

/// Mean disc area for r uniform in [kRMin, kRMax].
double mean_disc_area() {
  return std::numbers::pi * (kRMin * kRMin + kRMin * kRMax + kRMax * kRMax) / 3.0;
}

struct Box {
  double width, height;   // packing polygon [m]
};

iw::PackingResult pack_box(int n, Box box, unsigned seed, iw::PackingOrder order) {
  iw::PackingSpec spec;
  spec.polygon = {{0, 0}, {box.width, 0}, {box.width, box.height}, {0, box.height}};
  spec.count = n;
  spec.radius.r_min = kRMin;
  spec.radius.r_max = kRMax;
  spec.seed = seed;
  spec.gap = kGap;
  spec.order = order;
  return iw::pack_discs(spec);
}

/// Box for n discs of the given width: room for a deposit at solid fraction 0.65 and more.
Box box_for(int n, double width) {
  return {width, n * mean_disc_area() / (0.65 * width) + 2.0 * kRMax};
}

iw::DemSystem make_system(const iw::PackingResult& p, double width) {
  iw::Discs discs;
  for (Eigen::Index k = 0; k < p.radii.size(); ++k)
    discs.add_disc(p.centres(k, 0), p.centres(k, 1), p.radii(k), kRho, 1.0, 0);
  const double wall_top = 4.0 * p.centres.col(1).maxCoeff() + 10.0;
  iw::RigidPolyline walls;
  walls.points = {{0, wall_top}, {0, 0}, {width, 0}, {width, wall_top}};
  iw::ContactProperties rock{kEn, kEt, kMu, 0.0};
  iw::DemParameters par;
  par.normal_stiffness = kKn;
  par.tangential_stiffness = kKt;
  par.dt = kDt;
  par.gravity = Eigen::Vector2d(0.0, -kG);
  return iw::DemSystem(std::move(discs), {rock}, {walls}, {rock}, par);
}

struct PileStats {
  double top_fraction = 0, window_fraction = 0, mean_top = 0;
  double contacts_per_disc = 0, coordination = 0;
  long pair_contacts = 0, wall_contacts = 0;
};

PileStats pile_stats(const iw::Discs& d, double width) {
  PileStats s;
  const std::size_t n = d.size();
  // Top surface: highest disc edge in columns 0.5 m wide.
  const int ncol = std::max(1, static_cast<int>(width / 0.5));
  const double cw = width / ncol;
  std::vector<double> top(static_cast<std::size_t>(ncol), 0.0);
  double disc_area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = std::clamp(static_cast<int>(d.x[i] / cw), 0, ncol - 1);
    top[static_cast<std::size_t>(c)] = std::max(top[static_cast<std::size_t>(c)], d.y[i] + d.radius[i]);
    disc_area += std::numbers::pi * d.radius[i] * d.radius[i];
  }
  double under = 0;
  for (double t : top) under += cw * t;
  s.mean_top = under / width;
  s.top_fraction = disc_area / under;
  // Interior window: middle half of the width, 20 %..70 % of the mean height.
  const double x0 = 0.25 * width, x1 = 0.75 * width, y0 = 0.2 * s.mean_top, y1 = 0.7 * s.mean_top;
  double in_window = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (d.x[i] >= x0 && d.x[i] < x1 && d.y[i] >= y0 && d.y[i] < y1)
      in_window += std::numbers::pi * d.radius[i] * d.radius[i];
  s.window_fraction = in_window / ((x1 - x0) * (y1 - y0));
  // Contacts with overlap > 0.
  iw::CellGrid grid;
  std::vector<iw::DiscPair> pairs;
  grid.find_pairs(d.x, d.y, d.radius, 0.0, pairs);
  for (const auto& p : pairs)
    if (d.radius[p.i] + d.radius[p.j] > std::hypot(d.x[p.j] - d.x[p.i], d.y[p.j] - d.y[p.i]))
      ++s.pair_contacts;
  for (std::size_t i = 0; i < n; ++i)
    s.wall_contacts += (d.x[i] < d.radius[i]) + (d.x[i] > width - d.radius[i]) + (d.y[i] < d.radius[i]);
  s.contacts_per_disc = static_cast<double>(s.pair_contacts + s.wall_contacts) / static_cast<double>(n);
  s.coordination = static_cast<double>(2 * s.pair_contacts + s.wall_contacts) / static_cast<double>(n);
  return s;
}

double time_steps(iw::DemSystem& sys, int steps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < steps; ++s) sys.step();
  return seconds_since(t0);
}

// ------------------------------------------------------------------------------- LAMMPS

struct LammpsResult {
  bool ran = false;
  double loop_s = 0, process_s = 0;
  int steps = 0, atoms = 0;
  double coordination = 0;   // contacts (disc-disc, both ends) per disc at the end
  std::string error;
};

LammpsResult run_lammps(const iw::Discs& d, double width, double mean_top, int steps,
                        double gamma_n, double gamma_t, const std::string& keep_dir) {
  namespace fs = std::filesystem;
  LammpsResult r;
  const fs::path dir = keep_dir.empty()
                           ? fs::temp_directory_path() / ("iw_bench_dem_pile_" + std::to_string(getpid()))
                           : fs::path(keep_dir);
  fs::create_directories(dir);
  {
    std::ofstream data(dir / "pile.data");
    data.precision(17);
    data << "impactwall bench_dem_pile: settled pile\n\n" << d.size() << " atoms\n1 atom types\n\n"
         << 0.0 << " " << width << " xlo xhi\n"
         << 0.0 << " " << 3.0 * mean_top + 1.0 << " ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
    // id type diameter density x y z (density re-set below with density/disc)
    for (std::size_t i = 0; i < d.size(); ++i)
      data << i + 1 << " 1 " << 2.0 * d.radius[i] << " " << kRho << " " << d.x[i] << " "
           << d.y[i] << " 0\n";
    data << "\nVelocities\n\n";
    for (std::size_t i = 0; i < d.size(); ++i)
      data << i + 1 << " " << d.vx[i] << " " << d.vy[i] << " 0 0 0 " << d.omega[i] << "\n";
  }
  std::ostringstream law;
  law.precision(10);
  law << kKn << " " << kKt << " " << gamma_n << " " << gamma_t << " " << kMu << " 1";
  {
    std::ofstream in(dir / "pile.in");
    in << "# impactwall bench_dem_pile: the same settled pile in LAMMPS\n"
          "units si\ndimension 2\natom_style sphere\nboundary f fm p\ncomm_modify vel yes\n"
          "read_data pile.data\n"
       << "set group all density/disc " << kRho << "\n"
       << "pair_style gran/hooke/history " << law.str() << "\npair_coeff * *\n"
       << "neighbor " << 0.2 * kRMin << " bin\nneigh_modify delay 0 every 1 check yes\n"
       << "timestep " << kDt << "\n"
       << "fix integrate all nve/sphere disc\n"
       << "fix grav all gravity " << kG << " vector 0 -1 0\n"
       << "fix sides all wall/gran hooke/history " << law.str() << " xplane 0 " << width << "\n"
       << "fix floor all wall/gran hooke/history " << law.str() << " yplane 0 NULL\n"
       << "fix flat all enforce2d\n"
       << "compute z all contact/atom\ncompute zsum all reduce sum c_z\n"
       << "thermo_style custom step atoms ke c_zsum\nthermo_modify norm no\nthermo 1000\n"
       << "run 200\n"   // warm-up: neighbour lists and the shear history
       << "run " << steps << "\n";
  }
  const std::string cmd = "cd '" + dir.string() +
                          "' && OMP_NUM_THREADS=1 lmp -in pile.in -log pile.log -screen none";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  r.process_s = seconds_since(t0);
  std::ifstream log(dir / "pile.log");
  std::string line;
  while (std::getline(log, line)) {
    double t = 0, ke = 0, zsum = 0;
    int procs = 0, st = 0, at = 0;
    long step = 0, atoms = 0;
    if (std::sscanf(line.c_str(), "%ld %ld %lf %lf", &step, &atoms, &ke, &zsum) == 4 && atoms > 0)
      r.coordination = zsum / static_cast<double>(atoms);
    if (std::sscanf(line.c_str(), "Loop time of %lf on %d procs for %d steps with %d atoms", &t,
                    &procs, &st, &at) == 4) {
      r.loop_s = t;
      r.steps = st;
      r.atoms = at;
    }
    if (line.rfind("ERROR", 0) == 0) r.error = line;
  }
  r.ran = rc == 0 && r.steps == steps;
  if (!r.ran && r.error.empty()) r.error = "lmp exited with status " + std::to_string(rc);
  if (keep_dir.empty()) fs::remove_all(dir);
  return r;
}

/// LAMMPS's gamma_n, gamma_t [1/s] for impactwall's dashpots, from m_eff of two discs of the
/// mean disc mass (see "Damping mapping" at the top).
std::pair<double, double> lammps_gammas() {
  const double m_mean = kRho * mean_disc_area();
  const double m_eff = 0.5 * m_mean, m_t = m_eff / 3.0;
  const double c_n = iw::damping_coefficient(iw::clipped_damping_ratio_for_restitution(kEn), m_eff, kKn);
  const double c_t = iw::damping_coefficient(iw::damping_ratio_from_restitution(kEt), m_t, kKt);
  return {c_n / m_eff, c_t / m_eff};
}

// ------------------------------------------------------------------------------- scaling

struct Row {
  int n = 0;
  iw::PackingOrder order = iw::PackingOrder::spatial;
  double pack_s = 0, step_s = 0;
  int settle = 0, steps = 0;
  long rebuilds = 0;   // Verlet list rebuilds during the timed steps
  double ns_per_disc_step = 0, contacts_per_disc = 0, rss_per_disc = 0;
  double cpu_ns_per_disc_step = 0;   // CPU time (user + system) of the timed steps
  double huge_fraction = 0;          // AnonHugePages / RSS at the end of the run
  long minor_faults = 0;             // page faults during the timed steps
  int repeats = 1;                   // timed windows, each from the same settled state
  double ns_min = 0, ns_median = 0;  // over the windows [ns per disc-step]
  // LAMMPS on the same settled strip (--scale-lammps): its loop time per atom-step over as many
  // runs as impactwall's windows, and its coordination number (disc-disc) at the end.
  int lmp_runs = 0;
  double lmp_ns_min = 0, lmp_ns_median = 0, lmp_coordination = 0;
  int ok = 0;
};

/// How the scaling rows are run.
struct ScaleOptions {
  int settle = 5000, steps = 0;   // steps 0: clamp(2e7 / N, 100, 2000)
  int repeats = 1;                // timed windows per size, each from the settled state
  bool lammps = false;            // run LAMMPS on the same settled strip as well
  double gamma_n = 0, gamma_t = 0;
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// CPU time of this process, user + system [s], and its minor page faults so far.
std::pair<double, long> cpu_and_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return {sec(u.ru_utime) + sec(u.ru_stime), u.ru_minflt};
}

/// Anonymous memory of this process in transparent huge pages [bytes] (smaps_rollup).
long anon_huge_bytes() {
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("AnonHugePages:", 0) == 0) return 1024L * std::atol(line.c_str() + 14);
  return 0;
}

const char* order_name(iw::PackingOrder o) {
  return o == iw::PackingOrder::placement ? "placement" : o == iw::PackingOrder::spatial ? "spatial" : "auto";
}

iw::PackingOrder parse_order(const std::string& s) {
  if (s == "placement") return iw::PackingOrder::placement;
  if (s == "spatial") return iw::PackingOrder::spatial;
  if (s == "auto") return iw::PackingOrder::automatic;
  std::fprintf(stderr, "bench_dem_pile: order must be placement, spatial or auto (got %s)\n", s.c_str());
  std::exit(2);
}

Row scaling_row(int n, const ScaleOptions& opt, iw::PackingOrder order) {
  Row row;
  row.n = n;
  row.order = order;
  const double height = 5.0;
  const double width = n * mean_disc_area() / (0.8 * height);
  auto t0 = std::chrono::steady_clock::now();
  const iw::PackingResult p = pack_box(n, box_for(n, width), 7u, order);
  row.pack_s = seconds_since(t0);
  malloc_trim(0);
  const long rss0 = vm_rss_bytes();
  iw::DemSystem sys = make_system(p, width);
  row.settle = opt.settle;
  time_steps(sys, opt.settle);
  row.steps = opt.steps > 0 ? opt.steps : std::clamp(static_cast<int>(2e7 / n), 100, 2000);
  row.repeats = std::max(1, opt.repeats);
  // The settled state, for the further windows and for LAMMPS (its bytes are taken out of the
  // memory per disc below).
  iw::CheckpointWriter settled;
  long rss_state = 0;   // what saving it added to the RSS (its bytes and the heap it left)
  if (row.repeats > 1 || opt.lammps) {
    const long before = vm_rss_bytes();
    sys.save_state(settled);
    rss_state = vm_rss_bytes() - before;
  }
  auto from_settled = [&] {
    iw::DemSystem copy = make_system(p, width);
    iw::CheckpointReader in(settled.bytes(), "settled strip");
    copy.restore_state(in);
    return copy;
  };
  const long rebuilds0 = sys.neighbour_rebuilds();
  const auto cpu0 = cpu_and_faults();
  row.step_s = time_steps(sys, row.steps);
  const auto cpu1 = cpu_and_faults();
  row.rebuilds = sys.neighbour_rebuilds() - rebuilds0;
  const long rss1 = vm_rss_bytes();
  row.huge_fraction = static_cast<double>(anon_huge_bytes()) / static_cast<double>(std::max(rss1, 1L));
  row.minor_faults = cpu1.second - cpu0.second;
  const double disc_steps = static_cast<double>(row.steps) * n;
  row.cpu_ns_per_disc_step = 1e9 * (cpu1.first - cpu0.first) / disc_steps;
  row.ns_per_disc_step = 1e9 * row.step_s / disc_steps;
  row.contacts_per_disc = static_cast<double>(sys.n_contacts()) / n;
  row.rss_per_disc =
      static_cast<double>(rss1 - rss0 - rss_state) / n;
  // The further windows, each on a copy of the settled state (the same steps, bit for bit).
  std::vector<double> windows = {row.ns_per_disc_step};
  for (int r = 1; r < row.repeats; ++r) {
    iw::DemSystem copy = from_settled();
    windows.push_back(1e9 * time_steps(copy, row.steps) / disc_steps);
  }
  row.ns_min = *std::min_element(windows.begin(), windows.end());
  row.ns_median = median_of(windows);
  if (opt.lammps) {
    const iw::DemSystem start = from_settled();
    const double top = pile_stats(start.discs(), width).mean_top;
    std::vector<double> lmp;
    for (int r = 0; r < row.repeats; ++r) {
      const LammpsResult lr =
          run_lammps(start.discs(), width, top, row.steps, opt.gamma_n, opt.gamma_t, "");
      if (!lr.ran) {
        std::fprintf(stderr, "  n = %d: LAMMPS failed (%s)\n", n, lr.error.c_str());
        break;
      }
      lmp.push_back(1e9 * lr.loop_s / (static_cast<double>(lr.atoms) * lr.steps));
      row.lmp_coordination = lr.coordination;
    }
    row.lmp_runs = static_cast<int>(lmp.size());
    if (!lmp.empty()) {
      row.lmp_ns_min = *std::min_element(lmp.begin(), lmp.end());
      row.lmp_ns_median = median_of(lmp);
    }
  }
  row.ok = 1;
  return row;
}

/// A forked child that computes one trivially copyable value and sends it back through a pipe.
struct Child {
  pid_t pid = -1;
  int fd = -1;   // the pipe's read end
};

/// Forks a child that runs f() (in its own copy of the address space) and writes the value it
/// returns to a pipe; pid < 0 when the pipe or the fork failed.
template <class F>
Child start_child(F&& f) {
  using T = decltype(f());
  static_assert(std::is_trivially_copyable_v<T>, "the value goes through a pipe as bytes");
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return {};
  }
  if (pid == 0) {
    close(fd[0]);
    const T value = f();
    const ssize_t w = write(fd[1], &value, sizeof value);
    close(fd[1]);
    _exit(w == static_cast<ssize_t>(sizeof value) ? 0 : 1);
  }
  close(fd[1]);
  return {pid, fd[0]};
}

/// Reads a started child's value into out and reaps the child; false when no whole value came
/// (out is then left as it was) or the child was never started.
template <class T>
bool finish_child(const Child& child, T& out) {
  if (child.pid < 0) return false;
  T value{};
  const bool whole = read(child.fd, &value, sizeof value) == static_cast<ssize_t>(sizeof value);
  close(child.fd);
  int status = 0;
  waitpid(child.pid, &status, 0);
  if (whole) out = value;
  return whole;
}

/// Runs scaling_row in a child process (its own address space, so VmRSS is its own).
Row scaling_row_forked(int n, const ScaleOptions& opt, iw::PackingOrder order) {
  Row row;
  row.n = n;
  row.order = order;
  const Child child = start_child([&] {
    Row r;
    try {
      r = scaling_row(n, opt, order);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  n = %d failed: %s\n", n, e.what());
    }
    return r;
  });
  if (!finish_child(child, row)) row.ok = 0;
  return row;
}

/// The machine's own ceiling for two threads: `copies` forked copies of the system (each its own
/// process, one thread) run `steps` steps at the same time; returns the slowest copy's seconds
/// (< 0 when a child failed). Two copies in the time of one would be a ceiling of 2.
double copies_step_seconds(iw::DemSystem& sys, int steps, int copies) {
  std::vector<Child> kids;
  bool started = true;
  for (int c = 0; c < copies && started; ++c) {
    kids.push_back(start_child([&] {
      iw::set_thread_count(1);
      return time_steps(sys, steps);   // the child's own copy of the pages
    }));
    started = kids.back().pid >= 0;
  }
  // Every started child is reaped, also when a later one could not start.
  double slowest = started ? 0.0 : -1.0;
  for (const Child& kid : kids) {
    double s = -1.0;
    if (!finish_child(kid, s)) s = -1.0;
    slowest = s < 0.0 || slowest < 0.0 ? -1.0 : std::max(slowest, s);
  }
  return slowest;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(static_cast<int>(std::stod(item)));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int pile_n = 20000, settle = 30000, steps = 2000;
  ScaleOptions scale;
  std::vector<int> sizes = {1000, 10000, 100000};
  bool large = false, lammps = true, scaling = true, threads = true, sleep = true;
  int sleep_warm = 6000, sleep_rounds = 2;
  int thread_repeats = 3;
  iw::PackingOrder pile_order = iw::PackingOrder::automatic;
  std::vector<iw::PackingOrder> scale_orders = {iw::PackingOrder::spatial};
  std::string keep_dir;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "bench_dem_pile: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--pile") pile_n = static_cast<int>(std::stod(value()));
    else if (arg == "--settle") settle = std::stoi(value());
    else if (arg == "--steps") steps = std::stoi(value());
    else if (arg == "--scale-settle") scale.settle = std::stoi(value());
    else if (arg == "--scale-steps") scale.steps = std::stoi(value());
    else if (arg == "--scale-repeats") scale.repeats = std::max(1, std::stoi(value()));
    else if (arg == "--scale-lammps") scale.lammps = true;
    else if (arg == "--sizes") sizes = parse_sizes(value());
    else if (arg == "--large") large = true;
    else if (arg == "--order") pile_order = parse_order(value());
    else if (arg == "--scale-orders") {
      scale_orders.clear();
      for (const std::string& o : split(value())) scale_orders.push_back(parse_order(o));
    } else if (arg == "--thread-repeats") thread_repeats = std::max(1, std::stoi(value()));
    else if (arg == "--no-lammps") lammps = false;
    else if (arg == "--no-scaling") scaling = false;
    else if (arg == "--keep-lammps") keep_dir = value();
    else if (arg == "--no-threads") threads = false;
    else if (arg == "--no-sleep") sleep = false;
    else if (arg == "--sleep-warm") sleep_warm = std::stoi(value());
    else if (arg == "--sleep-rounds") sleep_rounds = std::stoi(value());
    else {
      std::fprintf(stderr,
                   "usage: bench_dem_pile [--pile N] [--settle S] [--steps T] [--sizes a,b,c] "
                   "[--large] [--scale-settle S] [--scale-steps T] [--scale-repeats R] [--scale-lammps] "
                   "[--order placement|spatial|auto] "
                   "[--scale-orders o1,o2] [--thread-repeats R] [--no-lammps] [--no-scaling] "
                   "[--keep-lammps DIR] [--no-threads] [--no-sleep] [--sleep-warm W] "
                   "[--sleep-rounds R]\n");
      return arg == "--help" || arg == "-h" ? 0 : 2;
    }
  }
  if (large && std::find(sizes.begin(), sizes.end(), 1000000) == sizes.end()) sizes.push_back(1000000);
  const bool have_lmp = std::system("command -v lmp >/dev/null 2>&1") == 0;
  if (scale.lammps && !have_lmp) {
    std::printf("scaling: LAMMPS asked for (--scale-lammps) but lmp is not installed (skipped)\n");
    scale.lammps = false;
  }
  std::tie(scale.gamma_n, scale.gamma_t) = lammps_gammas();

  // ---- 1. the pile (one thread, as LAMMPS runs; threads in section 1b)
  iw::set_thread_count(1);
  const double width = 30.0;
  auto t0 = std::chrono::steady_clock::now();
  const iw::PackingResult packed = pack_box(pile_n, box_for(pile_n, width), 1u, pile_order);
  const double pack_s = seconds_since(t0);
  iw::DemSystem sys = make_system(packed, width);
  const double dt_crit = iw::DemSystem::critical_time_step(
      sys.discs(), {iw::ContactProperties{kEn, kEt, kMu, 0.0}}, {iw::ContactProperties{kEn, kEt, kMu, 0.0}},
      true, kKn, kKt);
  std::fprintf(stderr, "  pile: %d discs packed in %.1f s, settling %d steps\n", pile_n, pack_s, settle);
  t0 = std::chrono::steady_clock::now();
  time_steps(sys, settle);
  const double settle_s = seconds_since(t0);
  const PileStats st = pile_stats(sys.discs(), width);
  const double max_v = sys.max_speed();
  const double run_s = time_steps(sys, steps);
  const double n_d = static_cast<double>(sys.discs().size());
  const double iw_rate = n_d * steps / run_s;
  std::printf("DEM pile (disc order %s): %zu discs, r U[%.2f, %.2f] m, rho %.0f kg/m3, k_n %.0e N/m, k_t 2/7 k_n, "
              "mu %.1f, e_n %.1f, e_t %.1f, dt %.0e s (critical %.2e s), walls %.0f m apart\n",
              order_name(pile_order), sys.discs().size(), kRMin, kRMax, kRho, kKn, kMu, kEn, kEt, kDt, dt_crit, width);
  std::printf("  packed (pack_discs) in %.1f s; settled %d steps (%.3f s physical) in %.1f s; max speed "
              "after settling %.3f m/s\n",
              pack_s, settle, settle * kDt, settle_s, max_v);
  std::printf("  pile top %.2f m; solid fraction %.3f (disc area / area under the top), %.3f (interior "
              "window)\n",
              st.mean_top, st.top_fraction, st.window_fraction);
  std::printf("  contacts per disc %.3f (%ld disc-disc + %ld wall; coordination number %.3f, disc-disc "
              "only %.3f; engine holds %zu)\n",
              st.contacts_per_disc, st.pair_contacts, st.wall_contacts, st.coordination,
              2.0 * static_cast<double>(st.pair_contacts) / static_cast<double>(sys.discs().size()),
              sys.n_contacts());
  std::printf("  impactwall: %d steps in %.3f s: %.3e disc-steps/s, %.1f ns per disc-step\n", steps,
              run_s, iw_rate, 1e9 / iw_rate);

  // ---- 1b. threads: the same pile, continued, on 1 and 2 threads in turn, --thread-repeats
  // times (the VM's speed drifts, so each speed-up is the ratio of two neighbouring runs; the
  // results are the same bits on any thread count: tests/dem/test_threads.cpp).
  if (!threads) {
    std::printf("threads: not asked for (--no-threads)\n");
  } else if (iw::parallel_available()) {
    std::printf("threads (the pile continued, %d steps each, 1 and 2 threads in turn):\n", steps);
    std::vector<double> ups;
    for (int rep = 0; rep < thread_repeats; ++rep) {
      double one = 0.0;
      for (int t : {1, 2}) {
        iw::set_thread_count(t);
        const long rebuilds0 = sys.neighbour_rebuilds();
        const double s = time_steps(sys, steps);
        if (t == 1) one = s;
        else ups.push_back(one / s);
        std::printf("  %d thread%s: %.3f s, %.1f ns per disc-step, %ld list rebuilds%s", t,
                    t == 1 ? " " : "s", s, 1e9 * s / (n_d * steps), sys.neighbour_rebuilds() - rebuilds0,
                    t == 1 ? ";" : "");
        if (t == 2) std::printf(", speed-up %.2f\n", one / s);
      }
    }
    std::sort(ups.begin(), ups.end());
    std::printf("  speed-up on 2 threads: min %.2f, median %.2f, max %.2f over %zu pairs\n", ups.front(),
                ups[ups.size() / 2], ups.back(), ups.size());
    // What the machine gives two jobs: one copy of the pile alone, then two at once (separate
    // processes, one thread each), in turn. Two copies in the time of one make a ceiling of 2;
    // less is the cores' shared cache and memory (and the VM's neighbours), not the code.
    std::vector<double> ceilings;
    for (int rep = 0; rep < thread_repeats; ++rep) {
      const double alone = copies_step_seconds(sys, steps, 1);
      const double both = copies_step_seconds(sys, steps, 2);
      if (alone > 0.0 && both > 0.0) ceilings.push_back(2.0 * alone / both);
      std::printf("  copies of the one-thread run: alone %.3f s, two at once %.3f s (slower), ceiling %.2f\n",
                  alone, both, alone > 0.0 && both > 0.0 ? 2.0 * alone / both : 0.0);
    }
    if (!ceilings.empty()) {
      std::sort(ceilings.begin(), ceilings.end());
      std::printf("  ceiling for 2 threads (two one-thread copies at once): median %.2f over %zu rounds; "
                  "2-thread speed-up / ceiling %.2f\n",
                  ceilings[ceilings.size() / 2], ceilings.size(), ups[ups.size() / 2] / ceilings[ceilings.size() / 2]);
    }
    iw::set_thread_count(1);
  } else {
    std::printf("threads: built without OpenMP (skipped)\n");
  }

  // ---- 1c. sleep: two copies of the settled pile, with and without the rule, timed A B A B.
  if (sleep) {
    // Two copies of the settled state: saved, and restored into systems built from the packing.
    iw::CheckpointWriter saved;
    sys.save_state(saved);
    iw::DemSystem awake = make_system(packed, width), sleeping = make_system(packed, width);
    {
      iw::CheckpointReader a(saved.bytes(), "pile"), b(saved.bytes(), "pile");
      awake.restore_state(a);
      sleeping.restore_state(b);
    }
    iw::SleepParameters rule;
    rule.enabled = true;
    sleeping.set_sleep(rule);
    std::fprintf(stderr, "  sleep: %d warm-up steps each\n", sleep_warm);
    time_steps(awake, sleep_warm);
    time_steps(sleeping, sleep_warm);
    std::printf("sleep (the pile continued, rule v_s %.3g m/s, T_s %.3g s, v_w %.3g m/s; %d warm-up "
                "steps, then %d steps each, interleaved, 1 thread):\n",
                rule.speed, rule.time, rule.wake_speed, sleep_warm, steps);
    const double n_s = static_cast<double>(sleeping.discs().size());
    for (int r = 0; r < sleep_rounds; ++r) {
      const double asleep_before = static_cast<double>(sleeping.sleeping_count()) / n_s;
      const double a = time_steps(awake, steps);
      const double b = time_steps(sleeping, steps);
      const double asleep_after = static_cast<double>(sleeping.sleeping_count()) / n_s;
      std::printf("  round %d: without %.1f ns per disc-step, with %.1f ns per disc-step, with / "
                  "without %.3f; asleep %.3f -> %.3f\n",
                  r + 1, 1e9 * a / (n_d * steps), 1e9 * b / (n_s * steps), b / a, asleep_before,
                  asleep_after);
    }
    const PileStats sa = pile_stats(awake.discs(), width), sb = pile_stats(sleeping.discs(), width);
    std::printf("  pile top without %.4f m, with %.4f m; ledger error without %.2e, with %.2e "
                "(slept %.3e J); max speed without %.4f m/s, with %.4f m/s\n",
                sa.mean_top, sb.mean_top, awake.relative_balance_error(),
                sleeping.relative_balance_error(), sleeping.energy().slept, awake.max_speed(),
                sleeping.max_speed());
  }

  // ---- 2. LAMMPS
  if (lammps) {
    if (!have_lmp) {
      std::printf("LAMMPS: not installed (skipped)\n");
    } else {
      const double m_eff = 0.5 * kRho * mean_disc_area();
      const auto [gamma_n, gamma_t] = lammps_gammas();
      std::fprintf(stderr, "  LAMMPS: running %d + 200 steps\n", steps);
      const LammpsResult lr = run_lammps(sys.discs(), width, st.mean_top, steps, gamma_n, gamma_t, keep_dir);
      if (!lr.ran) {
        std::printf("LAMMPS: failed (%s)\n", lr.error.c_str());
      } else {
        const double lmp_rate = static_cast<double>(lr.atoms) * lr.steps / lr.loop_s;
        std::printf("LAMMPS (lmp, 1 thread, gran/hooke/history, kn %.0e kt %.3e gamma_n %.2f gamma_t %.2f "
                    "1/s, mu %.1f, dampflag 1; gamma from m_eff of two mean discs %.2f kg):\n",
                    kKn, kKt, gamma_n, gamma_t, kMu, m_eff);
        std::printf("  %d atoms, %d steps: loop time %.3f s (process %.1f s with setup and 200 warm-up "
                    "steps): %.3e disc-steps/s, %.1f ns per disc-step\n",
                    lr.atoms, lr.steps, lr.loop_s, lr.process_s, lmp_rate, 1e9 / lmp_rate);
        std::printf("  LAMMPS coordination number (disc-disc only) at the end %.3f\n", lr.coordination);
        std::printf("  impactwall / LAMMPS throughput: %.3f\n", iw_rate / lmp_rate);
      }
    }
  }

  // ---- 3. scaling
  if (scaling && !sizes.empty()) {
    // Size by size, the orders in turn within a size (so an A/B comparison is interleaved).
    std::vector<Row> rows;
    for (int n : sizes)
      for (iw::PackingOrder o : scale_orders) {
        std::fprintf(stderr, "  scaling: n = %d, %s order\n", n, order_name(o));
        rows.push_back(scaling_row_forked(n, scale, o));
        const Row& r = rows.back();   // as it comes (a long run may be stopped before the table)
        std::fprintf(stderr, "    n = %d: %d steps, %ld rebuilds, %.3f s, %.1f ns/disc-step (CPU %.1f; "
                     "min %.1f over %d), %.0f B/disc; LAMMPS %.1f ns (%d runs)\n",
                     r.n, r.steps, r.rebuilds, r.step_s, r.ns_per_disc_step, r.cpu_ns_per_disc_step,
                     r.ns_min, r.repeats, r.rss_per_disc, r.lmp_ns_min, r.lmp_runs);
      }
    std::printf("scaling (strips 5 m high, %d settling steps, each size in its own process, on 1 "
                "thread, %d timed window(s) per size from the same settled state%s):\n",
                scale.settle, std::max(1, scale.repeats),
                scale.lammps ? ", LAMMPS on the same strip as often" : "");
    std::printf("%9s %10s %8s %7s %9s %9s %12s %8s %8s %10s %12s %6s %8s %10s %9s", "discs", "order",
                "pack_s", "steps", "rebuilds", "step_s", "ns/disc-step", "min_ns", "cpu_ns",
                "contacts", "RSS_B/disc", "huge", "faults", "time_x", "mem_x");
    if (scale.lammps) std::printf(" %8s %8s %7s %7s", "lmp_ns", "lmp_x", "lmp_z", "iw/lmp");
    std::printf("\n");
    for (const auto& r : rows) {
      if (!r.ok) {
        std::printf("%9d %10s  failed\n", r.n, order_name(r.order));
        continue;
      }
      // Ratios to the smallest size of the same order.
      const Row* ref = nullptr;
      for (const auto& q : rows)
        if (q.ok && q.order == r.order && !ref) ref = &q;
      std::printf("%9d %10s %8.1f %7d %9ld %9.3f %12.1f %8.1f %8.1f %10.3f %12.0f %6.2f %8ld %10.2f %9.2f",
                  r.n, order_name(r.order), r.pack_s, r.steps, r.rebuilds, r.step_s,
                  r.ns_median, r.ns_min, r.cpu_ns_per_disc_step, r.contacts_per_disc,
                  r.rss_per_disc, r.huge_fraction, r.minor_faults, r.ns_min / ref->ns_min,
                  r.rss_per_disc / ref->rss_per_disc);
      if (scale.lammps) {
        if (r.lmp_runs > 0 && ref->lmp_runs > 0)
          std::printf(" %8.1f %8.2f %7.3f %7.2f", r.lmp_ns_min, r.lmp_ns_min / ref->lmp_ns_min,
                      r.lmp_coordination, r.ns_min / r.lmp_ns_min);
        else
          std::printf(" %8s", r.lmp_runs > 0 ? "no ref" : "failed");
      }
      std::printf("\n");
    }
    std::printf("(rebuilds: Verlet list rebuilds during the first timed window; ns/disc-step: median "
                "over the windows, min_ns: their minimum (other jobs and the VM's drift only add "
                "time); cpu_ns: CPU time per disc-step of the first window; contacts: engine's "
                "contacts per disc after it; RSS_B/disc: VmRSS growth from building the DemSystem to "
                "the end of the first window, per disc, less the saved settled state; huge: share of "
                "the RSS in transparent huge pages then; faults: minor page faults in the first "
                "window; time_x, mem_x: min_ns and memory per disc, relative to the smallest size of "
                "the same order%s)\n",
                scale.lammps ? "; lmp_ns: LAMMPS loop time per atom-step on the same settled strip "
                               "(1 thread, the same steps after 200 warm-up steps), minimum over "
                               "its runs; lmp_x: relative to the smallest size; lmp_z: its "
                               "disc-disc coordination number at the end; iw/lmp: min_ns / lmp_ns"
                             : "");
  }
  return 0;
}
