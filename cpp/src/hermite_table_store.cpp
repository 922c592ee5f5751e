#include <vpflip/errors.hpp>
#include <vpflip/hermite_table_store.hpp>

#include <string>

namespace vpflip {

template <class S>
HermiteTableStore<S>::HermiteTableStore(const HermiteTableT<double>& table, const char* what)
    : width_(table.width) {
  throw_if_error(table.check(what));
  const std::size_t w = static_cast<std::size_t>(table.width);
  auto append = [&](std::size_t k) {
    times_.push_back(S(table.times[k]));
    for (std::size_t j = 0; j < w; ++j) {
      values_.push_back(S(table.values[k * w + j]));
      slopes_.push_back(S(table.slopes[k * w + j]));
    }
  };
  auto drop_last = [&] {
    times_.pop_back();
    values_.resize(values_.size() - w);
    slopes_.resize(slopes_.size() - w);
  };
  for (std::size_t k = 0; k < table.n; ++k) {
    const bool collides = !times_.empty() && !(S(table.times[k]) > times_.back());
    if (collides && k + 1 < table.n) {
      ++dropped_;  // keep the first knot of a run that collides in S
      continue;
    }
    if (collides) {  // the final knot replaces the kept knot(s) it collides with
      while (!times_.empty() && !(S(table.times[k]) > times_.back())) {
        drop_last();
        ++dropped_;
      }
    }
    append(k);
  }
  if (times_.size() < 2) {
    throw InvalidArgument(std::string(what) + ": fewer than 2 knots remain after rounding its " +
                          std::to_string(table.n) + " times to the scalar");
  }
}

template <class S>
HermiteTableT<S> HermiteTableStore<S>::view() const noexcept {
  return {times_.data(), values_.data(), slopes_.data(), times_.size(), width_};
}

template class HermiteTableStore<float>;
template class HermiteTableStore<double>;

}  // namespace vpflip
