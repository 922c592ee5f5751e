// Tests of the rounded, owning Hermite table (hermite_table_store.hpp).
#include <vpflip/errors.hpp>
#include <vpflip/hermite_table_store.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace vpflip {
namespace {

// y = t on knots that crowd towards t_f = 3 s closer than float resolves (2.4e-7 s there), as
// the backward sweep's first steps do.
struct Crowded {
  std::vector<double> times = {0.0, 1.0, 2.0, 3.0 - 1e-6, 3.0 - 1e-8, 3.0 - 1e-9, 3.0};
  std::vector<double> values = times, slopes = std::vector<double>(times.size(), 1.0);
  HermiteTableT<double> view() const { return {times.data(), values.data(), slopes.data(), times.size(), 1}; }
};

TEST(HermiteTableStore, DropsKnotsThatCollideInFloatAndKeepsTheFinalOne) {
  const Crowded c;
  const HermiteTableStore<float> store(c.view(), "crowded");
  ASSERT_TRUE(store.view().check("crowded").ok());
  EXPECT_EQ(store.dropped(), 2u);  // 3 - 1e-8 and 3 - 1e-9 round to 3.0f with t_f
  EXPECT_EQ(store.times().back(), 3.0f);
  EXPECT_EQ(store.values().back(), 3.0f);
  EXPECT_EQ(store.times()[3], float(3.0 - 1e-6));
  float y = 0.0f;
  ASSERT_TRUE(store.view().try_evaluate(2.5f, &y));
  EXPECT_NEAR(y, 2.5f, 1e-6f);
  // In double nothing collides.
  EXPECT_EQ(HermiteTableStore<double>(c.view(), "crowded").dropped(), 0u);
}

TEST(HermiteTableStore, RefusesABadTableAndOneThatCollapses) {
  Crowded c;
  c.values[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(HermiteTableStore<float>(c.view(), "crowded"), InvalidArgument);
  const std::vector<double> t = {1.0, 1.0 + 1e-12}, v = {0.0, 0.0};
  EXPECT_THROW(HermiteTableStore<float>(HermiteTableT<double>{t.data(), v.data(), v.data(), 2, 1}, "tiny"),
               InvalidArgument);
}

}  // namespace
}  // namespace vpflip
