// Tests of the Hermite table (hermite_table.hpp): the interpolant a flight computer evaluates its
// schedules and references with, over storage it holds.
#include <vpflip/hermite_table.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace vpflip {
namespace {

// y(t) = a + b t + c t^2 + d t^3 per column: cubic Hermite with exact slopes reproduces a cubic.
template <class S>
struct CubicTable {
  std::vector<S> times, values, slopes;
  static constexpr int kWidth = 2;
  static double y(int col, double t) { return col == 0 ? 1.0 - 2.0 * t + 0.5 * t * t * t : 3.0 * t * t - t * t * t; }
  static double dy(int col, double t) { return col == 0 ? -2.0 + 1.5 * t * t : 6.0 * t - 3.0 * t * t; }
  explicit CubicTable(const std::vector<double>& knots) {
    for (double t : knots) {
      times.push_back(S(t));
      for (int c = 0; c < kWidth; ++c) {
        values.push_back(S(y(c, t)));
        slopes.push_back(S(dy(c, t)));
      }
    }
  }
  HermiteTableT<S> view() const { return {times.data(), values.data(), slopes.data(), times.size(), kWidth}; }
};

const std::vector<double> kKnots = {0.0, 0.3, 0.35, 1.0, 1.7, 2.0};  // non-uniform

template <class S>
void reproduces_a_cubic(double tol) {
  const CubicTable<S> table(kKnots);
  const HermiteTableT<S> h = table.view();
  ASSERT_TRUE(h.check("cubic").ok());
  for (int k = 0; k <= 200; ++k) {
    const double t = 2.0 * k / 200.0;
    S y[2], dy[2];
    ASSERT_TRUE(h.try_evaluate(S(t), y, dy)) << t;
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(double(y[c]), CubicTable<S>::y(c, t), tol) << "column " << c << " at t = " << t;
      EXPECT_NEAR(double(dy[c]), CubicTable<S>::dy(c, t), 10 * tol) << "column " << c << " at t = " << t;
    }
  }
}

TEST(HermiteTable, ReproducesACubicWithExactSlopesInDouble) { reproduces_a_cubic<double>(1e-13); }
TEST(HermiteTable, ReproducesACubicWithExactSlopesInFloat) { reproduces_a_cubic<float>(2e-6); }

TEST(HermiteTable, AcceptsTimesJustOutsideItsHorizonAndRefusesFurther) {
  const CubicTable<double> table(kKnots);
  const HermiteTableT<double> h = table.view();
  double y[2] = {-1.0, -1.0};
  ASSERT_TRUE(h.try_evaluate(2.0 + 1e-10, y));  // a fixed-step clock's round-off: clamped to t_f
  EXPECT_DOUBLE_EQ(y[0], CubicTable<double>::y(0, 2.0));
  y[0] = -1.0;
  EXPECT_FALSE(h.try_evaluate(2.0 + 1e-6, y));
  EXPECT_FALSE(h.try_evaluate(-1e-6, y));
  EXPECT_FALSE(h.try_evaluate(std::numeric_limits<double>::quiet_NaN(), y));
  EXPECT_EQ(y[0], -1.0);  // nothing written on a refusal
  // Float's clock is coarser: k * dt in float is off by a few float ulps of t.
  const CubicTable<float> tf(kKnots);
  float yf[2];
  EXPECT_TRUE(tf.view().try_evaluate(2.0f + 4 * std::numeric_limits<float>::epsilon(), yf));
  EXPECT_FALSE(tf.view().try_evaluate(2.0f + 1e-4f, yf));
}

TEST(HermiteTable, CheckNamesWhatItRefuses) {
  CubicTable<double> table(kKnots);
  HermiteTableT<double> h = table.view();
  h.slopes = nullptr;
  EXPECT_STREQ(h.check("table").value_text, "a null pointer");
  h = table.view();
  h.n = 1;
  EXPECT_STREQ(h.check("table").requirement, "needs at least 2 knots");
  h = table.view();
  h.width = 0;
  EXPECT_STREQ(h.check("table").requirement, "needs at least 1 value per knot");
  table.times[3] = table.times[2];
  ConfigError e = table.view().check("table");
  EXPECT_STREQ(e.quantity, "table");
  EXPECT_STREQ(e.requirement, "times [s] must increase strictly");
  EXPECT_EQ(e.value, table.times[2]);
  table = CubicTable<double>(kKnots);
  table.values[5] = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(table.view().check("table").requirement, "values must be finite");
  table = CubicTable<double>(kKnots);
  table.slopes[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(table.view().check("table").requirement, "slopes must be finite");
}

}  // namespace
}  // namespace vpflip
