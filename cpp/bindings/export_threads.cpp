#include "exports.hpp"
#include "wetdem/threads.hpp"

namespace wetdem::bindings {
void export_threads(pybind11::module_& m) {
  m.def("get_num_threads", &wetdem::max_threads, "Threads the kernels will use.");
  m.def("set_num_threads", &wetdem::set_threads, pybind11::arg("n"),
        "Set the number of threads the kernels use (process-wide).");
  m.def("have_openmp", &wetdem::have_openmp, "True when built with OpenMP.");
}
}  // namespace wetdem::bindings
