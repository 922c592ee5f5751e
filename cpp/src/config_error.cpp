// The host's exception for a refused configuration (config_error.hpp): the message the
// require_* checks of errors.hpp give, "<quantity> <requirement>, got <value>". Empty in builds
// without exceptions.
#include <vpflip/config_error.hpp>

#if defined(__cpp_exceptions)
#include <vpflip/errors.hpp>

#include <string>

namespace vpflip {

void throw_if_error(const ConfigError& e) {
  if (e.ok()) return;
  throw InvalidArgument(std::string(e.quantity) + " " + e.requirement + ", got " +
                        (e.value_text != nullptr ? std::string(e.value_text)
                                                 : detail::format_value(e.value)));
}

}  // namespace vpflip
#endif
