#pragma once
/// @file model/paper_so3.hpp
/// Eq. 7 exactly as printed: the Euler dynamics of eq. 6 for xi2, xi2dot, but the thrust acts
/// along the third column of a separately integrated R, with Rdot = R hat(xi2dot).
/// For S = float and double (PaperSO3ModelT<S>, instantiated in paper_so3.cpp); the plain names
/// are the double ones. try_rhs never throws; rhs (throwing) exists only with exceptions.

#include <vpflip/detail/exceptions.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// State of the paper's SO(3) model (eq. 7): the 12 states of eq. 5 plus R (body to inertial).
template <class S>
struct SO3ModelStateT {
  StateT<S> x = StateT<S>::Zero();
  Mat3T<S> R = Mat3T<S>::Identity();
};
using SO3ModelState = SO3ModelStateT<double>;

/// Eq. 7 exactly as printed: the Euler dynamics of eq. 6 for xi2, xi2dot, but the thrust
/// acts along R's third column and R is integrated by Rdot = R hat(xi2dot) (eq. 2 with the
/// hat of Euler rates shown after it). The paper prints xi1 in the first block; xi1dot is meant
/// (reading "eq7_first_block", docs/readings.md).
template <class S>
class PaperSO3ModelT {
 public:
  using Scalar = S;
  using ModelState = SO3ModelStateT<S>;
  explicit PaperSO3ModelT(const QuadrotorParams& params);
  /// xdot (and Rdot = R hat(xi2dot)), never throwing: false (NaN) when x, R or u is not
  /// finite or J(xi2) is singular.
  bool try_rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot, Mat3T<S>& Rdot) const noexcept;
  /// xdot alone: for integrators that advance R from the rate themselves (plant/paper_eq7.hpp).
  bool try_rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot) const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// As try_rhs; throws InvalidArgument naming the non-finite input or the singular J(xi2).
  void rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot, Mat3T<S>& Rdot) const;
  void rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot) const;
#endif
  bool valid() const noexcept { return euler_.valid(); }
  const QuadrotorParams& params() const { return euler_.params(); }

 private:
  EulerModelT<S> euler_;
};
using PaperSO3Model = PaperSO3ModelT<double>;

extern template class PaperSO3ModelT<float>;
extern template class PaperSO3ModelT<double>;

}  // namespace vpflip
