#pragma once
/// @file riccati/gain_schedule.hpp
/// The result of the backward DRE sweep (riccati/dre.hpp): K(t), s(t) of eqs. 48-49 stored at the
/// solver's steps with their right-hand sides, and evaluated in between by cubic Hermite
/// interpolation with those exact derivatives (O(h^4) on the solver's own steps,
/// allocation-free). Eigen only: the class needs no SUNDIALS, so a flight build can evaluate a
/// schedule computed elsewhere. Only riccati_sweep() fills one.

#include <vpflip/hermite_table.hpp>
#include <vpflip/riccati/dre_types.hpp>
#include <vpflip/types.hpp>

#include <cstddef>
#include <vector>

namespace vpflip {

class DreProblem;
struct DreOptions;

/// K(t), s(t) on [t_initial, t_final], stored at the solver's steps and interpolated.
class GainSchedule {
 public:
  /// K(t) [6x6] and s(t) [6] by cubic Hermite with the stored (Kdot, sdot).
  /// @param t [s] in [t_initial, t_final] (detail::time_tolerance); InvalidArgument outside.
  /// Allocation-free.
  void evaluate(double t, Mat6& K, Vec6& s) const;

  /// The stored points as a Hermite table: times, then per point K's 21 upper-triangle entries
  /// (row by row: (0,0), (0,1), ..., (0,5), (1,1), ...) and s's 6, with their derivatives as
  /// slopes (width kDrePackedDim = 27). Valid while this schedule lives: what a flight
  /// computer's tracker evaluates (control/sddre_tracker_view.hpp).
  HermiteTableT<double> table() const noexcept;

  double t_initial() const { return times_.front(); }  ///< [s]
  double t_final() const { return times_.back(); }     ///< [s]
  std::size_t size() const { return times_.size(); }   ///< stored points (steps + 1)
  const std::vector<double>& times() const { return times_; }  ///< ascending [s]
  double time(std::size_t k) const { return times_.at(k); }
  Mat6 K(std::size_t k) const;  ///< K at stored point k
  Vec6 s(std::size_t k) const;  ///< s at stored point k
  Mat6 K_dot(std::size_t k) const;  ///< eq. 48's right-hand side at stored point k [1/s]
  Vec6 s_dot(std::size_t k) const;  ///< eq. 49's right-hand side at stored point k [1/s]

  const TrackingWeights& weights() const { return weights_; }
  DreSubsystem subsystem() const { return subsystem_; }
  DreMethod method() const { return method_; }
  const DreStats& stats() const { return stats_; }

 private:
  friend GainSchedule riccati_sweep(const DreProblem&, const TrackingWeights&, const DreOptions&);
  GainSchedule() = default;

  std::vector<double> times_;  // ascending
  std::vector<double> y_;      // size() x kDrePackedDim: packed K (upper triangle), s
  std::vector<double> ydot_;   // same layout: eq. 48-49 right-hand sides
  TrackingWeights weights_;
  DreSubsystem subsystem_ = DreSubsystem::kCustom;
  DreMethod method_ = DreMethod::kCvodesBdf;
  DreStats stats_;
};

}  // namespace vpflip
