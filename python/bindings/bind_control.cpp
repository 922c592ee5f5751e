// Bindings of the controllers and the closed-loop simulator.
#include "convert.hpp"

namespace vpflip::bindings {
void bind_control(py::module_& /*m*/) {}
}  // namespace vpflip::bindings
