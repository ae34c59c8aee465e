// Placeholder until the capillary laws land (issue 3): exports nothing yet.
#include "exports.hpp"

namespace wetdem::bindings {
void export_capillary(pybind11::module_& m) {
  (void)m;
}
}  // namespace wetdem::bindings
