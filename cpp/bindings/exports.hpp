// Declarations of the per-concept export functions; module.cpp calls each once.
#pragma once
#include <pybind11/pybind11.h>

namespace wetdem::bindings {
void export_threads(pybind11::module_& m);
void export_cache(pybind11::module_& m);
void export_scene(pybind11::module_& m);
void export_capillary(pybind11::module_& m);
void export_checkpoint(pybind11::module_& m);
}  // namespace wetdem::bindings
