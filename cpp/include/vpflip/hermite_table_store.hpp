#pragma once
/// @file hermite_table_store.hpp
/// A Hermite table (hermite_table.hpp) rounded to the scalar S that owns its storage: how the
/// host turns a gain schedule or a reference computed in double into the float tables a flight
/// computer keeps (and, from times(), values() and slopes(), the constant arrays it would flash).
/// Host only: it allocates.

#include <vpflip/hermite_table.hpp>

#include <cstddef>
#include <vector>

namespace vpflip {

template <class S>
class HermiteTableStore {
 public:
  /// `table` (which must pass check()) rounded to S. The backward DRE sweep steps far finer
  /// than float resolves near t_f (its first steps from the terminal condition), so knots whose
  /// times round to no later than the last kept knot's are dropped: the first knot of such a
  /// run is kept, except that the final knot always is (t_f and the terminal values stay
  /// exact), replacing the kept knot it collides with. A dropped knot lies within one unit of
  /// S's round-off in t of a kept one. Throws InvalidArgument naming the table when fewer than
  /// two knots remain.
  HermiteTableStore(const HermiteTableT<double>& table, const char* what);

  /// The stored table (valid while this store lives unmodified).
  HermiteTableT<S> view() const noexcept;
  const std::vector<S>& times() const { return times_; }    ///< [s]
  const std::vector<S>& values() const { return values_; }  ///< knots x width, row-major
  const std::vector<S>& slopes() const { return slopes_; }  ///< knots x width, row-major
  int width() const { return width_; }
  /// Knots of the double table dropped because their times collided in S.
  std::size_t dropped() const { return dropped_; }

 private:
  std::vector<S> times_, values_, slopes_;
  int width_ = 0;
  std::size_t dropped_ = 0;
};

extern template class HermiteTableStore<float>;
extern template class HermiteTableStore<double>;

}  // namespace vpflip
