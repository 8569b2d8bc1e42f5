// The FE-DEM interface load of a coupled run, recorded for checks in another FE code
// (output.interface_loads; layout in docs/results-format.md, "/interface_loads"). Each FE step
// of the coupled loop applies the rocks' averaged load (impulse / DT) to the wall; this class
// takes that load after every step and writes, every `every` steps, its mean over the interval,
// so that mean x interval is the impulse of the interval exactly (up to round-off).
#pragma once

#include "core/stability/wall_load.h"

#include <Eigen/Core>

#include <vector>

namespace iw {

class PinballLayout;
class ResultsWriter;
class CheckpointReader;
class CheckpointWriter;
struct FeMesh;

class InterfaceRecord {
 public:
  /// Records the load at `nodes` (ascending, unique) of a model of `n_dofs` DOFs (2 per node,
  /// x then y), the mean over every `every` FE steps of `dt` [s]. Throws std::invalid_argument
  /// on every < 1, dt not > 0 or nodes outside the DOFs.
  InterfaceRecord(std::vector<int> nodes, int n_dofs, int every, double dt);

  /// The nodes a coupling load can reach: every node of an element that carries a pinball of
  /// `layout` (a pinball scatters its force to all nodes of its element; the layout covers
  /// every boundary element, so the end nodes of the edge mode's segments are among them).
  static std::vector<int> reachable_nodes(const FeMesh& mesh, const PinballLayout& layout);

  [[nodiscard]] const std::vector<int>& nodes() const { return nodes_; }
  [[nodiscard]] int every() const { return every_; }

  /// Creates /interface_loads in a fresh file (a resumed run's file has it already).
  void start(ResultsWriter& writer) const;
  /// The averaged load [N] applied over FE step `step` (1, 2, ...: [(step-1) dt, step dt]), a
  /// full DOF vector. Writes a row when the interval holds `every` steps or `last` is set.
  /// Throws std::logic_error when the load is nonzero at a DOF outside the recorded nodes (a
  /// coupling that reaches other nodes would make the record incomplete).
  void add(long step, const Eigen::VectorXd& load, ResultsWriter* writer, bool last);
  /// Writes the part-filled interval, if any (a stopped run's record ends where it stopped).
  void close(ResultsWriter* writer);

  /// The open interval, for a checkpoint (tag "interface_loads"), and back.
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

 private:
  void write_row(ResultsWriter* writer);

  std::vector<int> nodes_;
  std::vector<int> other_dofs_;   ///< DOFs outside the recorded nodes (checked to stay 0)
  int every_ = 1;
  double dt_ = 0.0;
  std::vector<double> sum_;       ///< 2 P: sum of the loads of the open interval [N]
  std::vector<double> row_;       ///< 2 P: the mean written (scratch)
  long first_step_ = 1;           ///< first step of the open interval
  long count_ = 0;                ///< steps in it
};

/// The rocks' load on the wall as a resultant (WallLoadHistory), always recorded in a coupled
/// run: the mean over every `every` FE steps, kept in memory and written to /wall_load. Cheap:
/// four sums over the reachable nodes per step.
class WallLoadRecord {
 public:
  /// `nodes`: the nodes a coupling load can reach (InterfaceRecord::reachable_nodes), at the
  /// reference positions of `mesh`. Throws std::invalid_argument on every < 1 or dt not > 0.
  WallLoadRecord(const FeMesh& mesh, std::vector<int> nodes, int every, double dt);

  /// Creates /wall_load in a fresh file (a resumed run's file has it already).
  static void start(ResultsWriter& writer);
  /// The averaged load [N] applied over FE step `step` (1, 2, ...), a full DOF vector; a row
  /// goes to `history` (and the file) when the interval holds `every` steps or `last` is set.
  void add(long step, const Eigen::VectorXd& load, WallLoadHistory& history,
           ResultsWriter* writer, bool last);
  /// Writes the part-filled interval, if any.
  void close(WallLoadHistory& history, ResultsWriter* writer);

  /// The open interval and the rows so far, for a checkpoint (tag "wall_load"), and back.
  void save(CheckpointWriter& out, const WallLoadHistory& history) const;
  void restore(CheckpointReader& in, WallLoadHistory& history);

 private:
  void write_row(WallLoadHistory& history, ResultsWriter* writer);

  std::vector<int> nodes_;
  std::vector<double> x_, y_;   ///< reference positions of nodes_ [m]
  int every_ = 1;
  double dt_ = 0.0;
  double sum_[4] = {0.0, 0.0, 0.0, 0.0};   ///< fx, fy, y fx, x fy summed over the interval
  long first_step_ = 1;
  long count_ = 0;
};

}  // namespace iw
