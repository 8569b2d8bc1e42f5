// `impactwall ensemble` without running a scene: the distributions (parsing, refusals, their
// moments), the seeding (by seed, sample and variable only), the nearest-rank percentile and the
// exact text round trip the MPI gather relies on.
#include "workflows/ensemble.h"
#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace iw {
namespace {

std::vector<double> draws(const EnsembleVariable& v, int n, std::uint64_t seed = 11) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(std::strtod(ensemble_value(v, seed, i, 0).c_str(), nullptr));
  return x;
}

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double stddev(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

TEST(Ensemble, BadDistributionsAreRefusedNamingTheArgument) {
  for (const char* bad :
       {"rocks.radius=uniform(3)", "dem.materials[0].mu=uniform(0.9,0.6)", "k=uniform(1,1)",
        "k=uniform(a,2)", "k=normal(1,0)", "k=normal(1,-2)", "k=normal(0,1,2,1)",
        "k=normal(0,1,2)", "k=integer(1.5,3)", "k=integer(4,3)", "k=choice()", "k=gauss(1,2)",
        "k=0.5", "uniform(1,2)", "=uniform(1,2)", "k=uniform(1,2", "k=uniform(1,2)+normal(0,1)",
        "k=uniform(1,,2)"}) {
    try {
      parse_ensemble_variable(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--vary ") + bad), std::string::npos)
          << e.what();
    }
  }
  // The message teaches the allowed forms.
  try {
    parse_ensemble_variable("k=gauss(1,2)");
  } catch (const InputError& e) {
    for (const char* form : {"uniform(a,b)", "normal(mu,sigma)", "integer(a,b)", "choice("})
      EXPECT_NE(std::string(e.what()).find(form), std::string::npos) << e.what();
  }
}

TEST(Ensemble, UniformHasItsMeanAndRange) {
  // 20000 draws of U(2, 4): mean 3 and standard deviation 2 / sqrt(12) = 0.5774; the standard
  // error of the mean is 0.0041, so 0.02 is about 5 of them.
  const auto x = draws(parse_ensemble_variable("k=uniform(2,4)"), 20000);
  EXPECT_NEAR(mean(x), 3.0, 0.02);
  EXPECT_NEAR(stddev(x), 2.0 / std::sqrt(12.0), 0.01);
  for (double v : x) {
    ASSERT_GE(v, 2.0);
    ASSERT_LT(v, 4.0);
  }
}

TEST(Ensemble, NormalHasItsMomentsAndTruncationHolds) {
  // N(10, 2): standard error of the mean 2 / sqrt(20000) = 0.014.
  const auto x = draws(parse_ensemble_variable("k=normal(10,2)"), 20000);
  EXPECT_NEAR(mean(x), 10.0, 0.07);
  EXPECT_NEAR(stddev(x), 2.0, 0.05);
  // Truncated to [9, 12]: every value inside; the mean of a normal truncated to [mu - s/2,
  // mu + s] is mu + s (phi(-0.5) - phi(1)) / (Phi(1) - Phi(-0.5)) = 10 + 2 * 0.2066 = 10.413.
  const auto t = draws(parse_ensemble_variable("k=normal(10,2,9,12)"), 20000);
  for (double v : t) {
    ASSERT_GE(v, 9.0);
    ASSERT_LE(v, 12.0);
  }
  EXPECT_NEAR(mean(t), 10.413, 0.02);
}

TEST(Ensemble, IntegerAndChoiceAreEquallyLikely) {
  std::map<std::string, int> seen;
  const EnsembleVariable v = parse_ensemble_variable("k=integer(1,4)");
  for (int i = 0; i < 8000; ++i) ++seen[ensemble_value(v, 5, i, 0)];
  ASSERT_EQ(seen.size(), 4u);   // 1 and 4 included
  for (const auto& [value, n] : seen) EXPECT_NEAR(n, 2000, 200) << value;   // 4.5 sigma
  seen.clear();
  const EnsembleVariable c = parse_ensemble_variable("k=choice([1, 2], [3, 4],\"x\")");
  for (int i = 0; i < 6000; ++i) ++seen[ensemble_value(c, 5, i, 0)];
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen.count("[1, 2]"), 1u);
  EXPECT_EQ(seen.count("\"x\""), 1u);
  for (const auto& [value, n] : seen) EXPECT_NEAR(n, 2000, 200) << value;
}

TEST(Ensemble, TemplateKeepsTheTextAroundTheCall) {
  const EnsembleVariable v = parse_ensemble_variable("dem.sources[0].radius=[0.05, uniform(0.1,0.2)]");
  EXPECT_EQ(v.key, "dem.sources[0].radius");
  const std::string s = ensemble_value(v, 1, 0, 0);
  ASSERT_EQ(s.rfind("[0.05, 0.1", 0), 0u) << s;
  EXPECT_EQ(s.back(), ']');
  // A float always reads as a TOML float, never an integer.
  const std::string f = ensemble_value(parse_ensemble_variable("k=uniform(1,1.0000001)"), 1, 0, 0);
  EXPECT_NE(f.find_first_of(".e"), std::string::npos) << f;
}

TEST(Ensemble, ValuesDependOnSeedSampleAndVariableOnly) {
  const EnsembleVariable v = parse_ensemble_variable("k=uniform(0,1)");
  // The same triple gives the same value whatever was drawn before or in what order.
  const std::string a = ensemble_value(v, 7, 3, 1);
  for (int i = 20; i >= 0; --i) ensemble_value(v, 7, i, 0);
  EXPECT_EQ(ensemble_value(v, 7, 3, 1), a);
  // Each part of the triple changes it.
  EXPECT_NE(ensemble_value(v, 8, 3, 1), a);
  EXPECT_NE(ensemble_value(v, 7, 4, 1), a);
  EXPECT_NE(ensemble_value(v, 7, 3, 0), a);
}

TEST(Ensemble, PercentileIsNearestRank) {
  // The nearest-rank examples of the definition: {15, 20, 35, 40, 50}: P30 = 20 (rank
  // ceil(1.5) = 2), P40 = 20 (rank 2), P50 = 35 (rank ceil(2.5) = 3), P100 = 50.
  const std::vector<double> v = {50, 15, 40, 20, 35};
  EXPECT_EQ(percentile_nearest_rank(v, 30), 20);
  EXPECT_EQ(percentile_nearest_rank(v, 40), 20);
  EXPECT_EQ(percentile_nearest_rank(v, 50), 35);
  EXPECT_EQ(percentile_nearest_rank(v, 100), 50);
  EXPECT_EQ(percentile_nearest_rank(v, 5), 15);
  // Rounded up, never to the nearest: P25 is rank ceil(1.25) = 2, P91 of 1..10 rank 10.
  EXPECT_EQ(percentile_nearest_rank(v, 25), 20);
  EXPECT_EQ(percentile_nearest_rank({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 91), 10);
  // 1..20: P95 is rank 19 exactly (p n / 100 = 19, not rounded up to 20); P99 rank 20.
  std::vector<double> w;
  for (int i = 20; i >= 1; --i) w.push_back(i);
  EXPECT_EQ(percentile_nearest_rank(w, 95), 19);
  EXPECT_EQ(percentile_nearest_rank(w, 99), 20);
  EXPECT_EQ(percentile_nearest_rank(w, 90), 18);
  EXPECT_TRUE(std::isnan(percentile_nearest_rank({}, 50)));
}

TEST(Ensemble, RecordsSurviveTheTextRoundTripExactly) {
  EnsembleSample s;
  s.index = 17;
  s.values = {"0.123456789", "[0.05, 0.1]"};
  s.status = "failed";
  s.message = "a \"quoted\" message";
  s.q = {0.1 + 0.2, 1.0 / 3.0, 1e-300, 123456789.123456789};
  s.tension_at_corner = true;
  s.base_width = 0.5;
  s.energy_error = 2.5e-3;
  s.steps = 123456;
  const auto back = ensemble_samples_from_text(ensemble_samples_to_text({s}));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].index, 17);
  EXPECT_EQ(back[0].values, s.values);
  EXPECT_EQ(back[0].status, s.status);
  EXPECT_EQ(back[0].message, s.message);
  ASSERT_EQ(back[0].q.size(), s.q.size());
  for (std::size_t k = 0; k < s.q.size(); ++k) EXPECT_EQ(back[0].q[k], s.q[k]);   // bit for bit
  EXPECT_TRUE(back[0].tension_at_corner);
  EXPECT_EQ(back[0].steps, 123456);
}

}  // namespace
}  // namespace iw

namespace iw {
namespace {

/// P(K <= k) for K ~ Bin(n, p), summing the terms down from P(K = n) = p^n by their ratio (a
/// reference independent of quantile_rank_interval's log-space pmf; for p near 1 the upper
/// terms are the large ones, so nothing underflows that matters).
double binomial_cdf(int n, double p, int k) {
  double above = 0.0, term = std::pow(p, n);   // P(K = n)
  for (int j = n; j > k; --j) {
    above += term;
    term *= static_cast<double>(j) / (n - j + 1) * (1.0 - p) / p;   // P(K = j - 1)
  }
  return 1.0 - above;
}

TEST(Ensemble, RankIntervalOfThe95thPercentileHoldsItsTailsAndIsTheTightest) {
  // Order statistics: X_(lo) <= x_p <= X_(hi) with each tail at most 2.5 %, and no rank one
  // step inward would keep that (the interval is the tightest of its kind).
  for (int n : {4, 20, 40, 59, 72, 100, 400}) {
    const RankInterval r = quantile_rank_interval(n, 0.95, 0.95);
    SCOPED_TRACE("n = " + std::to_string(n));
    if (r.lo >= 1) {
      EXPECT_LE(binomial_cdf(n, 0.95, r.lo - 1), 0.025 + 1e-12);   // P(K < lo)
      if (r.lo < n) {
        EXPECT_GT(binomial_cdf(n, 0.95, r.lo), 0.025);
      }
    }
    if (r.hi <= n) {
      EXPECT_LE(1.0 - binomial_cdf(n, 0.95, r.hi - 1), 0.025 + 1e-12);   // P(K >= hi)
      EXPECT_GT(1.0 - binomial_cdf(n, 0.95, r.hi - 2), 0.025);   // P(K >= hi - 1)
    }
    EXPECT_LT(r.lo, static_cast<int>(std::ceil(0.95 * n)) + 1);
    EXPECT_GE(r.coverage, 0.95 - 1e-12);
  }
  // The upper bound needs 0.95^n <= 0.025: n >= 72 (71 is not enough).
  EXPECT_EQ(quantile_rank_interval(71, 0.95, 0.95).hi, 72);
  EXPECT_EQ(quantile_rank_interval(72, 0.95, 0.95).hi, 72);
  EXPECT_EQ(quantile_rank_interval(4, 0.95, 0.95).lo, 3);
}

}  // namespace
}  // namespace iw
