// Bindings of the Riccati solvers (riccati.hpp).
#include "convert.hpp"

namespace vpflip::bindings {
void bind_riccati(py::module_& /*m*/) {}
}  // namespace vpflip::bindings
