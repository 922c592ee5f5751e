/// libFuzzer harness of the per-step CARE (riccati/care.hpp, CareSolver: 6 states, 3 inputs):
/// any A, B, Q, R. Contract: solve() never throws and returns kOk with a finite, symmetric X, a
/// relative residual within options.residual_tolerance and a stable closed loop A - B K, or a
/// failure status while X() and K() keep the last good (finite) solution.
/// Layout: a method byte, a shape byte (Q and R raw, or formed as C^T C and L L^T so that the
/// well-posed problems are reached too), A, B, Q (or C), R (or L); then the same problem again
/// with A perturbed by the rest of the input, which exercises the warm Newton-Kleinman path.
/// Then the dynamic-size solver (CareSolverDynamic): a size byte (n = 1 + b % 12 states,
/// m = 1 + (b / 12) % n inputs), a shape byte and A, B, Q (or C), R (or L) of those sizes.
#include "fuzz_input.hpp"

#include <vpflip/riccati/care.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace {

using vpflip::fuzz::Input;

template <class Solver, class MatA, class MatB>
void check(const Solver& solver, vpflip::CareStatus status, const MatA& A, const MatB& B) {
  VPFLIP_FUZZ_REQUIRE(status == solver.status());
  VPFLIP_FUZZ_REQUIRE(solver.X().allFinite());
  VPFLIP_FUZZ_REQUIRE(solver.K().allFinite());
  if (status != vpflip::CareStatus::kOk) return;
  const vpflip::CareReport& rep = solver.report();
  VPFLIP_FUZZ_REQUIRE(solver.has_solution());
  VPFLIP_FUZZ_REQUIRE(rep.residual <= solver.options().residual_tolerance);
  const Eigen::MatrixXd X = solver.X();
  VPFLIP_FUZZ_REQUIRE((X - X.transpose()).cwiseAbs().maxCoeff() <= 1e-8 * X.cwiseAbs().maxCoeff());
  // The closed loop, checked here with Eigen's own eigenvalues rather than the solver's test.
  const Eigen::MatrixXd Acl = A - B * solver.K();
  Eigen::EigenSolver<Eigen::MatrixXd> eig(Acl, false);
  if (eig.info() == Eigen::Success) {
    VPFLIP_FUZZ_REQUIRE(eig.eigenvalues().real().maxCoeff() < 0.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  vpflip::CareOptions options;
  const std::uint8_t method = in.byte();
  options.method = static_cast<vpflip::CareMethod>(method % 4);
  options.primary = (method & 4) ? vpflip::CareMethod::kSign : vpflip::CareMethod::kDoubling;
  const std::uint8_t shape = in.byte();
  const vpflip::Mat6 A = in.matrix<6, 6>();
  const vpflip::Mat63 B = in.matrix<6, 3>();
  const vpflip::Mat6 Qin = in.matrix<6, 6>();
  const vpflip::Mat3 Rin = in.matrix<3, 3>();
  const vpflip::Mat6 Q = (shape & 1) ? vpflip::Mat6(Qin.transpose() * Qin) : Qin;
  const vpflip::Mat3 R = (shape & 2) ? vpflip::Mat3(Rin * Rin.transpose()) : Rin;

  vpflip::CareSolver solver(options);  // the default options are in range: never throws
  check(solver, solver.solve(A, B, Q, R), A, B);

  vpflip::Mat6 A2 = A;
  for (int k = 0; k < 4 && !in.empty(); ++k) {
    const std::uint8_t entry = in.byte();
    A2(entry % 6, (entry / 6) % 6) += in.real();
  }
  check(solver, solver.solve(A2, B, Q, R), A2, B);

  // Any size.
  const std::uint8_t size_byte = in.byte();
  const int n = 1 + size_byte % vpflip::kCareMaxStates;
  const int m = 1 + (size_byte / vpflip::kCareMaxStates) % n;
  const std::uint8_t dshape = in.byte();
  const Eigen::MatrixXd Ad = in.dynamic(n, n), Bd = in.dynamic(n, m);
  const Eigen::MatrixXd Qd_in = in.dynamic(n, n), Rd_in = in.dynamic(m, m);
  const Eigen::MatrixXd Qd = (dshape & 1) ? Eigen::MatrixXd(Qd_in.transpose() * Qd_in) : Qd_in;
  const Eigen::MatrixXd Rd = (dshape & 2) ? Eigen::MatrixXd(Rd_in * Rd_in.transpose()) : Rd_in;
  vpflip::CareSolverDynamic dynamic(n, m, options);
  check(dynamic, dynamic.solve(Ad, Bd, Qd, Rd), Ad, Bd);
  return 0;
}
