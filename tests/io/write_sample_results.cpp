// Writes small but complete results files for the reader regression test
// (check_results.py opens them with h5py and meshio). Usage: write_sample_results OUT_DIR
// Writes OUT_DIR/sample_t3.h5 (+ .xdmf): T3 mesh, 4 snapshots, probes crest and toe, section
// base, energy, 3 modes; OUT_DIR/sample_t6.h5: T6 mesh, 2 snapshots, no modes;
// OUT_DIR/sample_mesh_only.h5: T3 mesh and nothing else; OUT_DIR/sample_discs.h5 (+
// _discs.xdmf): no FE mesh, 6 discs, 4 disc snapshots as discs leave, DEM energy;
// OUT_DIR/sample_coupled.h5: T3 mesh with 3 snapshots and 5 discs with 3 disc snapshots.
#include "core/io/results_writer.h"
#include "tests/fem/test_meshes.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

// A width x height block of nx x ny squares from the test-mesh factory, with the sets the
// samples use: node sets base and crest (bottom and top rows), edge set base.
iw::FeMesh block_mesh(int nx, int ny, double width, double height, int order) {
  iw::FeMesh mesh = iw::test::structured_rectangle(width, height, nx, ny, order);
  const Eigen::MatrixXi base = mesh.edge_sets.at("bottom");
  const std::vector<int> base_nodes = mesh.node_sets.at("bottom");
  const std::vector<int> crest_nodes = mesh.node_sets.at("top");
  mesh.node_sets = {{"base", base_nodes}, {"crest", crest_nodes}};
  mesh.edge_sets = {{"base", base}};
  return mesh;
}

iw::ResultsMeta sample_meta() {
  iw::ResultsMeta meta;
  meta.program_version = IW_VERSION;
  meta.scene_text = "# sample scene\n[wall]\nheight = 1.0 # m\n";
  meta.scene_sha256 = std::string(64, '0');
  meta.scene_path = "samples/sample.toml";
  meta.plane = "strain";
  meta.thickness = 1.0;
  return meta;
}

// A smooth made-up field so that a ParaView user sees something sensible.
void write_snapshots(iw::ResultsWriter& writer, const iw::FeMesh& mesh, int count) {
  const int n = mesh.n_nodes();
  const int m = mesh.n_elements();
  for (int k = 0; k < count; ++k) {
    const double t = 0.01 * k;
    Eigen::MatrixX2d u(n, 2), v(n, 2);
    Eigen::MatrixX3d sn(n, 3), se(m, 3);
    Eigen::VectorXd vm(n);
    for (int i = 0; i < n; ++i) {
      const double y = mesh.nodes(i, 1);
      u(i, 0) = 1e-3 * k * y * y;
      u(i, 1) = -1e-4 * k * y;
      v(i, 0) = 0.1 * y * y;
      v(i, 1) = -0.01 * y;
      sn(i, 0) = 1e5 * k * (1.0 - y);
      sn(i, 1) = -2e4 * k;
      sn(i, 2) = 5e3 * k * y;
      vm(i) = std::sqrt(sn(i, 0) * sn(i, 0) - sn(i, 0) * sn(i, 1) + sn(i, 1) * sn(i, 1) +
                        3.0 * sn(i, 2) * sn(i, 2));
    }
    for (int e = 0; e < m; ++e) se.row(e) << 1e5 * k, -2e4 * k, 1e3 * e;
    writer.write_snapshot(t, u, v, se, sn, vm);
  }
}

void write_series(iw::ResultsWriter& writer, bool two_probes, int samples) {
  writer.add_probe("crest", 0.5, 1.0, -1);
  if (two_probes) writer.add_probe("toe", 0.0, 0.0, 0);
  writer.add_section("base");
  for (int s = 0; s < samples; ++s) {
    const double t = 1e-4 * s;
    writer.append_probe("crest", t, 1e3 * s, -2e2 * s, 5.0 * s, 1.1e3 * s);
    if (two_probes) writer.append_probe("toe", t, -1e3 * s, 0.0, 0.0, 1e3 * s);
    writer.append_section("base", t, -1e4, 2e3 * s, 1e3 * s);
    writer.append_energy(t, 0.5 * s, 0.25 * s, 0.8 * s, 0.05 * s);
  }
}

// `count` discs on a row above the wall falling and rolling; disc i leaves the domain (is no
// longer written) after snapshot count - 1 - i, so the disc count shrinks by one per step from
// snapshot 1 on, down to one disc.
void write_discs(iw::ResultsWriter& writer, int count, int snapshots, int energy_samples) {
  std::vector<int> ids;
  std::vector<double> radius;
  std::vector<int> material;
  for (int i = 0; i < count; ++i) {
    ids.push_back(100 + i);
    radius.push_back(0.1 + 0.02 * i);
    material.push_back(i % 2);
  }
  writer.write_discs_initial(ids, radius, material, {"granite", "limestone"}, 1.0);
  for (int k = 0; k < snapshots; ++k) {
    const double t = 0.01 * k;
    std::vector<int> id;
    std::vector<double> x, y, vx, vy, theta, omega, r;
    const int present = std::max(1, count - k);
    for (int i = 0; i < present; ++i) {
      id.push_back(ids[static_cast<std::size_t>(i)]);
      r.push_back(radius[static_cast<std::size_t>(i)]);
      x.push_back(0.5 * i + 2.0 * t);
      y.push_back(2.0 - 4.905 * t * t);
      vx.push_back(2.0);
      vy.push_back(-9.81 * t);
      omega.push_back(-2.0 / r.back());
      theta.push_back(omega.back() * t);
    }
    writer.write_disc_snapshot(t, id, x, y, vx, vy, theta, omega, r);
  }
  for (int s = 0; s < energy_samples; ++s) {
    const double t = 1e-4 * s;
    writer.append_dem_energy(t, {{"kinetic", 10.0 + 0.1 * s},
                                 {"gravity_work", 0.1 * s},
                                 {"contact_dissipated", 0.0}});
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_sample_results OUT_DIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir(argv[1]);
    std::filesystem::create_directories(dir);
    {
      const iw::FeMesh mesh = block_mesh(6, 2, 3.0, 1.0, 1);
      iw::ResultsWriter writer((dir / "sample_t3.h5").string(), sample_meta(), mesh);
      std::vector<double> frequencies{12.5, 30.25, 61.0};
      std::vector<Eigen::MatrixX2d> shapes;
      for (std::size_t k = 0; k < frequencies.size(); ++k) {
        shapes.push_back(Eigen::MatrixX2d::Constant(mesh.n_nodes(), 2, 0.1 * (k + 1)));
      }
      writer.write_modes(frequencies, shapes);
      // More samples than one buffer holds, so the block-wise appends are exercised.
      write_series(writer, true, 5000);
      write_snapshots(writer, mesh, 4);
      writer.close();
    }
    {
      const iw::FeMesh mesh = block_mesh(2, 1, 2.0, 1.0, 2);
      iw::ResultsWriter writer((dir / "sample_t6.h5").string(), sample_meta(), mesh);
      write_series(writer, false, 100);
      write_snapshots(writer, mesh, 2);
      writer.close();
    }
    {
      const iw::FeMesh mesh = block_mesh(3, 1, 3.0, 1.0, 1);
      iw::ResultsWriter writer((dir / "sample_mesh_only.h5").string(), sample_meta(), mesh);
      writer.close();
    }
    {
      iw::ResultsWriter writer((dir / "sample_discs.h5").string(), sample_meta(), iw::FeMesh{});
      write_discs(writer, 6, 4, 5000);
      writer.close();
    }
    {
      const iw::FeMesh mesh = block_mesh(6, 2, 3.0, 1.0, 1);
      iw::ResultsWriter writer((dir / "sample_coupled.h5").string(), sample_meta(), mesh);
      write_series(writer, false, 50);
      write_snapshots(writer, mesh, 3);
      write_discs(writer, 5, 3, 50);
      writer.close();
    }
    std::cout << "wrote sample results to " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "write_sample_results: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
