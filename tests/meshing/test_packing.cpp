// Tests of pack_discs (meshing/packing.h): every packing is checked by brute force for overlaps
// (every pair, with the gap) and containment (centre inside, clearance to every edge), plus the
// counts, the solid fraction, the radius distributions, reproducibility and each input error.
#include "meshing/packing.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace iw {
namespace {

using Vec = Eigen::Vector2d;

std::vector<Vec> rectangle(double w, double h) { return {{0, 0}, {w, 0}, {w, h}, {0, h}}; }

PackingSpec uniform_spec(std::vector<Vec> polygon, double r_min, double r_max) {
  PackingSpec s;
  s.polygon = std::move(polygon);
  s.radius.r_min = r_min;
  s.radius.r_max = r_max;
  return s;
}

double segment_distance(const Vec& p, const Vec& a, const Vec& b) {
  const Vec d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

bool inside(const Vec& p, const std::vector<Vec>& poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec& a = poly[i];
    const Vec& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

double polygon_area(const std::vector<Vec>& poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec& p = poly[i];
    const Vec& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return std::abs(a) / 2;
}

// The whole contract of a packing, checked without any tolerance.
void expect_valid(const PackingSpec& spec, const PackingResult& r) {
  const int n = static_cast<int>(r.radii.size());
  ASSERT_EQ(r.centres.rows(), n);
  double disc_area = 0;
  int overlaps = 0, outside = 0;
  for (int i = 0; i < n; ++i) {
    const Vec c = r.centres.row(i).transpose();
    const double ri = r.radii[i];
    disc_area += std::numbers::pi * ri * ri;
    if (!inside(c, spec.polygon)) ++outside;
    for (size_t e = 0; e < spec.polygon.size(); ++e) {
      const double d =
          segment_distance(c, spec.polygon[e], spec.polygon[(e + 1) % spec.polygon.size()]);
      if (d < ri + spec.gap) ++outside;
    }
    for (int j = i + 1; j < n; ++j) {
      const double d = (r.centres.row(j) - r.centres.row(i)).norm();
      if (d < ri + r.radii[j] + spec.gap) ++overlaps;
    }
  }
  EXPECT_EQ(overlaps, 0);
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(r.polygon_area, polygon_area(spec.polygon), 1e-12 * r.polygon_area);
  EXPECT_NEAR(r.solid_fraction, disc_area / r.polygon_area, 1e-12);
  if (spec.radius.table_radius.empty()) {
    EXPECT_GE(r.radii.minCoeff(), spec.radius.r_min);
    EXPECT_LE(r.radii.maxCoeff(), spec.radius.r_max);
  } else {
    EXPECT_GE(r.radii.minCoeff(), spec.radius.table_radius.front());
    EXPECT_LE(r.radii.maxCoeff(), spec.radius.table_radius.back());
  }
}

std::string error_of(const PackingSpec& spec) {
  try {
    pack_discs(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(packing_fraction, uniform_rectangle_reaches_080) {
  PackingSpec s = uniform_spec(rectangle(4, 3), 0.05, 0.15);
  s.target_fraction = 0.80;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  EXPECT_GE(r.solid_fraction, 0.80);
  EXPECT_DOUBLE_EQ(r.polygon_area, 12.0);
}

TEST(packing_fraction, saturated_rectangle_reports_the_fraction_reached) {
  // 0.9 is out of reach for this distribution: the packing fills the polygon and says how far
  // it got.
  PackingSpec s = uniform_spec(rectangle(4, 3), 0.05, 0.15);
  s.target_fraction = 0.9;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  EXPECT_GE(r.solid_fraction, 0.80);
  EXPECT_LT(r.solid_fraction, 0.9);
}

TEST(packing_count, exact_count_with_the_distribution) {
  PackingSpec s = uniform_spec(rectangle(4, 3), 0.05, 0.15);
  s.count = 200;
  const PackingResult r = pack_discs(s);
  EXPECT_EQ(r.radii.size(), 200);
  expect_valid(s, r);
  // Uniform radii: the mean is (r_min + r_max) / 2 within a few standard errors.
  const double sigma = 0.1 / std::sqrt(12.0) / std::sqrt(200.0);
  EXPECT_NEAR(r.radii.mean(), 0.10, 4 * sigma);
}

TEST(packing_count, equal_discs) {
  PackingSpec s = uniform_spec(rectangle(2, 2), 0.1, 0.1);
  s.target_fraction = 0.9;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  EXPECT_GE(r.solid_fraction, 0.75);  // a hexagonal deposit cut by the walls
}

TEST(packing_count, gap_is_kept) {
  PackingSpec s = uniform_spec(rectangle(3, 2), 0.05, 0.12);
  s.gap = 0.01;
  s.count = 150;
  const PackingResult r = pack_discs(s);
  EXPECT_EQ(r.radii.size(), 150);
  expect_valid(s, r);
}

TEST(packing_count, too_many_discs_reports_how_many_fit) {
  PackingSpec s = uniform_spec(rectangle(1, 1), 0.1, 0.1);
  s.count = 100;
  const std::string m = error_of(s);
  EXPECT_NE(m.find("only "), std::string::npos) << m;
  EXPECT_NE(m.find(" of 100 discs fit"), std::string::npos) << m;
}

TEST(packing_shape, concave_l_shape) {
  PackingSpec s = uniform_spec({{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}}, 0.05, 0.15);
  s.target_fraction = 0.76;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  EXPECT_GE(r.solid_fraction, 0.76);
  // Discs reach into both arms.
  EXPECT_GT(r.centres.col(0).maxCoeff(), 2.5);
  EXPECT_GT(r.centres.col(1).maxCoeff(), 2.5);
}

TEST(packing_shape, triangle_clockwise) {
  PackingSpec s = uniform_spec({{0, 0}, {1.5, 2.5}, {3, 0}}, 0.05, 0.15);  // clockwise
  s.target_fraction = 0.76;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  EXPECT_GE(r.solid_fraction, 0.76);
  EXPECT_NEAR(r.polygon_area, 3.75, 1e-12);
}

TEST(packing_shape, tilted_source_zone_away_from_origin) {
  // A slope-shaped zone far from the origin, as real coordinates are.
  const Vec o(1000, 500);
  PackingSpec s = uniform_spec({o, o + Vec(4, -2), o + Vec(4, 0.5), o + Vec(0, 2)}, 0.04, 0.1);
  s.count = 300;
  const PackingResult r = pack_discs(s);
  EXPECT_EQ(r.radii.size(), 300);
  expect_valid(s, r);
}

TEST(packing_seed, same_seed_same_packing_other_seed_other_packing) {
  PackingSpec s = uniform_spec(rectangle(3, 2), 0.05, 0.15);
  s.count = 120;
  s.seed = 7;
  const PackingResult a = pack_discs(s);
  const PackingResult b = pack_discs(s);
  EXPECT_EQ(a.centres, b.centres);
  EXPECT_EQ(a.radii, b.radii);
  s.seed = 8;
  const PackingResult c = pack_discs(s);
  EXPECT_NE(a.radii, c.radii);
}

// Spatial order: the same discs, bit for bit, as the placement order, renumbered so that
// touching discs get nearby indices. Reference: in a strip 60 m wide the placement order fills
// it layer by layer, so a disc and its neighbour in the layer above are about one layer (some
// 400 discs) apart; in Morton order of cells most neighbours are within a block of cells. The
// median index distance of the touching pairs must drop at least tenfold. The default
// (automatic) keeps the placement order below kSpatialOrderMin discs.
TEST(packing_order, spatial_order_is_a_local_renumbering_of_the_placement) {
  PackingSpec s = uniform_spec(rectangle(60, 2), 0.05, 0.15);
  s.count = 2000;
  s.order = PackingOrder::placement;
  const PackingResult a = pack_discs(s);
  s.order = PackingOrder::spatial;
  const PackingResult b = pack_discs(s);
  expect_valid(s, b);
  s.order = PackingOrder::automatic;
  const PackingResult c = pack_discs(s);
  ASSERT_LT(s.count, kSpatialOrderMin);
  EXPECT_EQ(c.centres, a.centres);
  EXPECT_EQ(c.radii, a.radii);
  // A permutation: every disc of a appears once in b with the same centre and radius.
  auto sorted_rows = [](const PackingResult& r) {
    std::vector<std::array<double, 3>> v;
    for (Eigen::Index k = 0; k < r.radii.size(); ++k)
      v.push_back({r.centres(k, 0), r.centres(k, 1), r.radii(k)});
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted_rows(a), sorted_rows(b));
  EXPECT_NE(a.centres, b.centres);
  EXPECT_EQ(a.solid_fraction, b.solid_fraction);
  // Index distance of the touching pairs (gap below 1e-3 m).
  auto median_distance = [](const PackingResult& r) {
    std::vector<long> d;
    for (Eigen::Index i = 0; i < r.radii.size(); ++i)
      for (Eigen::Index j = i + 1; j < r.radii.size(); ++j)
        if ((r.centres.row(i) - r.centres.row(j)).norm() < r.radii(i) + r.radii(j) + 1e-3)
          d.push_back(static_cast<long>(j - i));
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
    return d[d.size() / 2];
  };
  const long da = median_distance(a), db = median_distance(b);
  EXPECT_GT(da, 100);
  EXPECT_LT(10 * db, da) << "placement " << da << ", spatial " << db;
}

TEST(packing_grading, table_is_respected) {
  PackingSpec s;
  s.polygon = rectangle(12, 8);
  s.radius.table_radius = {0.04, 0.06, 0.10, 0.16};
  s.radius.table_passing = {0.0, 0.3, 0.8, 1.0};
  s.count = 3000;
  const PackingResult r = pack_discs(s);
  ASSERT_EQ(r.radii.size(), 3000);
  expect_valid(s, r);
  for (size_t k = 0; k < s.radius.table_radius.size(); ++k) {
    const double passing =
        static_cast<double>((r.radii.array() <= s.radius.table_radius[k]).count()) / 3000;
    // The binomial standard deviation is at most 0.009 for 3000 discs.
    EXPECT_NEAR(passing, s.radius.table_passing[k], 0.03) << "at r = " << s.radius.table_radius[k];
  }
}

TEST(packing_grading, first_point_above_zero_is_a_share_of_the_smallest_size) {
  PackingSpec s;
  s.polygon = rectangle(6, 4);
  s.radius.table_radius = {0.05, 0.1};
  s.radius.table_passing = {0.5, 1.0};
  s.count = 1000;
  const PackingResult r = pack_discs(s);
  expect_valid(s, r);
  const double at_min = static_cast<double>((r.radii.array() == 0.05).count()) / 1000;
  EXPECT_NEAR(at_min, 0.5, 0.06);
}

TEST(packing_errors, polygon) {
  PackingSpec s = uniform_spec({{0, 0}, {1, 0}}, 0.05, 0.1);
  s.count = 10;
  EXPECT_NE(error_of(s).find("at least 3 vertices"), std::string::npos) << error_of(s);
  s.polygon = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_NE(error_of(s).find("zero area"), std::string::npos) << error_of(s);
  s.polygon = {{0, 0}, {3, 0}, {0, 2}, {1, 3}};  // bow-tie
  EXPECT_NE(error_of(s).find("self-intersecting"), std::string::npos) << error_of(s);
  s.polygon = {{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, -1}, {1, -1}, {1, 3}, {0, 3}};  // crossing
  EXPECT_NE(error_of(s).find("self-intersecting"), std::string::npos) << error_of(s);
  s.polygon = {{0, 0}, {1, 0}, {1, 0}, {0, 1}};
  EXPECT_NE(error_of(s).find("coincide"), std::string::npos) << error_of(s);
  s.polygon = {{0, 0}, {1, 0}, {1, NAN}};
  EXPECT_NE(error_of(s).find("not finite"), std::string::npos) << error_of(s);
}

TEST(packing_errors, radii) {
  PackingSpec s = uniform_spec(rectangle(2, 2), 0, 0.1);
  s.count = 10;
  EXPECT_NE(error_of(s).find("must be > 0"), std::string::npos) << error_of(s);
  s.radius.r_min = -0.1;
  EXPECT_NE(error_of(s).find("must be > 0"), std::string::npos) << error_of(s);
  s.radius.r_min = 0.2;
  EXPECT_NE(error_of(s).find("r_min must be <= r_max"), std::string::npos) << error_of(s);
  s.radius = {};
  EXPECT_NE(error_of(s).find("no radius distribution"), std::string::npos) << error_of(s);
  s.radius.r_min = 0.05;
  s.radius.r_max = 0.1;
  s.radius.table_radius = {0.05, 0.1};
  s.radius.table_passing = {0, 1};
  EXPECT_NE(error_of(s).find("not both"), std::string::npos) << error_of(s);
}

TEST(packing_errors, grading_table) {
  PackingSpec s;
  s.polygon = rectangle(2, 2);
  s.count = 10;
  auto with = [&](std::vector<double> r, std::vector<double> p) {
    s.radius.table_radius = std::move(r);
    s.radius.table_passing = std::move(p);
    return error_of(s);
  };
  EXPECT_NE(with({0.05, 0.1}, {0, 0.5, 1}).find("differ in length"), std::string::npos);
  EXPECT_NE(with({0.05}, {1}).find("at least 2 points"), std::string::npos);
  EXPECT_NE(with({0.1, 0.05}, {0, 1}).find("strictly ascending"), std::string::npos);
  EXPECT_NE(with({0.05, 0.1}, {0.6, 0.4}).find("passing must be ascending"), std::string::npos);
  EXPECT_NE(with({0.05, 0.1}, {0, 0.9}).find("must end at 1"), std::string::npos);
  EXPECT_NE(with({0.05, 0.1}, {0, 1.5}).find("must be in [0, 1]"), std::string::npos);
  EXPECT_NE(with({-0.05, 0.1}, {0, 1}).find("must be > 0"), std::string::npos);
}

TEST(packing_errors, count_and_target) {
  PackingSpec s = uniform_spec(rectangle(2, 2), 0.05, 0.1);
  EXPECT_NE(error_of(s).find("give count"), std::string::npos) << error_of(s);
  s.count = 10;
  s.target_fraction = 0.5;
  EXPECT_NE(error_of(s).find("not both"), std::string::npos) << error_of(s);
  s.count = 0;
  s.target_fraction = 0.95;
  EXPECT_NE(error_of(s).find("(0, 0.9]"), std::string::npos) << error_of(s);
  s.target_fraction = -0.1;
  EXPECT_NE(error_of(s).find("(0, 0.9]"), std::string::npos) << error_of(s);
  s.target_fraction = 0;
  s.count = -3;
  EXPECT_NE(error_of(s).find("count must be >= 0"), std::string::npos) << error_of(s);
  s.count = 10;
  s.gap = -0.01;
  EXPECT_NE(error_of(s).find("gap must be >= 0"), std::string::npos) << error_of(s);
}

TEST(packing_errors, disc_that_cannot_fit) {
  PackingSpec s = uniform_spec(rectangle(1, 0.5), 0.1, 0.3);
  s.count = 1;
  EXPECT_NE(error_of(s).find("does not fit"), std::string::npos) << error_of(s);
  // The gap counts: r = 0.24 fits a 0.5 m wide strip, not with 0.02 m of clearance each side.
  s.radius.r_min = s.radius.r_max = 0.24;
  EXPECT_EQ(error_of(s), "(no InputError)");
  s.gap = 0.02;
  EXPECT_NE(error_of(s).find("does not fit"), std::string::npos) << error_of(s);
}

}  // namespace
}  // namespace iw
