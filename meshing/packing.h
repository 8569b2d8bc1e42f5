// Rock packing: fills a polygon (a rock source zone) with non-overlapping discs, either a given
// number of them or up to a target solid fraction, with radii drawn from a uniform range or a
// grading table. Seeded and reproducible. CGAL (used inside packing.cpp only) never reaches this
// header.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace iw {

/// Radii of the discs: uniform in [r_min, r_max] (r_min == r_max gives equal discs), or a
/// grading table, never both. The table is a cumulative distribution by count: a fraction
/// table_passing[k] of the discs has a radius <= table_radius[k], linear in between; a first
/// passing value above 0 puts that fraction of the discs at exactly table_radius[0].
struct RadiusDistribution {
  double r_min = 0, r_max = 0;         ///< [m] uniform
  std::vector<double> table_radius;    ///< [m] grading: radius points, strictly ascending, > 0
  std::vector<double> table_passing;   ///< [-] cumulative fraction (by count) passing,
                                       ///< non-decreasing in [0, 1], ends at 1
};

/// Order of the discs in a PackingResult.
enum class PackingOrder {
  /// spatial when the packing holds at least kSpatialOrderMin discs, placement otherwise
  automatic,
  placement,   ///< the order of placement (bottom first, roughly)
  /// Morton (Z) order of square cells of side 2 r_max (the DEM grid's cell), by placement
  /// within a cell: neighbours get nearby indices, so the DEM's arrays are read locally
  spatial,
};

/// PackingOrder::automatic orders spatially from this many discs on.
inline constexpr int kSpatialOrderMin = 20000;

/// What to pack. Exactly one of count and target_fraction is non-zero.
struct PackingSpec {
  std::vector<Eigen::Vector2d> polygon;  ///< simple polygon, counter-clockwise or clockwise [m]
  int count = 0;                 ///< place exactly this many discs (error if impossible), or
  double target_fraction = 0;    ///< fill until this solid fraction (area of discs / polygon
                                 ///< area), in (0, 0.9]
  RadiusDistribution radius;
  unsigned seed = 1;             ///< same seed and spec -> the same packing, bit for bit
  double gap = 0.0;              ///< minimum clearance between discs and to the polygon edges [m]
  PackingOrder order = PackingOrder::automatic;   ///< order of the discs in the result
};

/// The packing, in the order spec.order asks for (by default the order of placement, bottom
/// first roughly, below kSpatialOrderMin discs, and spatial order from there on).
struct PackingResult {
  Eigen::MatrixX2d centres;      ///< [m]
  Eigen::VectorXd radii;         ///< [m]
  double solid_fraction = 0;     ///< reached: sum of pi r^2 / polygon_area [-]
  double polygon_area = 0;       ///< [m^2]
};

/// Packs discs into spec.polygon. Discs are drawn from the distribution in turn and each is put
/// at the lowest free position where it touches two of: placed discs, polygon edges, reflex
/// polygon corners (a gravity deposit, dense and without size segregation).
///  - count mode: exactly spec.count discs with the drawn radii, or InputError naming how many
///    fitted;
///  - target mode: draws until the solid fraction reaches spec.target_fraction; a drawn disc
///    that no longer fits anywhere is skipped (so near saturation the last discs lean small);
///    if the polygon saturates first, the result holds the fraction actually reached, below the
///    target (check solid_fraction).
/// Throws InputError with a one-line message for a bad polygon (fewer than 3 vertices,
/// non-finite, repeated vertex, zero area, self-intersecting), a bad distribution, both or
/// neither of count and target_fraction, target_fraction outside (0, 0.9], a negative gap, the
/// largest disc not fitting into the empty polygon, or a count that cannot be placed.
PackingResult pack_discs(const PackingSpec& spec);

}  // namespace iw
