// Bindings of the variable-pitch allocation (allocation.hpp).
#include "convert.hpp"

namespace vpflip::bindings {
void bind_allocation(py::module_& /*m*/) {}
}  // namespace vpflip::bindings
