// CellGrid: Munjiza NBS contact search (seed section 3.1), counting sort into flat arrays.
#include "core/dem/cell_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iw {

void CellGrid::find_pairs(std::span<const double> x, std::span<const double> y,
                          std::span<const double> r, double margin,
                          std::vector<DiscPair>& pairs) {
  pairs.clear();
  const std::size_t n = x.size();
  if (y.size() != n || r.size() != n) {
    throw std::invalid_argument("CellGrid::find_pairs: x, y and r must have the same length");
  }
  if (!(margin >= 0.0)) {
    throw std::invalid_argument("CellGrid::find_pairs: margin must be >= 0");
  }
  nx_ = ny_ = 0;
  cell_ = 0.0;
  if (n < 2) {
    return;
  }

  double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0], rmax = r[0];
  for (std::size_t k = 1; k < n; ++k) {
    xmin = std::min(xmin, x[k]);
    xmax = std::max(xmax, x[k]);
    ymin = std::min(ymin, y[k]);
    ymax = std::max(ymax, y[k]);
    rmax = std::max(rmax, r[k]);
  }
  const double width = xmax - xmin;
  const double height = ymax - ymin;

  // Any pair in contact is closer than 2 rmax + margin, so with cells at least that large the two
  // centres lie in the same or in adjacent cells. The factor 1 + 1e-9 keeps that true after the
  // rounding of (x - xmin) / cell.
  double cell = (2.0 * rmax + margin) * (1.0 + 1e-9);
  if (!(cell > 0.0)) {
    // All radii zero and no margin: only coincident centres could "touch"; use one cell.
    cell = std::max({width, height, 1.0});
  }
  // Cap the number of cells at 4 n (memory linear in n for a huge sparse box). Counts are
  // computed in double so that a tiny cell in a huge box cannot overflow.
  const double max_cells = 4.0 * static_cast<double>(n);
  for (;;) {
    const double cx = std::floor(width / cell) + 1.0;
    const double cy = std::floor(height / cell) + 1.0;
    if (cx * cy <= max_cells) {
      nx_ = static_cast<std::size_t>(cx);
      ny_ = static_cast<std::size_t>(cy);
      break;
    }
    // Scale the side by the square root of the excess (the count goes as 1 / cell^2); the extra
    // 1 % guarantees progress when the "+1" terms dominate.
    cell *= std::sqrt(cx * cy / max_cells) * 1.01;
  }
  cell_ = cell;
  const std::size_t ncells = nx_ * ny_;

  // Counting sort of discs by cell.
  cell_of_.resize(n);
  cell_start_.assign(ncells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto ix = std::min(static_cast<std::size_t>((x[k] - xmin) / cell), nx_ - 1);
    const auto iy = std::min(static_cast<std::size_t>((y[k] - ymin) / cell), ny_ - 1);
    cell_of_[k] = iy * nx_ + ix;
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) {
    cell_start_[c + 1] += cell_start_[c];
  }
  sorted_.resize(n);
  // Scatter: a copy of the offsets serves as the write cursor of each cell.
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    sorted_[cursor_[cell_of_[k]]++] = k;
  }

  auto test = [&](std::size_t a, std::size_t b) {
    const double dx = x[b] - x[a];
    const double dy = y[b] - y[a];
    const double reach = r[a] + r[b] + margin;
    if (dx * dx + dy * dy < reach * reach) {
      pairs.push_back(a < b ? DiscPair{a, b} : DiscPair{b, a});
    }
  };

  // Half of the 8 neighbours: east, north-west, north, north-east. The other four are covered
  // when the neighbour itself is the home cell.
  constexpr int kOffsets[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (std::size_t iy = 0; iy < ny_; ++iy) {
    for (std::size_t ix = 0; ix < nx_; ++ix) {
      const std::size_t c = iy * nx_ + ix;
      const std::size_t begin = cell_start_[c];
      const std::size_t end = cell_start_[c + 1];
      if (begin == end) {
        continue;
      }
      for (std::size_t p = begin; p < end; ++p) {
        for (std::size_t q = p + 1; q < end; ++q) {
          test(sorted_[p], sorted_[q]);
        }
      }
      for (const auto& off : kOffsets) {
        const auto jx = static_cast<long long>(ix) + off[0];
        const auto jy = static_cast<long long>(iy) + off[1];
        if (jx < 0 || jy < 0 || jx >= static_cast<long long>(nx_) ||
            jy >= static_cast<long long>(ny_)) {
          continue;
        }
        const std::size_t d = static_cast<std::size_t>(jy) * nx_ + static_cast<std::size_t>(jx);
        for (std::size_t p = begin; p < end; ++p) {
          for (std::size_t q = cell_start_[d]; q < cell_start_[d + 1]; ++q) {
            test(sorted_[p], sorted_[q]);
          }
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
}

}  // namespace iw
