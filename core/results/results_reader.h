// Results file reader: a results.h5 written by ResultsWriter (layout in docs/results-format.md)
// read back into plain structures, for rebuilding reports without rerunning. HDF5 stays in the
// .cpp. Every problem (missing file, not HDF5, a missing dataset, a wrong shape or type) is an
// InputError naming the file and the dataset.
#pragma once

#include "core/fem/mesh.h"
#include "core/io/results_writer.h"
#include "core/fem/foundation.h"
#include "core/stability/wall_load.h"
#include "core/sim/coupled_analysis.h"
#include "core/sim/fe_analysis.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace iw {

/// /snapshots/K.
struct StoredSnapshot {
  double time = 0.0;                          ///< [s]
  Eigen::MatrixX2d displacement, velocity;    ///< #nodes x 2 [m], [m/s]
  Eigen::MatrixX3d stress, stress_nodal;      ///< #elements x 3, #nodes x 3 [Pa]
  Eigen::VectorXd von_mises_nodal;            ///< #nodes [Pa]
};

/// /disc_snapshots/K: row i is disc id[i].
struct StoredDiscSnapshot {
  double time = 0.0;   ///< [s]
  std::vector<int> id;
  std::vector<double> x, y, vx, vy, theta, omega, radius;
};

/// /energy.
struct StoredEnergy {
  std::vector<double> t, kinetic, strain, external_work, damping_dissipated;   ///< [s], [J]
};

/// /interface_loads: the coupling load of an FE-DEM run with output.interface_loads.
struct StoredInterfaceLoads {
  int every = 1;                 ///< FE steps per row
  double dt = 0.0;               ///< the FE step [s]
  std::vector<int> nodes;        ///< the P recorded nodes, ascending
  std::vector<double> t_start, t_end;   ///< interval of each row [s]
  /// R x 2P: row r holds the mean load over [t_start[r], t_end[r]] [N], x then y of each node
  /// in `nodes` order.
  Eigen::MatrixXd force;
};

struct StoredResults {
  std::string path;     ///< the file read
  ResultsMeta meta;     ///< /meta (scene_text, program_version, scene_sha256, scene_path, ...)
  std::string created;  ///< /meta@created, ISO 8601 UTC
  FeMesh mesh;          ///< /mesh with its node and edge sets (0 rows for a DEM-only file)
  std::vector<StoredSnapshot> snapshots;   ///< in /time order
  /// /probes and /sections in name order. ProbeHistory's max_von_mises and time_of_max are
  /// taken from the stored history (the largest recorded sample); ux, uy stay empty.
  std::vector<ProbeHistory> probes;
  std::vector<SectionHistory> sections;
  StoredEnergy energy;
  // Discs: present when has_discs.
  bool has_discs = false;
  std::vector<int> disc_ids, disc_material;   ///< /discs/initial
  std::vector<double> disc_radius;            ///< [m]
  std::vector<std::string> disc_materials;    ///< /discs/materials
  double disc_thickness = 0.0;                ///< [m]
  std::vector<StoredDiscSnapshot> disc_snapshots;   ///< in /disc_time order
  /// /dem_energy columns, "t" first, then the others in name order (empty when absent).
  std::vector<std::pair<std::string, std::vector<double>>> dem_energy;
  /// /interface_loads (present only when the run recorded them).
  std::optional<StoredInterfaceLoads> interface_loads;
  /// /wall_load (coupled runs of this version on; absent in older files).
  std::optional<WallLoadHistory> wall_load;
  /// /base_motion (a body on a frictional base).
  std::optional<BaseMotionHistory> base_motion;

  const ProbeHistory* probe(const std::string& name) const;
  const SectionHistory* section(const std::string& name) const;
};

/// Reads the whole file. Throws InputError ("FILE: dataset /x/y is missing", "FILE: not an
/// HDF5 file", ...) on anything it cannot read.
StoredResults read_results(const std::string& path);

/// The snapshots the way a coupled run keeps them for reports: each disc snapshot with the
/// rocks still in the domain, and the wall's displacement (interleaved x, y per node) and nodal
/// von Mises from the FE snapshot nearest in time; none for a coupled run that saved no
/// snapshot. Throws InputError when the file has no discs (not a coupled run), or has FE
/// snapshots and no disc snapshots, or the other way round.
std::vector<CoupledSnapshot> coupled_snapshots(const StoredResults& results);

}  // namespace iw
