// The DEM engine's private helpers, shared by its parts (dem_system.cpp, dem_forces.cpp,
// dem_pinballs.cpp, dem_neighbours.cpp, dem_sleep.cpp, dem_ledger.cpp): the fixed chunking of
// the threaded loops, ordered sums, the contact history walk and its keys. Not installed; only
// the engine's own sources include it.
#pragma once

#include "core/dem/discs.h"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <utility>
#include <vector>

namespace iw::dem_detail {

/// Wall time since t0 [s] (the phase timers of set_phase_timing).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs `f`, adding its wall time to every sum in `sums` when phase timing is on.
template <class F>
void timed_into(bool on, std::initializer_list<double*> sums, F&& f) {
  if (!on) {
    f();
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = seconds_since(t0);
  for (double* sum : sums) *sum += s;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// The size of every chunk of a threaded DEM loop: listed pairs, disc sums, the candidate scan.
// Chunks are summed in order and joined in order, so results do not depend on the thread count;
// 1024 splits a 20,000-disc pile evenly over two threads, where a few chunks of 4096 did not
// (bench/README.md, bench_dem_pile).
constexpr std::size_t kChunk = 1024;

// How far ahead of disc i the loops over listed pairs ask for the disc arrays: 512 discs, a
// 4 KiB page of an array of doubles. The pairs of disc i reach discs a little after i in the
// spatial order, so each array is met as a stream with gaps, which the hardware prefetch alone
// does not keep ahead of once the arrays outgrow the caches. The distance, and the hint to write
// the force accumulators, were chosen by measurement on a million-disc strip (bench/README.md,
// "The pair loop's prefetch"); below the cache sizes it changes nothing measurable.
constexpr std::size_t kFetchAhead = 512;

// Asks for element i of each array, to be read (Write = 0) or written (Write = 1): a cache hint,
// no effect on results.
template <int Write, class... A>
void prefetch_at(std::size_t i, const A&... arrays) {
  (__builtin_prefetch(arrays.data() + i, Write), ...);
}

// Sum of f(i) over [0, n) in chunks of a fixed size, each summed in order and the chunks joined
// in order: the same bits on any number of threads.
template <class F>
double chunked_sum(std::size_t n, F&& f) {
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  if (n_chunks <= 1) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += f(i);
    return s;
  }
  std::vector<double> part(n_chunks, 0.0);
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const std::size_t a = static_cast<std::size_t>(c) * kChunk, b = std::min(a + kChunk, n);
    double s = 0.0;
    for (std::size_t i = a; i < b; ++i) s += f(i);
    part[static_cast<std::size_t>(c)] = s;
  }
  double s = 0.0;
  for (double p : part) s += p;
  return s;
}

// Outside the domain box (xmin, ymin, xmax, ymax); NaN counts as outside.
inline bool outside_domain(const std::array<double, 4>& box, double x, double y) {
  return !(x >= box[0] && x <= box[2] && y >= box[1] && y <= box[3]);
}

// Two sums at once, each as chunked_sum forms it (the same bits), in one pass.
template <class F>
std::pair<double, double> chunked_sum_2(std::size_t n, F&& f) {
  const std::size_t n_chunks = (n + kChunk - 1) / kChunk;
  if (n_chunks <= 1) {
    double s = 0.0, t = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [a, b] = f(i);
      s += a;
      t += b;
    }
    return {s, t};
  }
  std::vector<std::pair<double, double>> part(n_chunks, {0.0, 0.0});
  const long chunks = static_cast<long>(n_chunks);
#pragma omp parallel for schedule(static)
  for (long c = 0; c < chunks; ++c) {
    const std::size_t a = static_cast<std::size_t>(c) * kChunk, b = std::min(a + kChunk, n);
    double s = 0.0, t = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      const auto [u, v] = f(i);
      s += u;
      t += v;
    }
    part[static_cast<std::size_t>(c)] = {s, t};
  }
  double s = 0.0, t = 0.0;
  for (const auto& [u, v] : part) {
    s += u;
    t += v;
  }
  return {s, t};
}

// A walk along a contact history sorted by key, for a loop that meets its keys in ascending
// order: the lookup is a merge (linear, no hashing). `find(key)` gives the entry's spring, or
// null for a new contact; every entry passed over belongs to a contact that ended, and adds its
// tangential spring energy 0.5 k_t |s|^2 to `released` (spent by sliding as the normal force,
// and with it the Coulomb cap, went to zero), k_t = k_t_of(key), its contact's stiffness.
// `finish()` releases the entries left.
template <class History, class KtOf>
class HistoryWalk {
 public:
  HistoryWalk(const std::vector<History>& history, KtOf k_t_of, double& released)
      : h_(history), k_t_of_(k_t_of), released_(released) {}
  const Eigen::Vector2d* find(std::uint64_t key) {
    while (at_ < h_.size() && h_[at_].key < key) release(h_[at_++]);
    if (at_ < h_.size() && h_[at_].key == key) return &h_[at_++].spring;
    return nullptr;
  }
  Eigen::Vector2d spring_of(std::uint64_t key) {
    const Eigen::Vector2d* s = find(key);
    return s ? *s : Eigen::Vector2d(Eigen::Vector2d::Zero());
  }
  void finish() {
    while (at_ < h_.size()) release(h_[at_++]);
  }

 private:
  void release(const History& e) { released_ += 0.5 * k_t_of_(e.key) * e.spring.squaredNorm(); }
  const std::vector<History>& h_;
  KtOf k_t_of_;
  double& released_;
  std::size_t at_ = 0;
};

inline std::uint64_t pair_key(std::size_t i, std::size_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint64_t>(j);
}
inline std::uint64_t boundary_key(std::size_t disc, int line, int segment) {
  return (static_cast<std::uint64_t>(disc) << 32) | (static_cast<std::uint64_t>(line) << 20) |
         static_cast<std::uint64_t>(segment);
}

// Disc i's kinetic energy (translation and spin) and its potential energy -m g . x [J], the
// terms the ledger sums over the discs.
inline std::pair<double, double> disc_energy(const Discs& d, std::size_t i, const Eigen::Vector2d& g) {
  return {0.5 * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) +
              0.5 * d.inertia[i] * d.omega[i] * d.omega[i],
          -d.mass[i] * (g.x() * d.x[i] + g.y() * d.y[i])};
}

}  // namespace iw::dem_detail
