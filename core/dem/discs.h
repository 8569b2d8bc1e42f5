// Discs: the particles of the DEM half, held as a structure of arrays (docs/design.md, dem/;
// Teixeira et al., section 3). Every other part refers to a disc by its index, never by pointer, so that the
// arrays can grow and be handed whole to the contact search (CellGrid) and to the integrator.
// A disc is a cylinder of thickness t seen end-on: m = rho pi r^2 t, I = m r^2 / 2.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace iw {

/// Allocator of the disc arrays: a large array starts at an offset of its own within a page.
/// Large blocks come from mmap, page-aligned, so a dozen arrays of one size would all start at
/// the same offset within a page, and the same element of each would fall in the same set of
/// the 8-way L1 and L2 caches: the drift's and the kick's passes over 13 arrays then evict one
/// another (measured on a million-disc strip: bench/README.md, bench_dem_pile). Below
/// kStaggerBytes the plain allocator is used.
template <class T>
struct StaggeredAllocator {
  using value_type = T;
  static constexpr std::size_t kStaggerBytes = 64 * 1024;
  static constexpr std::size_t kLine = 64, kSlots = 32;   // offsets 64, 128, ..., 2048 B
  StaggeredAllocator() = default;
  template <class U>
  StaggeredAllocator(const StaggeredAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kStaggerBytes) return static_cast<T*>(::operator new(bytes));
    static std::atomic<unsigned> next{0};
    const std::size_t offset = kLine * (1 + next.fetch_add(1, std::memory_order_relaxed) % kSlots);
    auto* base = static_cast<std::byte*>(::operator new(bytes + offset, std::align_val_t{kLine}));
    std::byte* p = base + offset;
    reinterpret_cast<std::byte**>(p)[-1] = base;   // the block's start, in the padding
    return reinterpret_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kStaggerBytes) {
      ::operator delete(p);
      return;
    }
    ::operator delete(reinterpret_cast<std::byte**>(p)[-1], std::align_val_t{kLine});
  }
  template <class U>
  bool operator==(const StaggeredAllocator<U>&) const noexcept { return true; }
};

/// One per-disc array.
template <class T>
using DiscArray = std::vector<T, StaggeredAllocator<T>>;

/// All discs of a scene, one entry per disc in every array (same index = same disc).
/// Angles are counter-clockwise positive; forces and torques are the accumulators of the current
/// step (the integrator zeroes them with clear_forces()).
struct Discs {
  DiscArray<double> x;        ///< centre x [m]
  DiscArray<double> y;        ///< centre y [m]
  DiscArray<double> vx;       ///< centre velocity x [m/s]
  DiscArray<double> vy;       ///< centre velocity y [m/s]
  DiscArray<double> theta;    ///< rotation angle, counter-clockwise [rad]
  DiscArray<double> omega;    ///< angular velocity, counter-clockwise [rad/s]
  DiscArray<double> fx;       ///< force accumulator x [N]
  DiscArray<double> fy;       ///< force accumulator y [N]
  DiscArray<double> torque;   ///< torque accumulator about the centre, counter-clockwise [N m]
  DiscArray<double> radius;   ///< radius [m]
  DiscArray<double> mass;     ///< mass, rho pi r^2 t [kg] (a block: rho (4/3) pi r^3 t / b)
  DiscArray<double> inertia;  ///< about the centre, m r^2 / 2 [kg m^2] (a block: 2/5 m r^2)
  DiscArray<int> material;    ///< index into the scene's material table [-]

  /// Appends a disc at rest with centre (x, y) [m], radius r [m], density rho [kg/m^3],
  /// thickness t [m] and a material index; returns its index. Throws InputError if r, rho or t
  /// is not a positive finite number or the material index is negative. With `block_width`
  /// b > 0 the disc is a block: a sphere of radius r whose load is spread over b of the
  /// thickness (mass rho (4/3) pi r^3 t / b, inertia 2/5 m r^2; docs/design.md, "What a 2D
  /// rock stands for").
  std::size_t add_disc(double x, double y, double r, double rho, double t, int material,
                       double block_width = 0.0);

  /// Number of discs.
  [[nodiscard]] std::size_t size() const { return x.size(); }

  /// Zeroes fx, fy and torque (start of a force evaluation).
  void clear_forces();
};

}  // namespace iw
