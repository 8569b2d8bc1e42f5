// CellGrid: Munjiza NBS contact search (Teixeira et al., section 3.1), counting sort into flat arrays.
#include "core/dem/cell_grid.h"

#include "core/parallel.h"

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
  large_.clear();
  if (n < 2) {
    return;
  }

  double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0], rmax = r[0], rsum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    xmin = std::min(xmin, x[k]);
    xmax = std::max(xmax, x[k]);
    ymin = std::min(ymin, y[k]);
    ymax = std::max(ymax, y[k]);
    rmax = std::max(rmax, r[k]);
    rsum += r[k];
  }
  const double rmean = rsum / static_cast<double>(n);
  if (rmax > kContrast * rmean) {
    find_pairs_two_level(x, y, r, margin, kSmall * rmean, pairs);
    return;
  }
  // Any pair in contact is closer than 2 rmax + margin, so with cells at least that large the two
  // centres lie in the same or in adjacent cells. The factor 1 + 1e-9 keeps that true after the
  // rounding of (x - xmin) / cell.
  all_binned_ = true;   // one level: no per-disc flag to write or read
  bucket(x, y, r, xmin, ymin, xmax - xmin, ymax - ymin, (2.0 * rmax + margin) * (1.0 + 1e-9), n);
  scan_small(x, y, r, margin, pairs);
}

void CellGrid::bucket(std::span<const double> x, std::span<const double> y,
                      std::span<const double> r, double xmin, double ymin, double width,
                      double height, double cell, std::size_t n_binned) {
  const std::size_t n = x.size();
  xmin_ = xmin;
  ymin_ = ymin;
  if (!(cell > 0.0)) {
    // All radii zero and no margin: only coincident centres could "touch"; use one cell.
    cell = std::max({width, height, 1.0});
  }
  // Cap the number of cells at 4 n (memory linear in n for a huge sparse box). Counts are
  // computed in double so that a tiny cell in a huge box cannot overflow.
  const double max_cells = 4.0 * static_cast<double>(std::max<std::size_t>(n_binned, 1));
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

  // Counting sort of the binned discs by cell. The scatter is stable, so each cell lists its
  // discs in increasing index; the centres and radii are copied in the same cell order, so that
  // the scan reads them contiguously.
  cell_of_.resize(n);
  cell_start_.assign(ncells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!all_binned_ && !binned_[k]) continue;
    const auto ix = std::min(static_cast<std::size_t>((x[k] - xmin) / cell), nx_ - 1);
    const auto iy = std::min(static_cast<std::size_t>((y[k] - ymin) / cell), ny_ - 1);
    cell_of_[k] = iy * nx_ + ix;
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) {
    cell_start_[c + 1] += cell_start_[c];
  }
  sorted_.resize(n_binned);
  sx_.resize(n_binned);
  sy_.resize(n_binned);
  sr_.resize(n_binned);
  // Scatter: a copy of the offsets serves as the write cursor of each cell.
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    if (!all_binned_ && !binned_[k]) continue;
    const std::size_t q = cursor_[cell_of_[k]]++;
    sorted_[q] = k;
    sx_[q] = x[k];
    sy_[q] = y[k];
    sr_[q] = r[k];
  }
}

void CellGrid::scan_small(std::span<const double> x, std::span<const double> y,
                          std::span<const double> r, double margin,
                          std::vector<DiscPair>& pairs) {
  const std::size_t n = x.size();
  // Discs in chunks of kScanChunk, a split fixed by n and not by the threads; each chunk finds
  // its discs' pairs into its own list, and the lists are joined in chunk order, so the output
  // is the same on any number of threads.
  const std::size_t n_chunks = (n + kScanChunk - 1) / kScanChunk;
  if (n_chunks <= 1 || thread_count() <= 1) {
    scan_range(x, y, r, margin, 0, n, buffer_, pairs);
    return;
  }
  if (chunk_pairs_.size() < n_chunks) chunk_pairs_.resize(n_chunks);
  if (chunk_buffers_.size() < n_chunks) chunk_buffers_.resize(n_chunks);
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const auto k = static_cast<std::size_t>(c);
    chunk_pairs_[k].clear();
    scan_range(x, y, r, margin, k * kScanChunk, std::min((k + 1) * kScanChunk, n),
               chunk_buffers_[k], chunk_pairs_[k]);
  }
  std::size_t total = pairs.size();
  for (std::size_t k = 0; k < n_chunks; ++k) total += chunk_pairs_[k].size();
  pairs.reserve(total);
  for (std::size_t k = 0; k < n_chunks; ++k)
    pairs.insert(pairs.end(), chunk_pairs_[k].begin(), chunk_pairs_[k].end());
}

void CellGrid::scan_range(std::span<const double> x, std::span<const double> y,
                          std::span<const double> r, double margin, std::size_t first,
                          std::size_t last, std::vector<std::size_t>& buffer,
                          std::vector<DiscPair>& pairs) const {
  // Pairs in (i, j) order without a sort: disc by disc in increasing index, each tests the discs
  // of its own cell and of its 8 neighbours, keeps those with a larger index (so every pair is
  // kept once, from its smaller index), and emits them sorted by j. The three cells of a row of
  // the 3 x 3 block are consecutive in the cell order, so a row is one contiguous range. The test
  // is branch-free (a candidate is always written to the buffer, and kept by advancing the count),
  // since "larger index" and "close enough" are both unpredictable.
  for (std::size_t i = first; i < last; ++i) {
    if (!all_binned_ && !binned_[i]) continue;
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
    if (buffer.size() < candidates) {
      buffer.resize(candidates);
    }
    const double xi = x[i];
    const double yi = y[i];
    const double ri = r[i];
    std::size_t* const buf = buffer.data();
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

void CellGrid::find_pairs_two_level(std::span<const double> x, std::span<const double> y,
                                    std::span<const double> r, double margin, double r_cut,
                                    std::vector<DiscPair>& pairs) {
  const std::size_t n = x.size();
  all_binned_ = false;
  binned_.assign(n, 1);
  lx_.clear();
  ly_.clear();
  lr_.clear();
  // The small discs' box: the grid covers their centres only.
  double xmin = 0.0, xmax = 0.0, ymin = 0.0, ymax = 0.0;
  std::size_t n_small = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (r[k] > r_cut) {
      binned_[k] = 0;
      large_.push_back(k);
      lx_.push_back(x[k]);
      ly_.push_back(y[k]);
      lr_.push_back(r[k]);
      continue;
    }
    if (n_small == 0) {
      xmin = xmax = x[k];
      ymin = ymax = y[k];
    }
    xmin = std::min(xmin, x[k]);
    xmax = std::max(xmax, x[k]);
    ymin = std::min(ymin, y[k]);
    ymax = std::max(ymax, y[k]);
    ++n_small;
  }
  // Small-small: the one-level scan on cells sized on the small discs.
  if (n_small > 0) {
    bucket(x, y, r, xmin, ymin, xmax - xmin, ymax - ymin, (2.0 * r_cut + margin) * (1.0 + 1e-9),
           n_small);
    scan_small(x, y, r, margin, pairs);
  }
  // Large-small: each large disc tests the small discs of the cells its reach covers.
  if (n_small > 0) {
    for (std::size_t L : large_) {
      const double reach_box = r[L] + r_cut + margin;
      const double fx0 = std::floor((x[L] - reach_box - xmin_) / cell_);
      const double fx1 = std::floor((x[L] + reach_box - xmin_) / cell_);
      const double fy0 = std::floor((y[L] - reach_box - ymin_) / cell_);
      const double fy1 = std::floor((y[L] + reach_box - ymin_) / cell_);
      const double last_x = static_cast<double>(nx_ - 1), last_y = static_cast<double>(ny_ - 1);
      if (fx1 < 0.0 || fy1 < 0.0 || fx0 > last_x || fy0 > last_y) continue;
      const auto x0 = static_cast<std::size_t>(std::max(fx0, 0.0));
      const auto x1 = static_cast<std::size_t>(std::min(fx1, last_x));
      const auto y0 = static_cast<std::size_t>(std::max(fy0, 0.0));
      const auto y1 = static_cast<std::size_t>(std::min(fy1, last_y));
      for (std::size_t jy = y0; jy <= y1; ++jy) {
        const std::size_t end = cell_start_[jy * nx_ + x1 + 1];
        for (std::size_t q = cell_start_[jy * nx_ + x0]; q < end; ++q) {
          const double dx = sx_[q] - x[L];
          const double dy = sy_[q] - y[L];
          const double reach = r[L] + sr_[q] + margin;
          if (dx * dx + dy * dy < reach * reach)
            pairs.push_back({std::min(L, sorted_[q]), std::max(L, sorted_[q])});
        }
      }
    }
  }
  // Large-large: a grid of their own (one level or two, as their sizes call for).
  if (large_.size() > 1) {
    if (!large_grid_) large_grid_ = std::make_unique<CellGrid>();
    large_grid_->find_pairs(lx_, ly_, lr_, margin, large_pairs_);
    for (const DiscPair& p : large_pairs_) pairs.push_back({large_[p.i], large_[p.j]});
  }
  std::sort(pairs.begin(), pairs.end());
}

}  // namespace iw
