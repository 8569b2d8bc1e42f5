// What a coupled run watches besides the physics, each step (CoupledAnalysis::run): the rocks
// at the wall line (which passed over it, how fast and how high they came) and the wall's nodal
// stress history, from which the critical nodes are taken at the end. Each saves and restores
// its part of a checkpoint.
#pragma once

#include "core/fem/stress.h"
#include "core/sim/coupled_analysis.h"
#include "core/state_stream.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace iw {

class ResultsWriter;

/// The rocks against the wall's horizontal extent [x_lo, x_hi]: the uphill side is where the
/// rocks start (their mean x), a rock has passed once its centre is beyond the wall on the
/// downhill side, and one is at the wall while its disc overlaps the extent.
class RockWatch {
 public:
  RockWatch(const DemSystem& sim, double x_lo, double x_hi);

  /// Updates the rocks passed, each rock's largest speed at the wall, and r.highest_at_wall
  /// and r.max_energy_at_wall.
  void observe(const DemSystem& sim, CoupledRunResult& r);
  std::uint64_t passed_count() const;
  bool uphill_left() const { return uphill_left_; }

  /// r.passed, r.retained and r.retained_volume (a block counted by its share of the effective
  /// width, `block_width` > 0; a row of rocks when 0), r.rocks_at_wall, r.speed_95_at_wall
  /// (nearest rank) and r.max_speed_at_wall.
  void finish(const DemSystem& sim, double thickness, double block_width,
              CoupledRunResult& r) const;

  void save(CheckpointWriter& out) const;
  /// Throws InputError (through `in`) when the checkpoint's wall side or rocks do not fit.
  void restore(CheckpointReader& in);

 private:
  double x_lo_, x_hi_;
  bool uphill_left_ = true;
  int id_end_ = 0;                      ///< one past the largest rock id (DemSystem::ids())
  std::vector<char> passed_;            ///< by rock id
  /// By rock id: the largest speed at the wall line (negative: never there), and its square,
  /// which decides when to take the root.
  std::vector<double> speed_, speed2_;
};

/// The nodal stresses of the wall at each record (float: 16 B per node and record), the
/// largest principal tension and compression, and each node's von Mises peak.
class NodeStressHistory {
 public:
  /// `enabled`: critical nodes are asked for or the design is checked; otherwise nothing is
  /// recovered or kept.
  NodeStressHistory(const FeModel& model, bool enabled);

  /// Records the stresses of displacement `u` at time t, and updates r.max_tension and
  /// r.max_compression with their nodes and times. The stresses are recovered again only after
  /// moved() (a step the FE skipped at rest left u as it was).
  void record(double t, const Eigen::VectorXd& u, CoupledRunResult& r);
  void moved() { current_ = false; }

  /// r.critical: the `count` nodes of highest peak with their histories, also written to the
  /// results file as probes critical_1, critical_2, ... when `writer` is given.
  void finish(const FeMesh& mesh, int count, ResultsWriter* writer, CoupledRunResult& r) const;

  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

 private:
  bool enabled_;
  int n_nodes_;
  std::unique_ptr<StressRecovery> recovery_;
  StressField stress_;
  bool current_ = false;
  std::vector<float> hist_;        ///< per record and node: sxx, syy, sxy, von Mises
  std::vector<double> hist_t_;
  std::vector<double> peak_, peak_t_;
};

}  // namespace iw
