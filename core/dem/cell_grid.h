// CellGrid: the contact search of the DEM, Munjiza's no-binary-search (NBS) cell grid
// (Teixeira et al., section 3.1; Munjiza & Andrews 1998). Square cells of side at least the largest contact
// distance (largest diameter plus the margin); a disc belongs to the cell holding its centre; each
// disc tests the discs of its own cell and of its 8 neighbours and keeps those with a larger
// index, so every pair is found once and the pairs come out in (i, j) order without sorting the
// list. Discs are bucketed by cell with a counting sort into flat arrays, so the cost and the
// memory of a rebuild are linear in the number of discs.
//
// Size contrast: NBS sizes the cells on the largest disc, so a few boulders among fine gravel
// would put thousands of small discs in a cell and make the scan quadratic. When the largest
// radius exceeds kContrast times the mean, the grid has two levels: the cells are sized on the
// small discs (radius up to kSmall times the mean) and hold only them; each large disc queries
// the block of cells its reach covers; the large discs find each other with a grid of their
// own. The pairs are then sorted once, so the output is the same as the one-level search.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace iw {

/// A pair of discs whose gap is below the search margin; always i < j.
struct DiscPair {
  std::size_t i;
  std::size_t j;
  friend bool operator==(const DiscPair&, const DiscPair&) = default;
  friend auto operator<=>(const DiscPair&, const DiscPair&) = default;
};

/// Reusable NBS grid. It keeps its work arrays between calls so that a rebuild every step does
/// not allocate once the sizes have settled.
///
/// Extent: the grid covers only the bounding box of the disc centres of the current call, so its
/// memory is bounded by the number of discs, not by the domain. When the box is huge and sparse
/// (few discs spread far apart), the cells are enlarged until there are at most
/// max(4 n, 1) cells: larger cells never miss a pair, they only add candidates to test.
class CellGrid {
 public:
  /// Finds every pair (i < j) with centre distance < r_i + r_j + margin, i.e. overlap
  /// r_i + r_j - d > -margin (margin = 0: actual contacts with overlap > 0). x, y, r are the
  /// centre coordinates and radii [m] of n discs (same length); margin >= 0 [m].
  /// The pairs are written to `pairs` (cleared first) sorted by (i, j).
  void find_pairs(std::span<const double> x, std::span<const double> y,
                  std::span<const double> r, double margin, std::vector<DiscPair>& pairs);

  /// Cell side [m] and cell counts of the last call (for tests and diagnostics).
  [[nodiscard]] double cell_size() const { return cell_; }
  [[nodiscard]] std::size_t cells_x() const { return nx_; }
  [[nodiscard]] std::size_t cells_y() const { return ny_; }
  /// Discs the last call treated as large (0: one level).
  [[nodiscard]] std::size_t large_count() const { return large_.size(); }

  /// Two levels when r_max > kContrast r_mean; then large means r > kSmall r_mean.
  static constexpr double kContrast = 4.0;
  static constexpr double kSmall = 2.0;
  /// The scan runs on threads (core/parallel.h) in chunks of this many discs, the chunks' pairs
  /// joined in order: the same pairs in the same order on any number of threads.
  static constexpr std::size_t kScanChunk = 4096;

 private:
  void bucket(std::span<const double> x, std::span<const double> y, std::span<const double> r,
              double xmin, double ymin, double width, double height, double cell,
              std::size_t n_binned);
  void scan_small(std::span<const double> x, std::span<const double> y,
                  std::span<const double> r, double margin, std::vector<DiscPair>& pairs);
  /// The scan of discs [first, last): appends their pairs to `pairs`, `buffer` as scratch.
  void scan_range(std::span<const double> x, std::span<const double> y,
                  std::span<const double> r, double margin, std::size_t first, std::size_t last,
                  std::vector<std::size_t>& buffer, std::vector<DiscPair>& pairs) const;
  void find_pairs_two_level(std::span<const double> x, std::span<const double> y,
                            std::span<const double> r, double margin, double r_cut,
                            std::vector<DiscPair>& pairs);

  double cell_ = 0.0;
  std::size_t nx_ = 0;
  std::size_t ny_ = 0;
  std::vector<std::size_t> cell_of_;     // cell index of each disc
  std::vector<std::size_t> cell_start_;  // counting-sort offsets, size cells + 1
  std::vector<std::size_t> cursor_;      // write cursor of each cell during the scatter
  std::vector<std::size_t> sorted_;      // disc indices grouped by cell
  std::vector<double> sx_, sy_, sr_;     // centres and radii in the order of sorted_
  std::vector<std::size_t> buffer_;      // candidate partners of one disc during the scan
  std::vector<std::vector<DiscPair>> chunk_pairs_;       // per scan chunk (threaded scan)
  std::vector<std::vector<std::size_t>> chunk_buffers_;  // per scan chunk (threaded scan)
  double xmin_ = 0.0, ymin_ = 0.0;
  // Two levels: which discs are binned (small), the large ones, and the grid among the large.
  bool all_binned_ = true;   ///< one level: every disc binned, binned_ unused
  std::vector<char> binned_;
  std::vector<std::size_t> large_;
  std::vector<double> lx_, ly_, lr_;
  std::vector<DiscPair> large_pairs_;
  std::unique_ptr<CellGrid> large_grid_;
};

}  // namespace iw
