// Bindings of the backward differential Riccati sweep (dre.hpp).
#include "convert.hpp"

namespace vpflip::bindings {
void bind_dre(py::module_& /*m*/) {}
}  // namespace vpflip::bindings
