// The scene's snapshot times as step numbers of a run with a fixed step: due(step) tells once
// whether a snapshot falls on that step (several times rounding to one step give one snapshot).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace iw {

class SnapshotSchedule {
 public:
  SnapshotSchedule() = default;
  /// `times` ascending [s]; each goes to the nearest step of `dt`, at most `n_steps`.
  SnapshotSchedule(const std::vector<double>& times, double dt, long n_steps) {
    for (double t : times) steps_.push_back(std::min(n_steps, std::lround(t / dt)));
  }
  /// True when at least one snapshot not yet taken falls on or before `step` (steps are asked
  /// in ascending order).
  bool due(long step) {
    bool any = false;
    while (next_ < steps_.size() && steps_[next_] <= step) {
      any = true;
      ++next_;
    }
    return any;
  }

  /// Snapshots already taken (for checkpoints), and setting it back on a resumed run.
  [[nodiscard]] std::size_t taken() const { return next_; }
  void set_taken(std::size_t n) { next_ = std::min(n, steps_.size()); }

 private:
  std::vector<long> steps_;
  std::size_t next_ = 0;
};

}  // namespace iw
