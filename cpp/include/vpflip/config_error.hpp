#pragma once
/// @file config_error.hpp
/// Why a configuration was refused, as plain data: what an InvalidArgument says, without a
/// string, so that the flight library reports it where exceptions are disabled
/// (-fno-exceptions, docs/embedded.md).
///
/// The convention of the flight library: a configurable part has `static ConfigError check(...)
/// noexcept` over what its constructor takes. With exceptions, the constructor throws the
/// InvalidArgument of a failed check (the host, Python); without, it keeps the error, its
/// config_error() returns it and its step refuses to run (a status, never a throw).

namespace vpflip {

struct ConfigError {
  /// The refused quantity with its unit, e.g. "CareOptions.residual_tolerance"; nullptr when
  /// nothing was refused. Static text.
  const char* quantity = nullptr;
  /// What it must be, e.g. "must be > 0". Static text.
  const char* requirement = nullptr;
  /// The value given (when value_text is nullptr).
  double value = 0.0;
  /// The value given as static text, for values that are names (an enum); else nullptr.
  const char* value_text = nullptr;

  constexpr bool ok() const noexcept { return quantity == nullptr; }
};

/// The first error of a sequence of checks: `a` when it is one, else `b`.
constexpr ConfigError first_error(const ConfigError& a, const ConfigError& b) noexcept {
  return a.ok() ? b : a;
}

/// The checks of errors.hpp's require_finite, require_positive and require_nonnegative, with
/// the same messages ("must be finite" first: v - v is NaN for NaN and infinities).
constexpr ConfigError check_finite(const char* quantity, double v) noexcept {
  return v - v == 0.0 ? ConfigError{} : ConfigError{quantity, "must be finite", v};
}
constexpr ConfigError check_positive(const char* quantity, double v) noexcept {
  return first_error(check_finite(quantity, v),
                     v > 0.0 ? ConfigError{} : ConfigError{quantity, "must be > 0", v});
}
constexpr ConfigError check_nonnegative(const char* quantity, double v) noexcept {
  return first_error(check_finite(quantity, v),
                     v >= 0.0 ? ConfigError{} : ConfigError{quantity, "must be >= 0", v});
}

#if defined(__cpp_exceptions)
/// Throws the InvalidArgument "<quantity> <requirement>, got <value>" of a failed check; does
/// nothing when e.ok(). Host builds only.
void throw_if_error(const ConfigError& e);
#endif

}  // namespace vpflip
