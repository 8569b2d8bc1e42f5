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

  // Counting sort of discs by cell. The scatter is stable, so each cell lists its discs in
  // increasing index; the centres and radii are copied in the same cell order, so that the scan
  // below reads them contiguously.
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
  sx_.resize(n);
  sy_.resize(n);
  sr_.resize(n);
  // Scatter: a copy of the offsets serves as the write cursor of each cell.
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t q = cursor_[cell_of_[k]]++;
    sorted_[q] = k;
    sx_[q] = x[k];
    sy_[q] = y[k];
    sr_[q] = r[k];
  }

  // Pairs in (i, j) order without a sort: disc by disc in increasing index, each tests the discs
  // of its own cell and of its 8 neighbours, keeps those with a larger index (so every pair is
  // kept once, from its smaller index), and emits them sorted by j. The three cells of a row of
  // the 3 x 3 block are consecutive in the cell order, so a row is one contiguous range. The test
  // is branch-free (a candidate is always written to the buffer, and kept by advancing the count),
  // since "larger index" and "close enough" are both unpredictable.
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = cell_of_[i];
    const std::size_t iy = c / nx_;
    const std::size_t ix = c - iy * nx_;
    const std::size_t x0 = ix > 0 ? ix - 1 : 0;
    const std::size_t x1 = std::min(ix + 1, nx_ - 1);
    const std::size_t y0 = iy > 0 ? iy - 1 : 0;
    const std::size_t y1 = std::min(iy + 1, ny_ - 1);
    std::size_t candidates = 0;
    for (std::size_t jy = y0; jy <= y1; ++jy) {
      candidates += cell_start_[jy * nx_ + x1 + 1] - cell_start_[jy * nx_ + x0];
    }
    if (buffer_.size() < candidates) {
      buffer_.resize(candidates);
    }
    const double xi = x[i];
    const double yi = y[i];
    const double ri = r[i];
    std::size_t* const buf = buffer_.data();
    std::size_t kept = 0;
    for (std::size_t jy = y0; jy <= y1; ++jy) {
      const std::size_t end = cell_start_[jy * nx_ + x1 + 1];
      for (std::size_t q = cell_start_[jy * nx_ + x0]; q < end; ++q) {
        const std::size_t j = sorted_[q];
        const double dx = sx_[q] - xi;
        const double dy = sy_[q] - yi;
        const double reach = ri + sr_[q] + margin;
        buf[kept] = j;
        kept += static_cast<std::size_t>((j > i) & (dx * dx + dy * dy < reach * reach));
      }
    }
    // This disc's partners by j: an insertion sort for the usual few, std::sort for many (a
    // crowded cell, or cells enlarged in a huge sparse box).
    if (kept > 32) {
      std::sort(buf, buf + kept);
    } else {
      for (std::size_t p = 1; p < kept; ++p) {
        const std::size_t v = buf[p];
        std::size_t q = p;
        for (; q > 0 && buf[q - 1] > v; --q) {
          buf[q] = buf[q - 1];
        }
        buf[q] = v;
      }
    }
    for (std::size_t p = 0; p < kept; ++p) {
      pairs.push_back({i, buf[p]});
    }
  }
}

}  // namespace iw
