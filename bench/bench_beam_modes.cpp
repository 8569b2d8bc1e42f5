// What accuracy costs on the paper's beam (section 5.1): T3 and T6 over a mesh sequence, with
// DOFs, the f1 and f2 errors against the mesh-converged 2D value, assembly time, modal time and
// transient time per SS22 step, printed as one table (ratios to the coarsest T6 in one run).
// Usage: bench_beam_modes [SAMPLES_DIR]. Timings: wall clock of one run on the machine it runs
// on; compare rows within one run (the ratio columns), not across machines.
#include "workflows/pipeline.h"
#include "workflows/validation.h"
#include "core/fem/fe_model.h"
#include "core/io/scene_loader.h"
#include "core/modal/modal.h"
#include "core/time/ss22.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Row {
  int order;
  double h;
  int dofs;
  double f1, f2, assembly_s, modal_s, step_s;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string samples = argc > 1 ? argv[1] : IW_SOURCE_SAMPLES;
  const iw::Scene base = iw::load_scene_file(samples + "/beam_modes.toml");
  std::vector<Row> rows;
  const std::vector<std::pair<int, std::vector<double>>> plan = {
      {1, {0.25, 0.125, 0.0625, 0.03125}}, {2, {0.5, 0.25, 0.125, 0.0625}}};
  for (const auto& [order, sizes] : plan)
    for (double h : sizes) {
      iw::Scene scene = base;
      scene.bodies.front().order = order;
      scene.bodies.front().geometry.structured = true;
      scene.bodies.front().geometry.element_size = h;
      const iw::FeMesh mesh = iw::mesh_scene_body(scene);
      const iw::MaterialSpec& m = scene.material(scene.bodies.front().material);
      const iw::Elastic2D mat{m.youngs_modulus, m.poisson_ratio, m.density,
                              scene.bodies.front().thickness, scene.bodies.front().plane};
      auto t0 = std::chrono::steady_clock::now();
      iw::FeModel model(mesh, mat, iw::MassModel::consistent);
      const double assembly = seconds_since(t0);
      // Face supports (u_y = 0 on both end faces, u_x = 0 at the left mid-height node): the
      // regular 2D problem, which has a mesh-converged limit (docs/validation.md); the sample's
      // point supports soften without limit as h shrinks.
      model.fix_nodes(model.node_set("left"), false, true);
      model.fix_nodes(model.node_set("right"), false, true);
      model.fix_nodes(model.node_set("left_mid"), true, false);
      const iw::SparseMatrix k = model.restrict_to_free(model.stiffness());
      const iw::SparseMatrix mm = model.restrict_to_free(model.mass());
      t0 = std::chrono::steady_clock::now();
      const iw::ModalResult modes = iw::lowest_modes(k, mm, 4);
      const double modal = seconds_since(t0);
      // Bending modes are the first two here (the first axial mode is near 353 Hz).
      iw::Ss22 ss22(mm, nullptr, k, 2e-5);
      Eigen::VectorXd u = Eigen::VectorXd::Zero(model.n_free()), v = u,
                      f = Eigen::VectorXd::Constant(model.n_free(), 1.0);
      const int n_steps = 200;
      t0 = std::chrono::steady_clock::now();
      for (int s = 0; s < n_steps; ++s) ss22.step(u, v, f);
      const double step = seconds_since(t0) / n_steps;
      rows.push_back({order, h, model.n_free(), modes.frequency_hz[0], modes.frequency_hz[1],
                      assembly, modal, step});
      std::fprintf(stderr, "  T%d h = %.5f m done\n", order == 1 ? 3 : 6, h);
    }
  // Converged value: Richardson on the three finest T6 meshes.
  std::vector<double> f1s, f2s;
  for (const auto& r : rows)
    if (r.order == 2) {
      f1s.push_back(r.f1);
      f2s.push_back(r.f2);
    }
  double p1 = 0, p2 = 0;
  const double c1 = iw::richardson(f1s, 4.0, &p1), c2 = iw::richardson(f2s, 4.0, &p2);
  const Row* ref = nullptr;
  for (const auto& r : rows)
    if (r.order == 2 && !ref) ref = &r;
  std::printf("beam modes (paper 5.1, face supports), converged 2D f1 = %.4f Hz (order %.2f), f2 = %.4f Hz "
              "(order %.2f); EB 64.13 / 256.51, Timoshenko 63.07 / 241.03 Hz\n",
              c1, p1, c2, p2);
  std::printf("%-3s %9s %8s %10s %9s %10s %9s %11s %10s %11s %8s %8s\n", "el", "h_m", "DOFs",
              "f1_Hz", "f1_err%", "f2_Hz", "f2_err%", "assembly_s", "modal_s", "step_ms",
              "modal_x", "step_x");
  for (const auto& r : rows)
    std::printf("%-3s %9.5f %8d %10.4f %9.4f %10.4f %9.4f %11.4f %10.4f %11.4f %8.2f %8.2f\n",
                r.order == 1 ? "T3" : "T6", r.h, r.dofs, r.f1, 100 * (r.f1 - c1) / c1, r.f2,
                100 * (r.f2 - c2) / c2, r.assembly_s, r.modal_s, 1e3 * r.step_s,
                r.modal_s / ref->modal_s, r.step_s / ref->step_s);
  std::printf("(modal_x, step_x: time relative to the coarsest T6 mesh in this run)\n");
  return 0;
}
