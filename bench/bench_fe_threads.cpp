// FE assembly (stiffness and mass into sparse matrices) and stress recovery (element stresses,
// nodal averaging, nodal von Mises) of a fine wall mesh on 1 and on 2 threads: structured T3
// meshes of 20k, 80k and 180k elements and a T6 mesh of 45k, each timed 1, 2, 1, 2 threads
// back to back (the best of each pair of runs), printed side by side with the speed-up and
// whether the two results have the same bits. Usage: bench_fe_threads. Wall clock.
#include "core/fem/fe_model.h"
#include "core/fem/stress.h"
#include "core/parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

namespace {

// nx by ny cells on a 1 m x 2 m wall, each cell two triangles (T3, or T6 with mid-edge nodes).
iw::FeMesh grid(int nx, int ny, int order) {
  iw::FeMesh m;
  m.order = order;
  const int sx = order == 1 ? nx + 1 : 2 * nx + 1, sy = order == 1 ? ny + 1 : 2 * ny + 1;
  m.nodes.resize(static_cast<Eigen::Index>(sx) * sy, 2);
  for (int j = 0; j < sy; ++j)
    for (int i = 0; i < sx; ++i)
      m.nodes.row(j * sx + i) << 1.0 * i / (sx - 1), 2.0 * j / (sy - 1);
  m.elements.resize(2 * nx * ny, order == 1 ? 3 : 6);
  const int step = order == 1 ? 1 : 2;
  int e = 0;
  auto id = [&](int i, int j) { return j * sx + i; };
  for (int cy = 0; cy < ny; ++cy)
    for (int cx = 0; cx < nx; ++cx) {
      const int i = cx * step, j = cy * step, h = step;
      if (order == 1) {
        m.elements.row(e++) << id(i, j), id(i + h, j), id(i + h, j + h);
        m.elements.row(e++) << id(i, j), id(i + h, j + h), id(i, j + h);
      } else {
        m.elements.row(e++) << id(i, j), id(i + 2, j), id(i + 2, j + 2), id(i + 1, j),
            id(i + 2, j + 1), id(i + 1, j + 1);
        m.elements.row(e++) << id(i, j), id(i + 2, j + 2), id(i, j + 2), id(i + 1, j + 1),
            id(i + 1, j + 2), id(i, j + 1);
      }
    }
  return m;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Timing {
  double assembly = 1e300, stress = 1e300;
  std::unique_ptr<iw::FeModel> model;
  iw::StressField field;
};

void time_once(const iw::FeMesh& mesh, const Eigen::VectorXd& u, int threads, Timing& t) {
  iw::set_thread_count(threads);
  auto t0 = std::chrono::steady_clock::now();
  auto model = std::make_unique<iw::FeModel>(
      mesh, iw::Elastic2D{30e9, 0.2, 2400.0, 1.0, iw::PlaneModel::strain},
      iw::MassModel::consistent);
  t.assembly = std::min(t.assembly, seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  iw::StressField f = iw::recover_stress(*model, u);
  t.stress = std::min(t.stress, seconds_since(t0));
  t.model = std::move(model);
  t.field = std::move(f);
}

bool same(const iw::StressField& a, const iw::StressField& b, const iw::FeModel& ma,
          const iw::FeModel& mb) {
  auto eq = [](const double* x, const double* y, Eigen::Index n) {
    return std::memcmp(x, y, sizeof(double) * static_cast<std::size_t>(n)) == 0;
  };
  return eq(a.nodal.data(), b.nodal.data(), a.nodal.size()) &&
         eq(a.element.data(), b.element.data(), a.element.size()) &&
         ma.stiffness().nonZeros() == mb.stiffness().nonZeros() &&
         eq(ma.stiffness().valuePtr(), mb.stiffness().valuePtr(), ma.stiffness().nonZeros()) &&
         eq(ma.mass().valuePtr(), mb.mass().valuePtr(), ma.mass().nonZeros());
}

}  // namespace

int main() {
  const int before = iw::thread_count();
  std::printf("FE assembly and stress recovery, 1 vs 2 threads (best of 2, interleaved 1 2 1 2)%s\n",
              iw::parallel_available() ? "" : " [built without OpenMP: both runs on 1 thread]");
  std::printf("%-4s %9s %9s | %10s %10s %6s | %10s %10s %6s | %s\n", "elem", "elements", "nodes",
              "asm 1t s", "asm 2t s", "x", "str 1t s", "str 2t s", "x", "same bits");
  struct Case {
    int nx, ny, order;
  };
  for (const Case c : {Case{100, 100, 1}, Case{200, 200, 1}, Case{300, 300, 1}, Case{150, 150, 2}}) {
    const iw::FeMesh mesh = grid(c.nx, c.ny, c.order);
    Eigen::VectorXd u(2 * mesh.n_nodes());
    for (int i = 0; i < mesh.n_nodes(); ++i) {
      const double x = mesh.nodes(i, 0), y = mesh.nodes(i, 1);
      u(2 * i) = 1e-4 * (x * y + 0.3 * std::sin(7.0 * x) * std::cos(5.0 * y));
      u(2 * i + 1) = -1e-4 * (0.5 * x * x + 0.2 * std::cos(3.0 * x + 4.0 * y));
    }
    Timing one, two;
    for (int rep = 0; rep < 2; ++rep) {
      time_once(mesh, u, 1, one);
      time_once(mesh, u, 2, two);
    }
    std::printf("%-4s %9d %9d | %10.4f %10.4f %6.2f | %10.4f %10.4f %6.2f | %s\n",
                c.order == 1 ? "T3" : "T6", mesh.n_elements(), mesh.n_nodes(), one.assembly,
                two.assembly, one.assembly / two.assembly, one.stress, two.stress,
                one.stress / two.stress,
                same(one.field, two.field, *one.model, *two.model) ? "yes" : "NO");
  }
  iw::set_thread_count(before);
  return 0;
}
