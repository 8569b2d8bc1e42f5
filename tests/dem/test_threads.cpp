// The DEM engine on threads gives the same numbers, bit for bit, as on one thread: a collapsing
// column of 6,000 discs (more than one chunk of pairs and of discs, so the chunked loops, the
// per-disc gather, the joined histories and sums and the wall candidate search all run split)
// with friction, rolling resistance and air drag, stepped 600 times on 1 and on 2 threads; the
// same column cut by a domain edge (discs leave, in the first step and later) with the sleep
// rule on (discs fall asleep and wake), which runs the threaded drift pass's escape and
// list-age checks and its sleeping branch. And the NBS grid's threaded scan finds the same
// pairs, in the same order, as its serial scan.
#include "core/contact/boundary_contact.h"
#include "core/dem/cell_grid.h"
#include "core/dem/dem_system.h"
#include "core/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace iw {
namespace {

DemSystem column(bool leave_and_sleep = false) {
  // A hexagonal lattice 60 discs wide, radii 0.045-0.05 m at spacing 0.101 m, over a floor
  // between two walls, the discs thrown at up to 2 m/s each way: they collide at once.
  Discs discs;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.045, 0.05), speed(-2.0, 2.0);
  for (int row = 0; row < 100; ++row)
    for (int col = 0; col < 60; ++col) {
      const std::size_t i = discs.add_disc(0.06 + 0.101 * col + (row % 2) * 0.0505,
                                           0.06 + 0.0875 * row, radius(rng), 2600.0, 1.0, 0);
      // With leave_and_sleep the lower half moves slowly (it falls asleep), the upper half is
      // thrown into it (and wakes it).
      const double scale = leave_and_sleep && row < 50 ? 0.05 : 1.0;
      discs.vx[i] = scale * speed(rng);
      discs.vy[i] = scale * speed(rng);
    }
  RigidPolyline box;
  box.points = {{0.0, 12.0}, {0.0, 0.0}, {6.2, 0.0}, {6.2, 12.0}};
  DemParameters p;
  p.normal_stiffness = 1e7;
  p.tangential_stiffness = 2.0 / 7.0 * 1e7;
  p.dt = 2e-5;
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  p.air_drag = 0.1;
  if (leave_and_sleep) {
    // The left edge of the domain runs through the third column of the lattice; no gravity,
    // and a slow disc sleeps after 1 ms still.
    p.gravity.reset();
    p.domain = {0.25, -1.0, 7.0, 13.0};
    p.sleep.enabled = true;
    p.sleep.speed = 0.3;
    p.sleep.wake_speed = 0.6;
    p.sleep.time = 0.001;
  }
  return DemSystem(discs, {{0.5, 0.9, 0.6, 0.05}}, {box}, {{0.5, 0.9, 0.6, 0.0}}, p);
}

bool same_bits(const DiscArray<double>& a, const DiscArray<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The Verlet list served: the engine holds exactly the contacts a fresh search finds at the
// final positions (disc pairs closer than r_i + r_j, discs overlapping the box), so no pair was
// missed by a list kept too long.
void expect_list_served(const DemSystem& sys) {
  const Discs& a = sys.discs();
  std::vector<DiscPair> touching;
  CellGrid grid;
  grid.find_pairs(a.x, a.y, a.radius, 0.0, touching);
  std::size_t walls = 0;
  RigidPolyline box;
  box.points = {{0.0, 12.0}, {0.0, 0.0}, {6.2, 0.0}, {6.2, 12.0}};
  std::vector<BoundaryContact> found;
  for (std::size_t i = 0; i < a.size(); ++i) {
    found.clear();
    polyline_contacts(box, {a.x[i], a.y[i]}, a.radius[i], found);
    walls += found.size();
  }
  EXPECT_GT(touching.size(), 1000u);
  EXPECT_EQ(sys.n_contacts(), touching.size() + walls);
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
  // And the physics held: the ledger closes, the list served.
  EXPECT_LT(one.relative_balance_error(), 0.02);
  expect_list_served(one);
}

TEST(dem_threads, LeavingAndSleepingDiscsOnTwoThreadsGiveTheBitsOfOne) {
  ASSERT_TRUE(parallel_available());
  const int before = thread_count();
  set_thread_count(1);
  DemSystem one = column(true);
  std::size_t slept_one = 0;
  for (int s = 0; s < 400; ++s) {
    one.step();
    slept_one = std::max(slept_one, one.sleeping_count());
  }
  set_thread_count(2);
  DemSystem two = column(true);
  for (int s = 0; s < 400; ++s) two.step();
  set_thread_count(before);

  // Discs left at the first step (the two columns outside) and later (thrown across the edge);
  // some fell asleep; still more than one chunk of discs, so the drift pass ran on threads.
  EXPECT_GT(one.removed_count(), 200);
  ASSERT_GT(one.discs().size(), 4096u);
  EXPECT_GT(slept_one, 100u);
  EXPECT_LT(one.sleeping_count(), slept_one);   // some woke
  EXPECT_EQ(one.removed_count(), two.removed_count());
  EXPECT_EQ(one.neighbour_rebuilds(), two.neighbour_rebuilds());
  EXPECT_EQ(one.sleeping_count(), two.sleeping_count());
  const Discs& a = one.discs();
  const Discs& b = two.discs();
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.y, b.y));
  EXPECT_TRUE(same_bits(a.vx, b.vx));
  EXPECT_TRUE(same_bits(a.vy, b.vy));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_TRUE(same_bits(a.fx, b.fx));
  EXPECT_EQ(std::memcmp(&one.energy(), &two.energy(), sizeof(DemEnergy)), 0);
  EXPECT_LT(one.relative_balance_error(), 0.02);
  expect_list_served(one);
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
