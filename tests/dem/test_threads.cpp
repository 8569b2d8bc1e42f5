// The DEM engine on threads gives the same numbers, bit for bit, as on one thread: a collapsing
// column of 6,000 discs (more than one chunk of pairs and of discs, so the chunked loops, the
// per-disc gather, the joined histories and sums and the wall candidate search all run split)
// with friction, rolling resistance and air drag, stepped 600 times on 1 and on 2 threads. And
// the NBS grid's threaded scan finds the same pairs, in the same order, as its serial scan.
#include "core/dem/cell_grid.h"
#include "core/dem/dem_system.h"
#include "core/parallel.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace iw {
namespace {

DemSystem column() {
  // A hexagonal lattice 60 discs wide, radii 0.045-0.05 m at spacing 0.101 m, over a floor
  // between two walls, the discs thrown at up to 2 m/s each way: they collide at once.
  Discs discs;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.045, 0.05), speed(-2.0, 2.0);
  for (int row = 0; row < 100; ++row)
    for (int col = 0; col < 60; ++col) {
      const std::size_t i = discs.add_disc(0.06 + 0.101 * col + (row % 2) * 0.0505,
                                           0.06 + 0.0875 * row, radius(rng), 2600.0, 1.0, 0);
      discs.vx[i] = speed(rng);
      discs.vy[i] = speed(rng);
    }
  RigidPolyline box;
  box.points = {{0.0, 12.0}, {0.0, 0.0}, {6.2, 0.0}, {6.2, 12.0}};
  DemParameters p;
  p.normal_stiffness = 1e7;
  p.tangential_stiffness = 2.0 / 7.0 * 1e7;
  p.dt = 2e-5;
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.air_drag = 0.1;
  return DemSystem(discs, {{0.5, 0.9, 0.6, 0.05}}, {box}, {{0.5, 0.9, 0.6, 0.0}}, p);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(dem_threads, TwoThreadsGiveTheBitsOfOne) {
  // Built only with OpenMP (tests/dem/CMakeLists.txt); without it there is one thread.
  ASSERT_TRUE(parallel_available());
  const int before = thread_count();
  set_thread_count(1);
  DemSystem one = column();
  for (int s = 0; s < 600; ++s) one.step();
  set_thread_count(2);
  ASSERT_EQ(thread_count(), 2);
  DemSystem two = column();
  for (int s = 0; s < 600; ++s) two.step();
  set_thread_count(before);

  // The discs have collided: many contacts, and more listed pairs than one chunk holds.
  ASSERT_GT(one.n_contacts(), 1000u);
  ASSERT_GT(one.listed_pairs(), 2 * 4096u);
  const Discs& a = one.discs();
  const Discs& b = two.discs();
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.y, b.y));
  EXPECT_TRUE(same_bits(a.vx, b.vx));
  EXPECT_TRUE(same_bits(a.vy, b.vy));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_TRUE(same_bits(a.theta, b.theta));
  const DemEnergy& ea = one.energy();
  const DemEnergy& eb = two.energy();
  for (auto field : {&DemEnergy::kinetic, &DemEnergy::potential, &DemEnergy::spring_normal,
                     &DemEnergy::spring_tangential, &DemEnergy::damping_normal,
                     &DemEnergy::damping_tangential, &DemEnergy::friction, &DemEnergy::rolling,
                     &DemEnergy::drag})
    EXPECT_EQ(std::memcmp(&(ea.*field), &(eb.*field), sizeof(double)), 0);
  EXPECT_EQ(one.n_contacts(), two.n_contacts());
  // And the physics held: the ledger closes.
  EXPECT_LT(one.relative_balance_error(), 0.02);
}

TEST(dem_threads, GridScanOnTwoThreadsListsThePairsOfOne) {
  // 30,000 discs in a dense random cloud (several scan chunks of CellGrid::kScanChunk), one
  // level (radii 1:2) and two levels (a few boulders 20 times the mean radius among them).
  ASSERT_TRUE(parallel_available());
  const int before = thread_count();
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> rad(0.05, 0.1), pos(0.0, 25.0);
  std::vector<double> x, y, r;
  for (int k = 0; k < 30000; ++k) {
    x.push_back(pos(gen));
    y.push_back(pos(gen));
    r.push_back(rad(gen));
  }
  for (bool boulders : {false, true}) {
    if (boulders)
      for (std::size_t k = 0; k < r.size(); k += 5000) r[k] = 1.5;
    CellGrid grid_one, grid_two;
    std::vector<DiscPair> one, two;
    set_thread_count(1);
    grid_one.find_pairs(x, y, r, 0.01, one);
    set_thread_count(2);
    grid_two.find_pairs(x, y, r, 0.01, two);
    // A second call on the reused grid (its chunk lists already hold the last call's pairs).
    grid_two.find_pairs(x, y, r, 0.01, two);
    set_thread_count(before);
    EXPECT_EQ(grid_one.large_count(), boulders ? 6u : 0u);
    ASSERT_GT(one.size(), 30000u);   // dense: more pairs than discs
    EXPECT_EQ(one, two) << (boulders ? "two levels" : "one level");
  }
}

}  // namespace
}  // namespace iw
