#include "exports.hpp"
#include "wetdem/cache.hpp"

namespace wetdem::bindings {
void export_cache(pybind11::module_& m) {
  m.def("last_level_cache_bytes", &wetdem::last_level_cache_bytes,
        "Size of one instance of the highest-level data cache [bytes] (Linux sysfs; 32 MiB "
        "where the machine does not say).");
  m.def("default_stream_threshold", &wetdem::default_stream_threshold_bytes,
        "The threshold a process starts with: 3/4 of last_level_cache_bytes() [bytes].");
  m.def("get_stream_threshold", &wetdem::stream_threshold_bytes,
        "Step arrays [bytes] above which the interaction loop streams its pair records.");
  m.def("set_stream_threshold", &wetdem::set_stream_threshold_bytes, pybind11::arg("bytes"),
        "Set the streaming threshold (process-wide; 0: always stream). The same bits either "
        "way: for tests and benchmarks.");
}
}  // namespace wetdem::bindings
