// The wind (plant/wind.hpp): seeded, reproducible turbulence with the Dryden variances; gusts
// as steps; the MIL-F-8785C low-altitude presets.
#include <gtest/gtest.h>

#include <vpflip/errors.hpp>
#include <vpflip/plant/wind.hpp>

#include <cmath>

using namespace vpflip;

TEST(NormalSource, TheSameSeedGivesTheSameDeviatesAndTheyAreStandardNormal) {
  plant::NormalSource a(7), b(7), c(8);
  double sum = 0, sum2 = 0;
  bool differs = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
}

TEST(DrydenTurbulence, SamplesHaveTheModelsVariancesAndCorrelationTime) {
  plant::DrydenConfig d;
  d.sigma = Vec3(1.0, 0.7, 0.5);
  d.length = Vec3(20.0, 20.0, 5.0);
  const double V = 5.0, dt = 0.05;
  plant::DrydenTurbulence gen(d, V, dt, 3);
  const int n = 400000;
  Vec3 var = Vec3::Zero();
  double lag1 = 0.0;
  Vec3 prev = gen.next();
  for (int k = 0; k < n; ++k) {
    const Vec3 y = gen.next();
    var += y.cwiseProduct(y);
    lag1 += y(0) * prev(0);
    prev = y;
  }
  var /= n;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(var(i), d.sigma(i) * d.sigma(i), 0.05 * d.sigma(i) * d.sigma(i)) << i;
  // u is first-order Gauss-Markov: correlation exp(-V dt / L) at one step
  EXPECT_NEAR(lag1 / n / var(0), std::exp(-V * dt / d.length(0)), 0.01);
}

TEST(WindField, GustsAreStepsAndTurbulenceIsAPureFunctionOfTime) {
  plant::WindConfig w;
  w.mean = Vec3(3.0, 0.0, 0.0);
  w.gust_count = 1;
  w.gusts[0] = plant::Gust{1.0, 0.5, Vec3(0.0, 2.0, 0.0)};
  const plant::WindField calm_gust(w, 3.0, 1e-3);
  EXPECT_EQ(calm_gust.velocity(0.99), Vec3(3.0, 0.0, 0.0));
  EXPECT_EQ(calm_gust.velocity(1.2), Vec3(3.0, 2.0, 0.0));
  EXPECT_EQ(calm_gust.velocity(1.5), Vec3(3.0, 0.0, 0.0));
  w.turbulence = plant::dryden_low_altitude(10.0, 7.7);
  const plant::WindField a(w, 3.0, 1e-3), b(w, 3.0, 1e-3);
  EXPECT_EQ(a.velocity(2.3456), b.velocity(2.3456));
  w.seed = 2;
  const plant::WindField c(w, 3.0, 1e-3);
  EXPECT_NE(a.velocity(2.3456), c.velocity(2.3456));
}

TEST(DrydenLowAltitude, FollowsMilF8785cAndRefusesAltitudesAbove1000Ft) {
  const auto d = plant::dryden_low_altitude(30.48, 10.0);  // h = 100 ft
  const double c = 0.177 + 0.000823 * 100.0;
  EXPECT_NEAR(d.length(2), 30.48, 1e-12);
  EXPECT_NEAR(d.length(0), 100.0 / std::pow(c, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(d.sigma(2), 1.0, 1e-15);
  EXPECT_NEAR(d.sigma(0), 1.0 / std::pow(c, 0.4), 1e-12);
  EXPECT_THROW(plant::dryden_low_altitude(400.0, 10.0), InvalidArgument);
  plant::WindConfig w;
  w.turbulence = d;  // no mean wind and no airspeed: Taylor's hypothesis has no V
  EXPECT_THROW(w.validate(), InvalidArgument);
}
