// One SS22 step, the reference implementation (Eigen's SimplicialLDLT and sparse products) and
// the blocked one (2 x 2 node blocks, minimum-degree order of the nodes), side by side on the
// impact wall sample's mesh and on the same trapezoid meshed finer (about 1,000, 5,000 and
// 20,000 free DOFs); then FeAnalysis::step_transient on the sample's wall with a rock-like
// extra load (as the coupled run calls it, with the two expansions of u and v it takes after
// each step). Each pair is timed A B A B (the two paths in turn, `--rounds` times) from the
// same state; it prints ns per step (thread CPU time, and wall time), the ratio within each
// round and the relative difference of the two paths' displacements after the timed steps.
// Usage: bench_ss22 [--rounds R] [--sizes e1,e2,...] (element_count of the finer meshes).
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"
#include "core/sim/fe_analysis.h"
#include "core/time/ss22.h"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

namespace {

struct Clock {
  double cpu, wall;
  static Clock now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return {static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec),
            std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
                .count()};
  }
};

struct Timing {
  double cpu_ns = 0.0, wall_ns = 0.0;
};

Timing per_step(const Clock& a, const Clock& b, long steps) {
  return {1e9 * (b.cpu - a.cpu) / static_cast<double>(steps),
          1e9 * (b.wall - a.wall) / static_cast<double>(steps)};
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(a.norm(), 1e-300);
}

iw::Scene wall_scene(const std::string& path, int element_count) {
  std::vector<std::string> overrides;
  if (element_count > 0)
    overrides.push_back("bodies[0].geometry.element_count=" + std::to_string(element_count));
  return iw::load_scene_file(path, overrides);
}

// SS22 alone: the wall's free-DOF matrices, the sample's dt and thetas, gravity as the load,
// starting from the static solution with a velocity field so that every DOF moves.
void bench_step(const std::string& scene_path, int element_count, int rounds) {
  const iw::Scene scene = wall_scene(scene_path, element_count);
  const iw::FeMesh mesh = iw::mesh_scene_body(scene);
  const iw::FeAnalysis analysis(scene, mesh);
  const iw::FeModel& model = analysis.model();
  const iw::SparseMatrix k = model.restrict_to_free(model.stiffness());
  const iw::SparseMatrix m = model.restrict_to_free(model.mass());
  const double dt = scene.transient.dt, th1 = scene.transient.theta1, th2 = scene.transient.theta2;
  const int n = model.n_free();
  Eigen::VectorXd f = model.restrict_to_free(analysis.load_at(0.0));
  const Eigen::VectorXd u0 = model.restrict_to_free(model.solve_static(analysis.load_at(0.0)));
  Eigen::VectorXd v0(n);
  for (int i = 0; i < n; ++i) v0(i) = 1e-3 * std::sin(0.37 * i);
  {
    const iw::SparseMatrix s = m + (0.5 * th2 * dt * dt) * k;
    Eigen::SimplicialLDLT<iw::SparseMatrix> ldlt(s);
    std::printf("%8d %7d %6ld %8ld", mesh.n_elements(), n, static_cast<long>(k.nonZeros()),
                static_cast<long>(ldlt.matrixL().nestedExpression().nonZeros()));
  }
  iw::Ss22 ref(m, nullptr, k, dt, th1, th2, iw::Ss22::Path::reference);
  iw::Ss22 blk(m, nullptr, k, dt, th1, th2, iw::Ss22::Path::blocked);
  const long steps = std::clamp<long>(5'000'000L / n, 50, 20'000);
  std::printf(" %6ld\n", steps);
  for (int r = 0; r < rounds; ++r) {
    Eigen::VectorXd ua = u0, va = v0, ub = u0, vb = v0;
    const Clock a0 = Clock::now();
    for (long i = 0; i < steps; ++i) ref.step(ua, va, f);
    const Clock a1 = Clock::now();
    for (long i = 0; i < steps; ++i) blk.step(ub, vb, f);
    const Clock a2 = Clock::now();
    const Timing ta = per_step(a0, a1, steps), tb = per_step(a1, a2, steps);
    std::printf("%30s round %d: cpu %9.0f %9.0f  x%5.2f | wall %9.0f %9.0f  x%5.2f | du %.1e dv %.1e\n",
                "", r + 1, ta.cpu_ns, tb.cpu_ns, ta.cpu_ns / tb.cpu_ns, ta.wall_ns, tb.wall_ns,
                ta.wall_ns / tb.wall_ns, relative_difference(ua, ub), relative_difference(va, vb));
  }
}

// FeAnalysis::step_transient on the sample, an extra load on the impact face's nodes (so that
// the body is never at rest), the energy ledger every 16 steps as in the coupled run.
void bench_fe_step(const std::string& scene_path, int rounds) {
  const iw::Scene scene = wall_scene(scene_path, 0);
  const iw::FeMesh mesh = iw::mesh_scene_body(scene);
  const long steps = 20'000;
  Eigen::VectorXd extra = Eigen::VectorXd::Zero(2 * mesh.n_nodes());
  std::printf("FeAnalysis::step_transient + displacement(u) + velocity(v), the sample's wall, "
              "%ld steps each, ns per step (reference, blocked):\n", steps);
  for (int r = 0; r < rounds; ++r) {
    Timing t[2];
    Eigen::VectorXd u_end[2];
    for (int p = 0; p < 2; ++p) {
      iw::FeAnalysis fe(scene, mesh);
      fe.set_ss22_path(p == 0 ? iw::Ss22::Path::reference : iw::Ss22::Path::blocked);
      fe.set_energy_every(16);
      iw::FeRunResult result;
      fe.begin_transient(result, nullptr);
      Eigen::VectorXd u, v;
      const Clock c0 = Clock::now();
      for (long i = 0; i < steps; ++i) {
        // A rock-sized push on the nodes of the battered face (x = 7 + 0.2 (1 - y)), varying.
        for (int node = 0; node < mesh.n_nodes(); ++node) {
          const double x = mesh.nodes(node, 0), y = mesh.nodes(node, 1);
          extra(2 * node) =
              std::abs(x - (7.0 + 0.2 * (1.0 - y))) < 1e-9 ? 2e4 * (1.0 + std::sin(1e-3 * i)) : 0.0;
        }
        fe.step_transient(&extra, result, nullptr);
        fe.displacement(u);
        fe.velocity(v);
      }
      t[p] = per_step(c0, Clock::now(), steps);
      u_end[p] = u;
    }
    std::printf("  round %d: cpu %9.0f %9.0f  x%5.2f | wall %9.0f %9.0f  x%5.2f | du %.1e\n",
                r + 1, t[0].cpu_ns, t[1].cpu_ns, t[0].cpu_ns / t[1].cpu_ns, t[0].wall_ns,
                t[1].wall_ns, t[0].wall_ns / t[1].wall_ns, relative_difference(u_end[0], u_end[1]));
  }
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 2;
  std::vector<int> sizes{1000, 5000, 20000};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) {
      sizes.clear();
      for (const char* p = argv[++i]; *p;) {
        char* end = nullptr;
        sizes.push_back(static_cast<int>(std::strtol(p, &end, 10)));
        p = *end == ',' ? end + 1 : end;
      }
    } else {
      std::fprintf(stderr, "usage: bench_ss22 [--rounds R] [--sizes e1,e2,...]\n");
      return 2;
    }
  }
  const std::string scene_path = IW_SOURCE_SAMPLES "/impact_wall.toml";
  std::printf("SS22 step on the impact wall's trapezoid (T3, base fixed, the sample's dt and "
              "thetas), reference vs blocked, ns per step; du, dv: |ref - blocked| / |ref| after "
              "the timed steps\n");
  std::printf("%8s %7s %6s %8s %6s\n", "elements", "dofs", "nnz_K", "nnz_L", "steps");
  bench_step(scene_path, 0, rounds);
  for (int e : sizes) bench_step(scene_path, e, rounds);
  bench_fe_step(scene_path, rounds);
  return 0;
}
