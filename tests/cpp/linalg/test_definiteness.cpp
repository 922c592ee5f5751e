// Tests of the one validator of symmetric (semi)definite matrices (linalg/definiteness.hpp):
// rank-deficient PSD weights pass, indefinite and asymmetric ones fail with the value named,
// and the verdict does not depend on the scale of the matrix.
#include <vpflip/support/heap_counter.hpp>

#include <vpflip/errors.hpp>
#include <vpflip/linalg/definiteness.hpp>
#include <vpflip/types.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace vpflip {
namespace {

constexpr auto kPsd = Definiteness::kPositiveSemidefinite;
constexpr auto kPd = Definiteness::kPositiveDefinite;

Mat6 embedded_cct() {
  Vec6 c = Vec6::Zero();
  c(0) = 3.0;
  c(1) = 2.0;
  return c * c.transpose();  // rank 1, not diagonal
}

std::string message_of(const Mat6& M, Definiteness d) {
  try {
    require_symmetric_definite<6>("Q", M, d);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Definiteness, RankDeficientPsdMatricesAreSemidefiniteNotDefinite) {
  Eigen::Matrix<double, 2, 6> C;
  C << 1.0, -2.0, 0.5, 0.0, 3.0, 1.0,  //
      0.3, 0.7, -1.1, 2.0, 0.0, -0.4;
  const Mat6 paper = (Vec6() << 1, 1, 1, 0, 0, 0).finished().asDiagonal();
  for (const Mat6& M : {embedded_cct(), Mat6(C.transpose() * C), paper}) {
    const DefinitenessCheck c = check_symmetric_definite<6>(M);
    EXPECT_TRUE(c.finite);
    EXPECT_TRUE(c.symmetric);
    EXPECT_TRUE(c.satisfies(kPsd)) << "lambda_min " << c.lambda_min;
    EXPECT_FALSE(c.satisfies(kPd));
    EXPECT_NO_THROW(require_symmetric_definite<6>("Q", M, kPsd));
    EXPECT_THROW(require_symmetric_definite<6>("Q", M, kPd), InvalidArgument);
  }
  const DefinitenessCheck zero = check_symmetric_definite<6>(Mat6::Zero());
  EXPECT_TRUE(zero.satisfies(kPsd));  // e.g. F = 0: no final cost
  EXPECT_FALSE(zero.satisfies(kPd));
  EXPECT_TRUE(check_symmetric_definite<3>(Mat3(Vec3(1e-2, 1.0, 1e4).asDiagonal())).satisfies(kPd));
}

TEST(Definiteness, IndefiniteMatricesAreRejectedNamingTheSmallestEigenvalue) {
  Mat6 M = embedded_cct();
  M(5, 5) = -0.5;
  const DefinitenessCheck c = check_symmetric_definite<6>(M);
  EXPECT_TRUE(c.symmetric);
  EXPECT_FALSE(c.satisfies(kPsd));
  EXPECT_EQ(c.row, -1);
  EXPECT_EQ(c.col, -1);
  EXPECT_NEAR(c.value, -0.5, 1e-14);
  EXPECT_NEAR(c.lambda_min, -0.5, 1e-14);
  EXPECT_NEAR(c.lambda_max_abs, 13.0, 1e-13);  // |c|^2
  const std::string msg = message_of(M, kPsd);
  EXPECT_NE(msg.find("Q must be symmetric positive semi-definite, got smallest eigenvalue -0.5"),
            std::string::npos)
      << msg;
}

TEST(Definiteness, AsymmetricMatricesAreRejectedNamingTheEntryAndTheAsymmetry) {
  Mat6 M = Mat6::Identity();
  M(1, 4) = 0.25;  // M(4, 1) stays 0
  const DefinitenessCheck c = check_symmetric_definite<6>(M);
  EXPECT_FALSE(c.symmetric);
  EXPECT_FALSE(c.satisfies(kPsd));
  EXPECT_EQ(c.row, 1);
  EXPECT_EQ(c.col, 4);
  EXPECT_DOUBLE_EQ(c.value, 0.25);
  EXPECT_DOUBLE_EQ(c.asymmetry, 0.25);
  const std::string msg = message_of(M, kPd);
  EXPECT_NE(msg.find("Q must be symmetric positive definite, got an asymmetric matrix"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("0.25 at (1, 4)"), std::string::npos) << msg;
  // Asymmetry within the tolerance is accepted (relative to max |M|).
  M(1, 4) = 1e-12;
  EXPECT_TRUE(check_symmetric_definite<6>(M).satisfies(kPd));
}

TEST(Definiteness, NonFiniteEntriesAreNamed) {
  Mat6 M = Mat6::Identity();
  M(2, 3) = std::numeric_limits<double>::quiet_NaN();
  const DefinitenessCheck c = check_symmetric_definite<6>(M);
  EXPECT_FALSE(c.finite);
  EXPECT_FALSE(c.satisfies(kPsd));
  EXPECT_EQ(c.row, 2);
  EXPECT_EQ(c.col, 3);
  const std::string msg = message_of(M, kPsd);
  EXPECT_NE(msg.find("Q must be finite, got nan at (2, 3)"), std::string::npos) << msg;
}

TEST(Definiteness, TheVerdictDoesNotDependOnTheScale) {
  Mat6 indefinite = embedded_cct();
  indefinite(4, 4) = -1e-6;  // small, but far beyond rounding relative to 13
  Mat6 barely_asymmetric = Mat6::Identity();
  barely_asymmetric(0, 5) = 1e-6;
  Mat6 tiny_negative = embedded_cct();
  tiny_negative(3, 3) = -1e-13;  // rounding-sized relative to 13: still PSD
  const Mat6 cases[] = {embedded_cct(), indefinite, barely_asymmetric, tiny_negative,
                        Mat6::Identity()};
  for (const Mat6& M : cases) {
    const DefinitenessCheck c = check_symmetric_definite<6>(M);
    for (double scale : {1e-6, 1e6}) {
      const DefinitenessCheck s = check_symmetric_definite<6>(Mat6(scale * M));
      EXPECT_EQ(s.symmetric, c.symmetric) << scale;
      EXPECT_EQ(s.satisfies(kPsd), c.satisfies(kPsd)) << scale;
      EXPECT_EQ(s.satisfies(kPd), c.satisfies(kPd)) << scale;
    }
  }
  EXPECT_FALSE(check_symmetric_definite<6>(indefinite).satisfies(kPsd));
  EXPECT_FALSE(check_symmetric_definite<6>(barely_asymmetric).symmetric);
  EXPECT_TRUE(check_symmetric_definite<6>(tiny_negative).satisfies(kPsd));
}

TEST(Definiteness, TheCheckDoesNotAllocate) {
  const Mat6 M = embedded_cct();
  const Mat3 R = Mat3::Identity();
  int passed = 0;
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 100; ++k) {
    passed += check_symmetric_definite<6>(M).satisfies(kPsd);
    passed += check_symmetric_definite<3>(R).satisfies(kPd);
  }
  const std::size_t allocations = counter.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(passed, 200);
}

}  // namespace
}  // namespace vpflip
