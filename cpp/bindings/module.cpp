// The private compiled module wetdem._core: one export_* function per concept.
#include "exports.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "wetdem compiled core (private: use the wetdem package)";
  m.attr("__version__") = WETDEM_VERSION;
  wetdem::bindings::export_threads(m);
  wetdem::bindings::export_cache(m);
  wetdem::bindings::export_scene(m);
  wetdem::bindings::export_checkpoint(m);
  auto cap = m.def_submodule("capillary", "capillary bridge laws (compiled)");
  wetdem::bindings::export_capillary(cap);
}
