// Unit tests of read_results: a file written by ResultsWriter (mesh with sets, snapshots,
// probes, a section, energy, discs, disc snapshots, DEM energy) is read back and compared
// exactly (values are copied, never computed); coupled_snapshots pairs and interleaves; a
// missing, foreign, damaged or incomplete file is an InputError naming the file and dataset.
#include "core/results/results_reader.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace iw {
namespace {

namespace fs = std::filesystem;

std::string output_file(const std::string& stem) {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "tests" / "io" / "unit_output";
  fs::create_directories(dir);
  const fs::path path = dir / (stem + ".h5");
  fs::remove(path);
  return path.string();
}

struct Written {
  ResultsMeta meta;
  FeMesh mesh;
  std::vector<Eigen::MatrixX2d> u, v;
  std::vector<Eigen::MatrixX3d> stress, nodal;
  std::vector<Eigen::VectorXd> vm;
  std::vector<double> times{0.0, 0.25};
  std::vector<double> disc_times{0.0, 0.125, 0.25};
};

// A 2 x 1 T3 mesh with two snapshots, probes crest (node) and mid (point), section base,
// energy rows, three discs (one leaves), DEM energy columns.
Written write_sample(const std::string& path) {
  Written w;
  w.meta.program_version = "impactwall 9.9.9";
  w.meta.scene_text = "title = \"t\"  # scène\n[x]\n";
  w.meta.scene_sha256 = std::string(64, 'a');
  w.meta.scene_path = "dir/scene.toml";
  w.meta.plane = "strain";
  w.meta.thickness = 0.75;
  w.mesh = test::structured_rectangle(2.0, 1.0, 2, 1, 1);
  ResultsWriter writer(path, w.meta, w.mesh);
  const int n = w.mesh.n_nodes(), e = w.mesh.n_elements();
  for (std::size_t k = 0; k < w.times.size(); ++k) {
    Eigen::MatrixX2d u(n, 2), v(n, 2);
    Eigen::MatrixX3d s(e, 3), sn(n, 3);
    Eigen::VectorXd vm(n);
    for (int i = 0; i < n; ++i) {
      u.row(i) << 1e-3 * (10.0 * static_cast<double>(k) + i), -2e-3 * i - 0.1;
      v.row(i) << 0.5 * i, -0.25 * static_cast<double>(k);
      sn.row(i) << 1e5 * i, 2e5 * i + 1.0 / 3.0, -3e5 * static_cast<double>(k);
      vm(i) = 7e5 * i + 0.1 * static_cast<double>(k);
    }
    for (int j = 0; j < e; ++j) s.row(j) << 1e6 * j, -1e6 * j, 0.5 * j + static_cast<double>(k);
    writer.write_snapshot(w.times[k], u, v, s, sn, vm);
    w.u.push_back(u), w.v.push_back(v), w.stress.push_back(s), w.nodal.push_back(sn),
        w.vm.push_back(vm);
  }
  writer.add_probe("crest", 1.0, 1.0, 4);
  writer.add_probe("mid", 0.5, 0.25, -1);
  writer.add_section("base");
  for (int r = 0; r < 5; ++r) {
    const double t = 0.05 * r;
    writer.append_probe("crest", t, 1.0 * r, 2.0 * r, 3.0 * r, 10.0 * (r % 3));
    writer.append_probe("mid", t, -1.0 * r, -2.0 * r, -3.0 * r, 5.0 * r);
    writer.append_section("base", t, 100.0 + r, 200.0 - r, 1.0 / (r + 1.0));
    writer.append_energy(t, 1.0 * r, 2.0 * r, 3.0 * r, 0.1 * r);
  }
  writer.write_discs_initial({7, 3, 5}, std::vector<double>{0.1, 0.2, 0.15},
                             std::vector<int>{0, 1, 0}, {"rock", "boulder"}, 0.5);
  for (std::size_t k = 0; k < w.disc_times.size(); ++k) {
    std::vector<int> ids = k < 2 ? std::vector<int>{7, 3, 5} : std::vector<int>{7, 5};
    std::vector<double> x, y, vx, vy, th, om, rad;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      x.push_back(ids[i] + 0.1 * static_cast<double>(k));
      y.push_back(-1.0 * ids[i]);
      vx.push_back(0.5);
      vy.push_back(-0.5 * static_cast<double>(k));
      th.push_back(0.01 * ids[i]);
      om.push_back(2.0);
      rad.push_back(ids[i] == 7 ? 0.1 : 0.15);
    }
    writer.write_disc_snapshot(w.disc_times[k], ids, x, y, vx, vy, th, om, rad);
    writer.append_dem_energy(w.disc_times[k], {{"kinetic", 1.5 * static_cast<double>(k)},
                                               {"potential", -2.0 * static_cast<double>(k)}});
  }
  writer.close();
  return w;
}

TEST(ResultsReader, ReadsBackWhatTheWriterWrote) {
  const std::string path = output_file("reader_roundtrip");
  const Written w = write_sample(path);
  const StoredResults r = read_results(path);

  EXPECT_EQ(r.meta.program_version, w.meta.program_version);
  EXPECT_EQ(r.meta.scene_text, w.meta.scene_text);
  EXPECT_EQ(r.meta.scene_sha256, w.meta.scene_sha256);
  EXPECT_EQ(r.meta.scene_path, w.meta.scene_path);
  EXPECT_EQ(r.meta.plane, "strain");
  EXPECT_EQ(r.meta.thickness, 0.75);
  EXPECT_EQ(r.created.size(), 20u);   // 2024-05-01T12:34:56Z

  EXPECT_EQ(r.mesh.order, 1);
  EXPECT_EQ(r.mesh.nodes, w.mesh.nodes);
  EXPECT_EQ(r.mesh.elements, w.mesh.elements);
  EXPECT_EQ(r.mesh.node_sets, w.mesh.node_sets);
  ASSERT_EQ(r.mesh.edge_sets.size(), w.mesh.edge_sets.size());
  for (const auto& [name, edges] : w.mesh.edge_sets) EXPECT_EQ(r.mesh.edge_sets.at(name), edges);

  ASSERT_EQ(r.snapshots.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(r.snapshots[k].time, w.times[k]);
    EXPECT_EQ(r.snapshots[k].displacement, w.u[k]);
    EXPECT_EQ(r.snapshots[k].velocity, w.v[k]);
    EXPECT_EQ(r.snapshots[k].stress, w.stress[k]);
    EXPECT_EQ(r.snapshots[k].stress_nodal, w.nodal[k]);
    EXPECT_EQ(r.snapshots[k].von_mises_nodal, w.vm[k]);
  }

  ASSERT_EQ(r.probes.size(), 2u);
  const ProbeHistory* crest = r.probe("crest");
  const ProbeHistory* mid = r.probe("mid");
  ASSERT_TRUE(crest && mid);
  EXPECT_EQ(crest->node, 4);
  EXPECT_EQ(crest->position, Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(mid->node, -1);
  EXPECT_EQ(mid->position, Eigen::Vector2d(0.5, 0.25));
  EXPECT_EQ(crest->t, (std::vector<double>{0.0, 0.05, 0.1, 0.15000000000000002, 0.2}));
  EXPECT_EQ(crest->sigma_xx, (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(crest->sigma_yy, (std::vector<double>{0, 2, 4, 6, 8}));
  EXPECT_EQ(crest->sigma_xy, (std::vector<double>{0, 3, 6, 9, 12}));
  EXPECT_EQ(crest->von_mises, (std::vector<double>{0, 10, 20, 0, 10}));
  EXPECT_EQ(crest->max_von_mises, 20.0);
  EXPECT_EQ(crest->time_of_max, 0.1);
  EXPECT_EQ(mid->sigma_xy, (std::vector<double>{0, -3, -6, -9, -12}));

  ASSERT_EQ(r.sections.size(), 1u);
  const SectionHistory* base = r.section("base");
  ASSERT_TRUE(base);
  EXPECT_EQ(base->normal, (std::vector<double>{100, 101, 102, 103, 104}));
  EXPECT_EQ(base->shear, (std::vector<double>{200, 199, 198, 197, 196}));
  EXPECT_EQ(base->moment, (std::vector<double>{1.0, 0.5, 1.0 / 3.0, 0.25, 0.2}));
  EXPECT_EQ(r.energy.kinetic, (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(r.energy.damping_dissipated.back(), 0.1 * 4);

  ASSERT_TRUE(r.has_discs);
  EXPECT_EQ(r.disc_ids, (std::vector<int>{7, 3, 5}));
  EXPECT_EQ(r.disc_radius, (std::vector<double>{0.1, 0.2, 0.15}));
  EXPECT_EQ(r.disc_material, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(r.disc_materials, (std::vector<std::string>{"rock", "boulder"}));
  EXPECT_EQ(r.disc_thickness, 0.5);
  ASSERT_EQ(r.disc_snapshots.size(), 3u);
  const StoredDiscSnapshot& last = r.disc_snapshots[2];
  EXPECT_EQ(last.time, 0.25);
  EXPECT_EQ(last.id, (std::vector<int>{7, 5}));
  EXPECT_EQ(last.x, (std::vector<double>{7.2, 5.2}));
  EXPECT_EQ(last.y, (std::vector<double>{-7.0, -5.0}));
  EXPECT_EQ(last.vy, (std::vector<double>{-1.0, -1.0}));
  EXPECT_EQ(last.theta, (std::vector<double>{0.07, 0.05}));
  EXPECT_EQ(last.radius, (std::vector<double>{0.1, 0.15}));
  ASSERT_EQ(r.dem_energy.size(), 3u);
  EXPECT_EQ(r.dem_energy[0].first, "t");
  EXPECT_EQ(r.dem_energy[0].second, w.disc_times);
  EXPECT_EQ(r.dem_energy[1].first, "kinetic");
  EXPECT_EQ(r.dem_energy[1].second, (std::vector<double>{0.0, 1.5, 3.0}));
  EXPECT_EQ(r.dem_energy[2].first, "potential");
}

TEST(ResultsReader, CoupledSnapshotsPairTheNearestFeSnapshot) {
  const std::string path = output_file("reader_coupled");
  const Written w = write_sample(path);
  const std::vector<CoupledSnapshot> c = coupled_snapshots(read_results(path));
  ASSERT_EQ(c.size(), 3u);   // one per disc snapshot
  // 0.125 s is as near 0 as 0.25: the first FE snapshot is kept.
  EXPECT_EQ(c[0].t, 0.0);
  EXPECT_EQ(c[1].t, 0.0);
  EXPECT_EQ(c[2].t, 0.25);
  EXPECT_EQ(c[2].x, (std::vector<double>{7.2, 5.2}));
  EXPECT_EQ(c[2].radius, (std::vector<double>{0.1, 0.15}));
  ASSERT_EQ(c[2].displacement.size(), 2 * w.mesh.n_nodes());
  for (int i = 0; i < w.mesh.n_nodes(); ++i) {
    EXPECT_EQ(c[2].displacement(2 * i), w.u[1](i, 0));
    EXPECT_EQ(c[2].displacement(2 * i + 1), w.u[1](i, 1));
  }
  EXPECT_EQ(c[2].von_mises, w.vm[1]);
}

// The message names the file and, where it gets that far, the dataset.
void expect_input_error(const std::string& path, const std::string& needle) {
  try {
    read_results(path);
    ADD_FAILURE() << path << ": no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(ResultsReader, MissingOrForeignFileIsAnInputError) {
  expect_input_error(output_file("reader_absent"), "not found");
  const std::string text = output_file("reader_text");
  std::ofstream(text) << "not HDF5\n";
  expect_input_error(text, "not an HDF5 file");
}

TEST(ResultsReader, TruncatedFileIsAnInputError) {
  const std::string path = output_file("reader_truncated");
  write_sample(path);
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_THROW(read_results(path), InputError);
}

TEST(ResultsReader, MissingDatasetIsNamed) {
  const std::string path = output_file("reader_incomplete");
  write_sample(path);
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    ASSERT_GE(H5Ldelete(file, "/probes/crest/von_mises", H5P_DEFAULT), 0);
    ASSERT_GE(H5Adelete_by_name(file, "/meta", "created", H5P_DEFAULT), 0);
    H5Fclose(file);
  }
  expect_input_error(path, "/meta@created");
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t meta = H5Gopen2(file, "/meta", H5P_DEFAULT);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(meta, "created", type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* when = "2024-05-01T12:34:56Z";
    H5Awrite(attr, type, &when);
    H5Aclose(attr), H5Sclose(space), H5Tclose(type), H5Gclose(meta), H5Fclose(file);
  }
  expect_input_error(path, "/probes/crest/von_mises: dataset is missing");
}

TEST(ResultsReader, FeOnlyFileHasNoCoupledSnapshots) {
  const std::string path = output_file("reader_fe_only");
  {
    ResultsMeta meta;
    meta.scene_text = "x";
    const FeMesh mesh = test::structured_rectangle(1.0, 1.0, 1, 1, 2);
    ResultsWriter writer(path, meta, mesh);
  }
  const StoredResults r = read_results(path);
  EXPECT_FALSE(r.has_discs);
  EXPECT_EQ(r.mesh.order, 2);
  EXPECT_TRUE(r.snapshots.empty());
  EXPECT_THROW(coupled_snapshots(r), InputError);
}

}  // namespace
}  // namespace iw
