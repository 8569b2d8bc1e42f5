// Sleeping discs (DemParameters::sleep, docs/design.md "Sleeping discs"): a settled pile falls
// asleep and stays put with its ledger closed; a rock dropped onto the sleeping pile wakes it
// and ends where it ends without the rule; a checkpoint with sleeping discs resumes bitwise;
// with OpenMP, 1 and 2 threads give the same bits.
#include "core/dem/dem_system.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/sim/checkpoint.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace iw {
namespace {

constexpr double kDt = 2e-4;   // [s]: 0.17 of the critical step of the lightest pair

SleepParameters sleep_rule() {
  SleepParameters s;
  s.enabled = true;
  s.speed = 0.01;
  s.time = 0.05;
  s.wake_speed = 0.02;
  return s;
}

/// A hexagonal lattice `cols` wide and `rows` high of discs r in [0.045, 0.05] m (gaps of at
/// least 1 mm) in a box, dropping onto its floor under gravity; with a rock (r 0.15 m) at
/// height `rock_y` above the middle when rock_y > 0 (it is the last disc).
DemSystem pile(int cols, int rows, bool sleep, double rock_y = 0.0) {
  Discs discs;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.045, 0.05);
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col)
      discs.add_disc(0.06 + 0.101 * col + (row % 2) * 0.0505, 0.06 + 0.0875 * row, radius(rng),
                     2600.0, 1.0, 0);
  const double width = 0.101 * cols + 0.07;
  if (rock_y > 0.0) discs.add_disc(0.5 * width, rock_y, 0.15, 2600.0, 1.0, 0);
  RigidPolyline box;
  box.points = {{0.0, 20.0}, {0.0, 0.0}, {width, 0.0}, {width, 20.0}};
  DemParameters p;
  p.normal_stiffness = 1e7;
  p.tangential_stiffness = 2.0 / 7.0 * 1e7;
  p.dt = kDt;
  p.gravity = Eigen::Vector2d(0.0, -9.81);
  if (sleep) p.sleep = sleep_rule();
  return DemSystem(discs, {{0.5, 0.9, 0.6, 0.0}}, {box}, {{0.5, 0.9, 0.6, 0.0}}, p);
}

/// Mean height of the pile's top: the highest disc edge in each column 0.2 m wide, averaged
/// (the first `n` discs only, so that a rock is not counted).
double pile_top(const DemSystem& s, std::size_t n) {
  const Discs& d = s.discs();
  std::vector<double> top(12, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = std::min<std::size_t>(11, static_cast<std::size_t>(d.x[i] / 0.2));
    top[c] = std::max(top[c], d.y[i] + d.radius[i]);
  }
  double sum = 0.0;
  int used = 0;
  for (double t : top)
    if (t > 0.0) {
      sum += t;
      ++used;
    }
  return sum / used;
}

bool same_bits(const DiscArray<double>& a, const DiscArray<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(dem_sleep, SettledPileFallsAsleepStaysPutAndTheLedgerCloses) {
  // 20 x 12 discs drop, the lattice collapses and settles by ~1 s; by 1.4 s nearly all have
  // been still (< 1 cm/s) for 0.05 s. Reference: the same pile without the rule; the pile's top
  // within 5 mm (a tenth of a disc radius: the frozen discs stop the last creep of the pile).
  DemSystem with = pile(20, 12, true), without = pile(20, 12, false);
  for (int s = 0; s < 7000; ++s) {
    with.step();
    without.step();
  }
  const std::size_t n = with.discs().size();
  EXPECT_GT(with.sleeping_count(), n * 9 / 10);
  EXPECT_EQ(without.sleeping_count(), 0u);
  EXPECT_GT(with.energy().slept, 0.0);
  EXPECT_EQ(without.energy().slept, 0.0);
  EXPECT_NEAR(pile_top(with, n), pile_top(without, n), 5e-3);
  const auto effects = with.effects();
  EXPECT_NE(std::find(effects.begin(), effects.end(), "sleeping"), effects.end());
  const auto plain = without.effects();
  EXPECT_EQ(std::find(plain.begin(), plain.end(), "sleeping"), plain.end());

  // Asleep, the pile carries its weight: 0.2 s on, no sleeping disc has moved and none woke
  // (a wake's force fix-up that let a spurious impulse through would start a cascade).
  const DiscArray<double> x = with.discs().x, y = with.discs().y;
  const std::size_t asleep = with.sleeping_count();
  std::vector<std::size_t> sleepers;
  for (std::size_t i = 0; i < n; ++i)
    if (with.asleep(i)) sleepers.push_back(i);
  for (int s = 0; s < 1000; ++s) with.step();
  EXPECT_GE(with.sleeping_count(), asleep);
  for (std::size_t i : sleepers) {
    ASSERT_TRUE(with.asleep(i)) << "disc " << i << " woke";
    EXPECT_EQ(with.discs().x[i], x[i]);
    EXPECT_EQ(with.discs().y[i], y[i]);
  }
  // The ledger closes with `slept` in it, as tightly as without the rule.
  EXPECT_LT(with.relative_balance_error(), 0.01);
  EXPECT_LT(without.relative_balance_error(), 0.01);
}

TEST(dem_sleep, WokenPileStartsFromRestWithoutAKick) {
  // The settled, sleeping pile woken whole (set_sleep off): each disc starts from rest with the
  // force of its frozen contacts added back. Without them (the force of its awake contacts and
  // gravity alone) a disc gets the half kick of its weight and of the contacts that appear at
  // once in its first step. Reference: the speed of the fastest former sleeper after that
  // first step stays below half the wake speed v_w (0.02 m/s). Measured: 7.2e-3 m/s with the
  // frozen forces added back, 1.9e-2 m/s without them. (Later the pile relaxes, since discs
  // fell asleep at up to v_s while neighbours still moved: within 50 steps the fastest
  // reaches about v_w with or without the added forces, so that is no measure of the kick.)
  DemSystem s = pile(20, 12, true);
  for (int k = 0; k < 7000; ++k) s.step();
  const std::size_t n = s.discs().size();
  ASSERT_GT(s.sleeping_count(), n * 9 / 10);
  std::vector<std::size_t> sleepers;
  for (std::size_t i = 0; i < n; ++i)
    if (s.asleep(i)) sleepers.push_back(i);
  s.set_sleep(SleepParameters{});
  EXPECT_EQ(s.sleeping_count(), 0u);
  s.step();
  double fastest = 0.0;
  for (std::size_t i : sleepers)
    fastest = std::max(fastest, std::hypot(s.discs().vx[i], s.discs().vy[i]));
  std::printf("woken pile: fastest former sleeper after one step %.3e m/s\n", fastest);
  EXPECT_LT(fastest, 0.5 * sleep_rule().wake_speed);
}

TEST(dem_sleep, DriftingDiscSleepsWithItsEnergyBookedAndWakesForACollision) {
  // No gravity, no boundary: disc A drifts at 5 mm/s (below v_s = 1 cm/s) and falls asleep
  // after T_s; its kinetic energy goes to `slept`, so the ledger still closes (to round-off:
  // without the term the error would be 1). Disc B, as heavy, comes at 1 m/s along the line of
  // centres: A wakes before the contact and the collision is that of two free discs (A at rest):
  // A leaves at (1 + e_n) / 2 x 1 m/s = 0.75 m/s (e_n = 0.5); asleep A would stay put.
  Discs discs;
  discs.add_disc(0.0, 0.0, 0.05, 2600.0, 1.0, 0);
  discs.add_disc(-0.6, 0.0, 0.05, 2600.0, 1.0, 0);
  discs.vx[0] = 0.005;
  discs.vx[1] = 1.0;
  DemParameters p;
  p.normal_stiffness = 1e7;
  p.tangential_stiffness = 2.0 / 7.0 * 1e7;
  p.dt = kDt;
  p.sleep = sleep_rule();
  DemSystem s(discs, {{0.5, 0.9, 0.6, 0.0}}, {}, {}, p);
  for (int k = 0; k < 300; ++k) s.step();   // 0.06 s: A has been still for T_s = 0.05 s
  ASSERT_TRUE(s.asleep(0));
  EXPECT_FALSE(s.asleep(1));
  const double ke_a = 0.5 * s.discs().mass[0] * 0.005 * 0.005;
  EXPECT_NEAR(s.energy().slept, ke_a, 1e-12 * ke_a);
  EXPECT_LT(s.relative_balance_error(), 1e-9);
  for (int k = 0; k < 3000; ++k) s.step();  // B arrives at ~0.5 s
  EXPECT_FALSE(s.asleep(0));
  EXPECT_NEAR(s.discs().vx[0], 0.75, 0.01);
  EXPECT_NEAR(s.discs().vx[1], 0.25, 0.01);
  EXPECT_LT(s.relative_balance_error(), 0.01);   // the collision's own integration error
}

TEST(dem_sleep, RockDroppedOnSleepingPileWakesItAndEndsAsWithoutSleep) {
  // A 0.15 m rock falls ~4.8 m onto the 20 x 12 pile, arriving at ~1.0 s (the pile is mostly
  // asleep by then), at ~9.7 m/s. Reference: the same run without the rule. Tolerances: the rock's
  // deepest point and its final height within 0.03 m (0.6 disc radius), the pile's top within
  // 0.02 m; granular flow is chaotic, so the two runs agree only to the grain scale.
  const int cols = 20, rows = 12;
  DemSystem with = pile(cols, rows, true, 6.0), without = pile(cols, rows, false, 6.0);
  const std::size_t n = static_cast<std::size_t>(cols * rows), rock = n;
  std::size_t asleep_before = 0, fewest_during = n;
  double low_with = 1e9, low_without = 1e9;
  for (int s = 0; s < 12500; ++s) {
    with.step();
    without.step();
    if (s == 4750) asleep_before = with.sleeping_count();
    if (s > 4750) fewest_during = std::min(fewest_during, with.sleeping_count());
    low_with = std::min(low_with, with.discs().y[rock]);
    low_without = std::min(low_without, without.discs().y[rock]);
  }
  std::printf("rock lowest %.4f / %.4f m, final %.4f / %.4f m, pile top %.4f / %.4f m (with / "
              "without sleep); asleep before %zu, fewest after %zu of %zu\n",
              low_with, low_without, with.discs().y[rock], without.discs().y[rock],
              pile_top(with, n), pile_top(without, n), asleep_before, fewest_during, n);
  ASSERT_LT(with.discs().y[rock], 2.0);       // the rock has landed
  EXPECT_GT(asleep_before, n * 8 / 10);       // onto a sleeping pile
  EXPECT_LT(fewest_during, asleep_before / 2);   // and woke at least half of it
  EXPECT_NEAR(low_with, low_without, 0.03);
  EXPECT_NEAR(with.discs().y[rock], without.discs().y[rock], 0.03);
  EXPECT_NEAR(pile_top(with, n), pile_top(without, n), 0.02);
  EXPECT_LT(with.relative_balance_error(), 0.02);
  EXPECT_LT(without.relative_balance_error(), 0.02);
}

TEST(dem_sleep, CheckpointWithSleepingDiscsResumesBitwise) {
  // Stopped at 0.9 s (most discs asleep, some still settling), saved, restored into a system
  // built from the same scene, run on: the bits of the run that never stopped.
  DemSystem straight = pile(20, 12, true, 6.0), first = pile(20, 12, true, 6.0);
  for (int s = 0; s < 4500; ++s) first.step();
  ASSERT_GT(first.sleeping_count(), 0u);
  CheckpointWriter out;
  first.save_state(out);
  DemSystem resumed = pile(20, 12, true, 6.0);
  CheckpointReader in(out.take(), "memory");
  resumed.restore_state(in);
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(resumed.sleeping_count(), first.sleeping_count());
  for (int s = 0; s < 6000; ++s) straight.step();
  for (int s = 0; s < 1500; ++s) resumed.step();   // through the rock's impact
  const Discs& a = straight.discs();
  const Discs& b = resumed.discs();
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.y, b.y));
  EXPECT_TRUE(same_bits(a.vx, b.vx));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_EQ(straight.sleeping_count(), resumed.sleeping_count());
  EXPECT_EQ(std::memcmp(&straight.energy().slept, &resumed.energy().slept, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&straight.energy().kinetic, &resumed.energy().kinetic, sizeof(double)), 0);
}

TEST(dem_sleep, PileWokenRightAfterARestoreTakesTheForcesOfThePileNeverStopped) {
  // A sleeping pile saved, restored into a system built from the same scene, and woken whole
  // (set_sleep off) before any step: each waking disc adds the forces of its frozen contacts,
  // tangential springs included, so the restored pile must hold the saved springs in its list
  // at once. Reference: the same wake on the pile that was never stopped, the same bits.
  DemSystem first = pile(20, 12, true);
  for (int k = 0; k < 7000; ++k) first.step();
  ASSERT_GT(first.sleeping_count(), first.discs().size() * 9 / 10);
  CheckpointWriter out;
  first.save_state(out);
  DemSystem resumed = pile(20, 12, true);
  CheckpointReader in(out.take(), "memory");
  resumed.restore_state(in);
  first.set_sleep(SleepParameters{});
  resumed.set_sleep(SleepParameters{});
  const Discs& a = first.discs();
  const Discs& b = resumed.discs();
  EXPECT_TRUE(same_bits(a.fx, b.fx));
  EXPECT_TRUE(same_bits(a.fy, b.fy));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_EQ(first.n_contacts(), resumed.n_contacts());
}

TEST(dem_sleep, BadThresholdsAreRefused) {
  DemSystem s = pile(4, 4, false);
  SleepParameters bad = sleep_rule();
  bad.speed = -0.01;
  EXPECT_THROW(s.set_sleep(bad), InputError);
  bad = sleep_rule();
  bad.wake_speed = 0.5 * bad.speed;
  EXPECT_THROW(s.set_sleep(bad), InputError);
  bad = sleep_rule();
  bad.time = 0.0;
  EXPECT_THROW(s.set_sleep(bad), InputError);
}

#ifdef IW_TEST_SLEEP_THREADS
TEST(dem_sleep, TwoThreadsGiveTheBitsOfOne) {
  // 70 x 60 discs (more than one chunk of pairs and of discs: the threaded loops run), a loose
  // rule (still below 0.3 m/s for 50 ms) so that discs fall asleep and wake within 1200 steps.
  ASSERT_TRUE(parallel_available());
  const int before = thread_count();
  auto run = [](int threads) {
    set_thread_count(threads);
    DemSystem s = pile(70, 60, false);
    SleepParameters loose = sleep_rule();
    loose.speed = 0.3;
    loose.time = 0.05;
    loose.wake_speed = 0.4;
    s.set_sleep(loose);
    std::size_t most = 0;
    for (int k = 0; k < 1200; ++k) {
      s.step();
      most = std::max(most, s.sleeping_count());
    }
    return std::make_pair(std::move(s), most);
  };
  auto [one, most_one] = run(1);
  auto [two, most_two] = run(2);
  set_thread_count(before);
  ASSERT_GT(one.listed_pairs(), 2 * 4096u);
  EXPECT_GT(most_one, 0u);
  EXPECT_EQ(most_one, most_two);
  EXPECT_EQ(one.sleeping_count(), two.sleeping_count());
  EXPECT_TRUE(same_bits(one.discs().x, two.discs().x));
  EXPECT_TRUE(same_bits(one.discs().y, two.discs().y));
  EXPECT_TRUE(same_bits(one.discs().vx, two.discs().vx));
  EXPECT_TRUE(same_bits(one.discs().omega, two.discs().omega));
  EXPECT_EQ(std::memcmp(&one.energy().slept, &two.energy().slept, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&one.energy().spring_normal, &two.energy().spring_normal, sizeof(double)),
            0);
}
#endif

}  // namespace
}  // namespace iw
