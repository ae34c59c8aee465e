#include "exports.hpp"

namespace wetdem::bindings {
void export_scene(pybind11::module_& m) { (void)m; }
}  // namespace wetdem::bindings
