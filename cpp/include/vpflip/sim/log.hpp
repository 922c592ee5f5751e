#pragma once
/// @file sim/log.hpp
/// The per-step log of a closed-loop run, generated from StepRecord's field list: one
/// contiguous row-major block per field (rows x cols doubles), allocated once before the loop;
/// append() writes a row and allocates nothing. Row k holds the sample at t_k = k T (T the
/// control period), k = 0..N: the control of row k is held over [t_k, t_k+1); row N's control is
/// computed but not applied.

#include <vpflip/sim/step_record.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace vpflip::sim {

class SimLog {
 public:
  /// A read-only view of one field: rows() x cols() values, row-major.
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using View = Eigen::Map<const RowMajor>;

  /// An empty log (no fields).
  SimLog() = default;
  SimLog(const SimLog& other);
  SimLog& operator=(const SimLog& other);
  SimLog(SimLog&&) noexcept = default;
  SimLog& operator=(SimLog&&) noexcept = default;
  /// Room for `capacity` rows of every field the mask keeps.
  SimLog(int capacity, FieldMask mask);

  /// Writes the next row from `rec` (no allocation). Throws std::length_error when full.
  void append(const StepRecord& rec);

  int rows() const { return rows_; }
  int capacity() const { return capacity_; }
  /// The fields this log holds, in StepRecord's order.
  const std::vector<FieldInfo>& fields() const { return fields_; }
  bool has(const std::string& name) const { return index_of(name) >= 0; }
  /// The rows written so far of field `name` (InvalidArgument when the log has no such field).
  View get(const std::string& name) const;
  /// Pointer to field `name`'s block (capacity() x cols doubles, row-major).
  const double* data(const std::string& name) const;

 private:
  int index_of(const std::string& name) const;

  std::vector<FieldInfo> fields_;
  std::vector<std::size_t> offset_;  ///< start of each field's block in data_
  std::array<int, StepRecord::kFieldCount> slot_{};  ///< record field -> index in fields_ (-1: left out)
  // Not a std::vector: resize() would zero-fill 3.8 MB for the paper's 6 s run, every value of
  // which append() overwrites before it is read.
  std::unique_ptr<double[]> data_;
  std::size_t size_ = 0;
  int capacity_ = 0;
  int rows_ = 0;
};

}  // namespace vpflip::sim
