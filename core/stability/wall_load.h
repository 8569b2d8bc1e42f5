// The rocks' load on the FE body of a coupled run as a resultant history: what the rigid-block
// stability checks read (docs/design-checks.md). Recorded by CoupledAnalysis, written to and read
// from results.h5 (/wall_load, docs/results-format.md).
#pragma once

#include <cstddef>
#include <vector>

namespace iw {

/// Row k is the mean over [t_start[k], t_end[k]] of the coupling load the FE body received, so
/// that mean x interval is the impulse of the interval. fx, fy: the force [N]; y_fx = sum y_i
/// f_x,i and x_fy = sum x_i f_y,i over the loaded nodes at their reference positions [N m]. The
/// load's moment about a point (a, b) (counter-clockwise positive) is
/// (x_fy - a fy) - (y_fx - b fx). Per the scene's thickness, as the FE loads are.
struct WallLoadHistory {
  std::vector<double> t_start, t_end;   ///< [s]
  std::vector<double> fx, fy;           ///< [N]
  std::vector<double> y_fx, x_fy;       ///< [N m]
  [[nodiscard]] std::size_t size() const { return t_end.size(); }
};

}  // namespace iw
