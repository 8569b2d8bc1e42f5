// The DEM engine's neighbour list (see dem_system.h): a Verlet list of disc pairs and of
// disc-pinball and disc-polyline candidates on top of the NBS cell grid (core/dem/cell_grid.h),
// rebuilt when something has moved by half the skin, and the disc-disc springs kept in place
// along it.
#include "core/dem/dem_internal.h"
#include "core/dem/dem_system.h"
#include "core/error.h"
#include "core/parallel.h"

#include <algorithm>
#include <limits>

namespace iw {
using namespace dem_detail;

void DemSystem::find_neighbours(double margin) {
  // Pinballs join the discs in the same grid (indices n.. are pinballs); pairs of two pinballs
  // are kept only when they belong to two bodies (those of one body never touch each other).
  const Discs& d = discs_;
  const Pinballs& pb = pinballs_;
  const std::size_t n = d.size();
  pin_pairs_.clear();
  pin_pin_pairs_.clear();
  if (pb.size() > 0 && (n > 0 || multi_body_)) {
    cx_.assign(d.x.begin(), d.x.end());
    cx_.insert(cx_.end(), pb.x.begin(), pb.x.end());
    cy_.assign(d.y.begin(), d.y.end());
    cy_.insert(cy_.end(), pb.y.begin(), pb.y.end());
    cr_.assign(d.radius.begin(), d.radius.end());
    if (pb.polyline()) {
      // A disc touching a segment is met through the segment's start pinball (pin_reach_).
      cr_.insert(cr_.end(), pin_reach_.begin(), pin_reach_.end());
    } else {
      cr_.insert(cr_.end(), pb.radius.begin(), pb.radius.end());
    }
    grid_.find_pairs(cx_, cy_, cr_, margin, all_pairs_);
    pairs_.clear();
    for (const auto& p : all_pairs_) {
      if (p.j < n) pairs_.push_back(p);
      else if (p.i < n) pin_pairs_.push_back({p.i, p.j - n});
      else if (multi_body_ && pb.body[p.i - n] != pb.body[p.j - n])
        pin_pin_pairs_.push_back({p.i - n, p.j - n});
    }
  } else if (n > 1) {
    grid_.find_pairs(d.x, d.y, d.radius, margin, pairs_);
  } else {
    pairs_.clear();
  }
  index_pairs_by_disc();
}

void DemSystem::index_pairs_by_disc() {
  const std::size_t n = discs_.size();
  if (2 * pairs_.size() >= std::numeric_limits<std::uint32_t>::max())
    throw SolverError("dem: more than 2^31 listed disc pairs");
  disc_pairs_start_.assign(n + 1, 0);
  for (const auto& p : pairs_) {
    ++disc_pairs_start_[p.i + 1];
    ++disc_pairs_start_[p.j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) disc_pairs_start_[i + 1] += disc_pairs_start_[i];
  disc_pairs_.resize(2 * pairs_.size());
  std::vector<std::uint32_t>& at = cursor_scratch_;
  at.assign(disc_pairs_start_.begin(), disc_pairs_start_.end() - 1);
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const auto e = static_cast<std::uint32_t>(2 * q);
    disc_pairs_[at[pairs_[q].i]++] = e;
    disc_pairs_[at[pairs_[q].j]++] = e + 1u;
  }
}

void DemSystem::keyed_pair_history(std::vector<History>& out) const {
  out.clear();
  for (std::size_t p = 0; p < pairs_.size(); ++p)
    if (pair_touching_[p] != 0) out.push_back({pair_key(pairs_[p].i, pairs_[p].j), pair_spring_[p]});
}

void DemSystem::place_pair_history() {
  // pairs_ and pair_history_ are both in ascending (i, j) order: a merge (HistoryWalk).
  const std::size_t n_pairs = pairs_.size();
  pair_spring_.assign(n_pairs, Eigen::Vector2d::Zero());
  pair_touching_.assign(n_pairs, 0);
  pair_contacts_ = 0;
  const std::size_t nm = materials_.size();
  auto k_t_of = [&](std::uint64_t key) {
    return pair_laws_[static_cast<std::size_t>(discs_.material[key >> 32]) * nm +
                      static_cast<std::size_t>(discs_.material[key & 0xffffffffu])]
        .k_t;
  };
  HistoryWalk walk(pair_history_, k_t_of, released_spring_energy_);
  for (std::size_t p = 0; p < n_pairs; ++p) {
    if (const Eigen::Vector2d* spring = walk.find(pair_key(pairs_[p].i, pairs_[p].j))) {
      pair_spring_[p] = *spring;
      pair_touching_[p] = 1;
      ++pair_contacts_;
    }
  }
  walk.finish();
  pair_history_.clear();
  history_keyed_ = false;
}

void DemSystem::refresh_neighbours() {
  // Verlet list on top of the NBS grid: the grid finds every pair (and every disc-boundary
  // couple) closer than the skin, and the list serves until some disc has moved by half the
  // skin, since then no pair outside it can touch. Most steps thus skip the grid.
  const Discs& d = discs_;
  const std::size_t n = d.size();
  const Pinballs& pb = pinballs_;
  const std::size_t np = pb.size();
  bool rebuild = neighbours_stale_ || x_ref_.size() != n;
  const int hint = moved_hint_;
  moved_hint_ = -1;
  if (!rebuild) {
    const double limit = 0.25 * skin_ * skin_;
    const long nd = static_cast<long>(n);
    if (hint >= 0) {
      rebuild = hint != 0;   // asked in step()'s drift pass
    } else if (nd > kParallelDiscs) {
      int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved)
      for (long k = 0; k < nd; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
        moved |= dx * dx + dy * dy > limit ? 1 : 0;
      }
      rebuild = moved != 0;
    } else {
      for (std::size_t i = 0; i < n && !rebuild; ++i) {
        const double dx = d.x[i] - x_ref_[i], dy = d.y[i] - y_ref_[i];
        rebuild = dx * dx + dy * dy > limit;
      }
    }
    for (std::size_t k = 0; k < np && !rebuild; ++k) {
      const double dx = pb.x[k] - px_ref_[k], dy = pb.y[k] - py_ref_[k];
      rebuild = dx * dx + dy * dy > limit;
    }
    for (std::size_t l = 0; l < edges_.size() && !rebuild; ++l)
      for (std::size_t v = 0; v < edges_.lines[l].points.size() && !rebuild; ++v)
        rebuild = (edges_.lines[l].points[v] - edge_ref_[l][v]).squaredNorm() > limit;
  }
  if (!rebuild) {
    if (history_keyed_) place_pair_history();   // springs by key on a list still valid
    return;
  }
  // The disc-disc springs follow their pairs into the new list (by key; a dropped pair's
  // spring energy is released).
  if (!history_keyed_) keyed_pair_history(pair_history_);
  find_neighbours(skin_);
  place_pair_history();
  px_ref_ = pb.x;
  py_ref_ = pb.y;
  polyline_candidates(lines_, boundary_candidates_);
  polyline_candidates(edges_.lines, edge_candidates_);
  edge_ref_.resize(edges_.size());
  for (std::size_t l = 0; l < edges_.size(); ++l) edge_ref_[l] = edges_.lines[l].points;
  x_ref_.assign(d.x.begin(), d.x.end());
  y_ref_.assign(d.y.begin(), d.y.end());
  neighbours_stale_ = false;
  ++neighbour_rebuilds_;
}

void DemSystem::polyline_candidates(const std::vector<RigidPolyline>& lines,
                                    std::vector<std::pair<std::size_t, std::size_t>>& out) {
  // Disc-polyline couples within the skin, rigid boundaries and FE edges alike, in (disc,
  // line) order. Above kParallelDiscs discs on threads: the discs in chunks of kChunk, each
  // chunk's couples in a list of its own, the lists joined in chunk order (the same list on any
  // number of threads).
  const Discs& d = discs_;
  const std::size_t n = d.size();
  out.clear();
  if (lines.empty()) return;
  auto scan = [&](std::size_t first, std::size_t last, std::vector<BoundaryContact>& scratch,
                  std::vector<std::pair<std::size_t, std::size_t>>& to) {
    for (std::size_t i = first; i < last; ++i)
      for (std::size_t l = 0; l < lines.size(); ++l) {
        scratch.clear();
        polyline_contacts(lines[l], {d.x[i], d.y[i]}, d.radius[i] + skin_, scratch);
        if (!scratch.empty()) to.emplace_back(i, l);
      }
  };
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  if (static_cast<long>(n) <= kParallelDiscs || thread_count() <= 1) {
    scan(0, n, boundary_contacts_, out);
    return;
  }
  if (candidate_chunks_.size() < n_chunks) candidate_chunks_.resize(n_chunks);
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const auto k = static_cast<std::size_t>(c);
    std::vector<BoundaryContact> scratch;
    candidate_chunks_[k].clear();
    scan(k * kChunk, std::min((k + 1) * kChunk, n), scratch, candidate_chunks_[k]);
  }
  for (std::size_t k = 0; k < n_chunks; ++k)
    out.insert(out.end(), candidate_chunks_[k].begin(), candidate_chunks_[k].end());
}

}  // namespace iw
