// Results file: HDF5 (layout in docs/results-format.md) written incrementally and flushed at
// each snapshot, plus an XDMF file beside it that ParaView and meshio open directly.
// Only this part of core includes HDF5.
#pragma once

#include "core/fem/mesh.h"

#include <Eigen/Core>

#include <cstdint>

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace iw {

struct ResultsMeta {
  std::string program_version;
  std::string scene_text;
  std::string scene_sha256;
  std::string scene_path;
  std::string scene_dir;      ///< absolute folder of the scene file (base of its relative paths)
  std::string plane;          ///< "stress" | "strain"
  double thickness = 1.0;     ///< [m]
};

/// What a writer has put in its file, for a checkpoint: the number of FE and disc snapshots and
/// the rows of every appended series, named by group ("/time", "/energy", "/probes/NAME",
/// "/sections/NAME", "/disc_time", "/dem_energy", "/interface_loads", "/wall_load").
struct ResultsPosition {
  std::uint64_t snapshots = 0;
  std::uint64_t disc_snapshots = 0;
  bool discs_written = false;
  bool dem_energy_started = false;
  std::vector<std::string> dem_energy_names;   ///< its columns after "t", in order
  std::vector<std::pair<std::string, std::uint64_t>> series;
};

/// Opens (truncates) `h5_path`, writes /meta and /mesh at once. XDMF is rewritten beside it
/// (same stem, .xdmf) at each snapshot so that a reader sees every completed snapshot.
///
/// A mesh with 0 nodes and 0 elements means a DEM-only scene: /mesh is then written with
/// 0-row datasets, no FE XDMF is written (xdmf_path() is empty), and write_snapshot and
/// write_modes throw std::logic_error. Discs (DEM) go to /discs, /disc_snapshots, /disc_time and
/// /dem_energy, with their own XDMF beside the .h5 (stem + "_discs.xdmf").
class ResultsWriter {
 public:
  ResultsWriter(const std::string& h5_path, const ResultsMeta& meta, const FeMesh& mesh);
  /// Reopens a file this writer wrote, for a resumed run, and cuts it back to `at`: every
  /// series to its row count, snapshots, probes, sections and /dem_energy written after it
  /// deleted, the XDMF files rewritten to match. Throws InputError, before changing anything,
  /// when the file cannot be opened, its /meta@scene_sha256 is not `scene_sha256`, or it holds
  /// less than `at`.
  ResultsWriter(const std::string& h5_path, const ResultsPosition& at,
                const std::string& scene_sha256);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// /modes: frequencies_Hz [n], shapes [n x #nodes x 2] (mass-normalized).
  void write_modes(const std::vector<double>& frequencies_hz,
                   const std::vector<Eigen::MatrixX2d>& shapes);

  /// /snapshots/k (k = 0, 1, ...): attribute time [s]; displacement, velocity [#nodes x 2] [m],
  /// [m/s]; stress [#elements x 3] (sxx, syy, sxy at the element centroid) [Pa];
  /// stress_nodal [#nodes x 3] [Pa]; von_mises_nodal [#nodes] [Pa]. Appends t to /time.
  /// Flushes the file and rewrites the XDMF.
  void write_snapshot(double time, const Eigen::MatrixX2d& displacement,
                      const Eigen::MatrixX2d& velocity, const Eigen::MatrixX3d& element_stress,
                      const Eigen::MatrixX3d& nodal_stress, const Eigen::VectorXd& von_mises_nodal);

  /// /probes/NAME/{t, sigma_xx, sigma_yy, sigma_xy, von_mises} [s], [Pa]: extendible 1D
  /// datasets; attributes x, y (the probe location [m]) and node (-1 for a point probe).
  void add_probe(const std::string& name, double x, double y, int node);
  void append_probe(const std::string& name, double time, double sxx, double syy, double sxy,
                    double von_mises);

  /// /sections/NAME/{t, N, V, M} [s], [N], [N], [N m]: extendible 1D datasets.
  void add_section(const std::string& name);
  void append_section(const std::string& name, double time, double normal, double shear,
                      double moment);

  /// /energy/{t, kinetic, strain, external_work, damping_dissipated} [s], [J].
  void append_energy(double time, double kinetic, double strain, double external_work,
                     double damping_dissipated);

  /// /discs/initial/{id [n] int32, radius [n] m, material [n] int32} (attribute thickness [m]
  /// on /discs/initial) and /discs/materials [k] (UTF-8 strings; material[i] indexes it).
  /// Also creates /disc_snapshots and /disc_time. Call once, before any disc snapshot
  /// (std::logic_error otherwise). Throws std::invalid_argument on unequal lengths, repeated
  /// ids, a material index outside material_names, a radius or thickness not finite and > 0.
  void write_discs_initial(const std::vector<int>& ids, std::span<const double> radius,
                           std::span<const int> material,
                           const std::vector<std::string>& material_names, double thickness);

  /// /disc_snapshots/K (K = 0, 1, ...): attribute time [s]; id [m] int32 (the discs still in
  /// the domain, each one of the initial ids), position, velocity [m x 2] [m], [m/s], theta [m]
  /// [rad], omega [m] [rad/s], radius [m] [m], vertex [m] int32 (0..m-1, XDMF connectivity).
  /// Appends t to /disc_time, flushes the file and rewrites the discs XDMF. Throws
  /// std::invalid_argument when the vectors differ in length from `ids`.
  void write_disc_snapshot(double time, const std::vector<int>& ids, std::span<const double> x,
                           std::span<const double> y, std::span<const double> vx,
                           std::span<const double> vy, std::span<const double> theta,
                           std::span<const double> omega, std::span<const double> radius);

  /// /dem_energy/{t, NAME...} [s], [J]: extendible 1D datasets, buffered like the other series.
  /// The first call creates the group and fixes the column names (valid HDF5 names, unique,
  /// not "t"); every later call must pass the same names in the same order, else
  /// std::invalid_argument.
  void append_dem_energy(double time, const std::vector<std::pair<std::string, double>>& columns);

  /// /interface_loads: the FE-DEM coupling load (docs/results-format.md). nodes [P] int32 (the
  /// nodes recorded, ascending), t_start, t_end [R] [s] and force [R x P x 2] [N] (extendible,
  /// buffered like the other series): row r is the mean load on each node and direction over
  /// [t_start[r], t_end[r]]; attributes every (int32, FE steps per row) and dt (float64, the
  /// FE step [s]). Call once (std::logic_error otherwise); std::invalid_argument on nodes not
  /// ascending or outside the mesh, every < 1, dt not finite and > 0.
  void start_interface_loads(const std::vector<int>& nodes, int every, double dt);
  /// One row: `force` holds 2 P values (x, y of each recorded node, in their order). Throws
  /// std::logic_error before start_interface_loads, std::invalid_argument on a size mismatch or
  /// t_end <= t_start.
  void append_interface_loads(double t_start, double t_end, std::span<const double> force);

  /// /wall_load/{t_start, t_end, fx, fy, y_fx, x_fy} [s], [N], [N m]: the resultant of the rocks'
  /// load on the FE body, the mean over each interval (so that mean x interval is its impulse):
  /// fx, fy the force, y_fx = sum y_i f_x,i and x_fy = sum x_i f_y,i over the loaded nodes'
  /// reference positions (the moment about a point (a, b) is x_fy - a fy - y_fx + b fx).
  /// Extendible 1D datasets. Call start once (std::logic_error otherwise).
  void start_wall_load();
  /// One row; std::logic_error before start_wall_load, std::invalid_argument on t_end <= t_start.
  void append_wall_load(double t_start, double t_end, double fx, double fy, double y_fx,
                        double x_fy);

  /// /base_motion/{t, slide, rotation, uplift} [s], [m], [rad], [-]: a body on a frictional
  /// base, its base's mean slide, tilt (> 0 toward +x) and lifted share (core/fem/foundation.h).
  /// Extendible 1D datasets. Call start once (std::logic_error otherwise).
  void start_base_motion();
  /// One row; std::logic_error before start_base_motion.
  void append_base_motion(double t, double slide, double rotation, double uplift);

  /// Flushes buffered appends to the file (called at snapshots and at close).
  void flush();
  /// Flushes and says what the file holds (for a checkpoint).
  ResultsPosition position();
  /// Flushes and closes; further calls are errors. Called by the destructor when not done.
  void close();

  const std::string& h5_path() const;
  /// The FE XDMF (stem + ".xdmf"); empty for a DEM-only file (no mesh), which has none.
  const std::string& xdmf_path() const;
  /// The discs XDMF (stem + "_discs.xdmf"), written from the first disc snapshot on.
  const std::string& discs_xdmf_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iw
