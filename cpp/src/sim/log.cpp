#include <vpflip/errors.hpp>
#include <vpflip/sim/log.hpp>

#include <algorithm>
#include <stdexcept>
#include <type_traits>

namespace vpflip::sim {

namespace {

// Writes one value of a field into `dst` (row by row for matrices); returns the count.
template <typename T>
int put(double* dst, const T& v) {
  if constexpr (std::is_enum_v<T>) {
    *dst = static_cast<double>(static_cast<int>(v));
    return 1;
  } else if constexpr (std::is_arithmetic_v<T>) {
    *dst = static_cast<double>(v);
    return 1;
  } else {
    int c = 0;
    for (Eigen::Index i = 0; i < v.rows(); ++i)
      for (Eigen::Index j = 0; j < v.cols(); ++j) dst[c++] = static_cast<double>(v(i, j));
    return c;
  }
}

}  // namespace

SimLog::SimLog(int capacity, FieldMask mask) : capacity_(capacity) {
  if (capacity < 0) throw InvalidArgument("SimLog: capacity must be >= 0, got " + std::to_string(capacity));
  StepRecord probe;
  int index = 0;
  std::size_t size = 0;
  StepRecord::for_each_field(probe, [&](const FieldInfo& info, const auto&) {
    const bool kept = mask.keeps(info.presence);
    slot_.at(static_cast<std::size_t>(index)) = kept ? static_cast<int>(fields_.size()) : -1;
    if (kept) {
      fields_.push_back(info);
      offset_.push_back(size);
      size += static_cast<std::size_t>(capacity) * static_cast<std::size_t>(info.cols);
    }
    ++index;
  });
  if (index != StepRecord::kFieldCount) {
    throw std::logic_error("StepRecord::kFieldCount does not match the field list");
  }
  // Allocated once, before the loop, without a fill: append() writes every value of a row.
  size_ = size;
  data_.reset(new double[size]);
}

SimLog::SimLog(const SimLog& other)
    : fields_(other.fields_),
      offset_(other.offset_),
      slot_(other.slot_),
      data_(other.size_ > 0 ? new double[other.size_] : nullptr),
      size_(other.size_),
      capacity_(other.capacity_),
      rows_(other.rows_) {
  for (std::size_t i = 0; i < fields_.size(); ++i) {  // the rows written (the rest is unset)
    const std::size_t n = static_cast<std::size_t>(rows_) * static_cast<std::size_t>(fields_[i].cols);
    std::copy_n(other.data_.get() + offset_[i], n, data_.get() + offset_[i]);
  }
}

SimLog& SimLog::operator=(const SimLog& other) {
  if (this != &other) *this = SimLog(other);
  return *this;
}

void SimLog::append(const StepRecord& rec) {
  if (rows_ >= capacity_) throw std::length_error("SimLog: full");
  int index = 0;
  StepRecord::for_each_field(rec, [&](const FieldInfo& info, const auto& value) {
    const int slot = slot_[static_cast<std::size_t>(index++)];
    if (slot < 0) return;
    put(data_.get() + offset_[static_cast<std::size_t>(slot)] +
            static_cast<std::size_t>(rows_) * static_cast<std::size_t>(info.cols),
        value);
  });
  ++rows_;
}

int SimLog::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (name == fields_[i].name) return static_cast<int>(i);
  return -1;
}

const double* SimLog::data(const std::string& name) const {
  const int i = index_of(name);
  if (i < 0) throw InvalidArgument("SimLog: no field named '" + name + "'");
  return data_.get() + offset_[static_cast<std::size_t>(i)];
}

SimLog::View SimLog::get(const std::string& name) const {
  const int i = index_of(name);
  if (i < 0) throw InvalidArgument("SimLog: no field named '" + name + "'");
  return View(data_.get() + offset_[static_cast<std::size_t>(i)], rows_, fields_[i].cols);
}

}  // namespace vpflip::sim
