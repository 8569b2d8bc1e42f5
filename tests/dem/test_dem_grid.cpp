// Tests of Discs (mass and inertia of a disc of thickness t) and of CellGrid, the Munjiza NBS
// contact search (Teixeira et al., section 3.1): the contact set must equal brute force exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/dem/cell_grid.h"
#include "core/dem/discs.h"
#include "core/error.h"

namespace iw {
namespace {

TEST(dem_discs, MassAndInertiaOfADiscOfThickness) {
  Discs d;
  const auto k = d.add_disc(1.0, 2.0, 0.1, 2600.0, 0.5, 3);
  ASSERT_EQ(k, 0u);
  ASSERT_EQ(d.size(), 1u);
  const double m = 2600.0 * std::numbers::pi * 0.01 * 0.5;
  EXPECT_DOUBLE_EQ(d.mass[0], m);
  EXPECT_DOUBLE_EQ(d.inertia[0], 0.5 * m * 0.01);
  EXPECT_EQ(d.material[0], 3);
  EXPECT_EQ(d.vx[0], 0.0);
  EXPECT_EQ(d.omega[0], 0.0);
  d.fx[0] = 1.0;
  d.torque[0] = 2.0;
  d.clear_forces();
  EXPECT_EQ(d.fx[0], 0.0);
  EXPECT_EQ(d.torque[0], 0.0);
}

TEST(dem_discs, RejectsNonPositiveSizes) {
  Discs d;
  EXPECT_THROW(d.add_disc(0, 0, 0.0, 2600, 1, 0), InputError);
  EXPECT_THROW(d.add_disc(0, 0, 0.1, -1, 1, 0), InputError);
  EXPECT_THROW(d.add_disc(0, 0, 0.1, 2600, std::nan(""), 0), InputError);
  EXPECT_THROW(d.add_disc(0, 0, 0.1, 2600, 1, -1), InputError);
  EXPECT_EQ(d.size(), 0u);
}

struct Cloud {
  std::vector<double> x, y, r;
};

// n discs with radii uniform in [rmin, ratio rmin] and centres uniform in a square chosen so that
// the discs' area is `fraction` of it (fraction > 0.6 means many overlaps).
Cloud random_cloud(unsigned seed, std::size_t n, double ratio, double fraction) {
  std::mt19937_64 gen(seed);
  const double rmin = 0.05;
  std::uniform_real_distribution<double> rad(rmin, ratio * rmin);
  Cloud c;
  double area = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    c.r.push_back(rad(gen));
    area += std::numbers::pi * c.r.back() * c.r.back();
  }
  const double side = std::sqrt(area / fraction);
  std::uniform_real_distribution<double> pos(-0.3 * side, 0.7 * side);
  for (std::size_t k = 0; k < n; ++k) {
    c.x.push_back(pos(gen));
    c.y.push_back(pos(gen));
  }
  return c;
}

std::vector<DiscPair> brute_force(const Cloud& c, double margin) {
  std::vector<DiscPair> out;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    for (std::size_t j = i + 1; j < c.x.size(); ++j) {
      const double dx = c.x[j] - c.x[i];
      const double dy = c.y[j] - c.y[i];
      const double reach = c.r[i] + c.r[j] + margin;
      if (dx * dx + dy * dy < reach * reach) {
        out.push_back({i, j});
      }
    }
  }
  return out;  // already sorted by (i, j)
}

TEST(dem_cell_grid, EqualsBruteForceOnRandomClouds) {
  CellGrid grid;
  std::vector<DiscPair> pairs;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    for (double fraction : {0.9, 0.5, 0.05}) {
      for (double margin : {0.0, 0.02}) {
        const Cloud c = random_cloud(seed, 1000, 3.0, fraction);
        grid.find_pairs(c.x, c.y, c.r, margin, pairs);
        const auto expected = brute_force(c, margin);
        if (fraction > 0.4) {
          ASSERT_GT(expected.size(), 100u);  // the dense case really is dense
        }
        EXPECT_EQ(pairs, expected) << "seed " << seed << " fraction " << fraction << " margin "
                                   << margin;
        EXPECT_LE(grid.cells_x() * grid.cells_y(), 4000u);
        EXPECT_GE(grid.cell_size(), 2.0 * *std::max_element(c.r.begin(), c.r.end()) + margin);
      }
    }
  }
}

// Size contrast 1:50 (boulders among gravel): the two-level grid (cells sized on the small discs,
// large discs querying the cells they cover, large-large through a grid of their own) finds
// exactly the brute-force set, with cells sized on the small discs, for one boulder, for a
// few, and for boulders crowded together, placed inside the gravel and at its edge.
TEST(dem_cell_grid, SizeContrastTwoLevelsEqualsBruteForce) {
  CellGrid grid;
  std::vector<DiscPair> pairs;
  for (unsigned seed : {1u, 2u, 3u}) {
    for (std::size_t boulders : {1u, 7u, 40u}) {
      for (double spread : {1.0, 0.3}) {
        Cloud c = random_cloud(seed, 3000, 1.5, 0.7);   // gravel, r in [0.05, 0.075] m
        std::mt19937_64 gen(100 + seed);
        const double side = *std::max_element(c.x.begin(), c.x.end()) -
                            *std::min_element(c.x.begin(), c.x.end());
        std::uniform_real_distribution<double> pos(-0.3 * side, (-0.3 + spread) * side);
        std::uniform_real_distribution<double> rad(1.5, 2.5);   // 30-50 times the gravel
        for (std::size_t b = 0; b < boulders; ++b) {
          // Inserted among the gravel's indices, so that index order and size do not agree.
          const std::size_t at = (b * 977) % c.x.size();
          c.x.insert(c.x.begin() + static_cast<std::ptrdiff_t>(at), pos(gen));
          c.y.insert(c.y.begin() + static_cast<std::ptrdiff_t>(at), pos(gen));
          c.r.insert(c.r.begin() + static_cast<std::ptrdiff_t>(at), rad(gen));
        }
        for (double margin : {0.0, 0.01}) {
          grid.find_pairs(c.x, c.y, c.r, margin, pairs);
          const auto expected = brute_force(c, margin);
          EXPECT_EQ(grid.large_count(), boulders);
          EXPECT_LT(grid.cell_size(), 0.5) << "the cells should be sized on the gravel";
          EXPECT_EQ(pairs, expected) << "seed " << seed << " boulders " << boulders
                                     << " spread " << spread << " margin " << margin;
        }
      }
    }
  }
  // No contrast: one level.
  const Cloud even = random_cloud(9, 500, 3.0, 0.5);
  grid.find_pairs(even.x, even.y, even.r, 0.0, pairs);
  EXPECT_EQ(grid.large_count(), 0u);
  EXPECT_EQ(pairs, brute_force(even, 0.0));
}

TEST(dem_cell_grid, ReusedGridAndShuffledIndices) {
  // One grid serves clouds of decreasing and increasing size (its work arrays are kept), and the
  // pairs stay sorted by (i, j) whatever the relation between index and position: here the
  // discs are numbered from the top of the cloud down, and at random.
  CellGrid grid;
  std::vector<DiscPair> pairs;
  for (std::size_t n : {3000u, 200u, 5u, 2000u}) {
    Cloud c = random_cloud(11 + static_cast<unsigned>(n), n, 3.0, 0.8);
    std::vector<std::size_t> order(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return c.y[a] > c.y[b]; });
    for (int shuffled = 0; shuffled < 2; ++shuffled) {
      if (shuffled) std::shuffle(order.begin(), order.end(), std::mt19937_64(n));
      Cloud p;
      for (std::size_t k : order) {
        p.x.push_back(c.x[k]);
        p.y.push_back(c.y[k]);
        p.r.push_back(c.r[k]);
      }
      grid.find_pairs(p.x, p.y, p.r, 0.01, pairs);
      EXPECT_EQ(pairs, brute_force(p, 0.01)) << "n " << n << " shuffled " << shuffled;
    }
  }
}

TEST(dem_cell_grid, HugeSparseBoxCapsTheCellCount) {
  // 1000 discs of radius ~0.1 m spread over 1e6 m, with 50 touching pairs planted: without the
  // cap the grid would need ~2.5e13 cells.
  Cloud c = random_cloud(7, 900, 3.0, 1e-12);
  for (std::size_t k = 0; k < 50; ++k) {
    c.x.push_back(c.x[k] + 0.9 * (c.r[k] + 0.1));
    c.y.push_back(c.y[k]);
    c.r.push_back(0.1);
  }
  CellGrid grid;
  std::vector<DiscPair> pairs;
  grid.find_pairs(c.x, c.y, c.r, 0.0, pairs);
  EXPECT_LE(grid.cells_x() * grid.cells_y(), 4 * c.x.size());
  const auto expected = brute_force(c, 0.0);
  EXPECT_GE(expected.size(), 50u);
  EXPECT_EQ(pairs, expected);
}

TEST(dem_cell_grid, DegenerateInputs) {
  CellGrid grid;
  std::vector<DiscPair> pairs{{0, 1}};
  const std::vector<double> none;
  grid.find_pairs(none, none, none, 0.0, pairs);
  EXPECT_TRUE(pairs.empty());
  // All centres on one line (zero-height box) and two coincident discs.
  const std::vector<double> x{0.0, 0.15, 0.3, 0.3};
  const std::vector<double> y{0.0, 0.0, 0.0, 0.0};
  const std::vector<double> r{0.1, 0.1, 0.1, 0.1};
  grid.find_pairs(x, y, r, 0.0, pairs);
  const std::vector<DiscPair> expected{{0, 1}, {1, 2}, {1, 3}, {2, 3}};
  EXPECT_EQ(pairs, expected);
  const std::vector<double> short_y{0.0};
  EXPECT_THROW(grid.find_pairs(x, short_y, r, 0.0, pairs), std::invalid_argument);
}

}  // namespace
}  // namespace iw
