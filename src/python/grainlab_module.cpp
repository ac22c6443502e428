// The compiled part of the Python package grainlab (python/grainlab/__init__.py imports it as
// grainlab._grainlab); the API is documented in docs/python.md.
//
// C++ exceptions become Python exceptions, never aborts:
//   ConfigError (bad input: file, line, key, reason) -> grainlab.ConfigError, a ValueError;
//   Interrupted (a signal stopped a lab run after its checkpoint) -> KeyboardInterrupt with the
//     attributes `checkpoint` (path, "" before the first stage) and `signal`;
//   std::invalid_argument -> ValueError, std::out_of_range -> IndexError (pybind11's mapping);
//   any other std::exception -> RuntimeError with its message.
#include <fmt/format.h>

#include "io/toml_reader.hpp"
#include "python/bindings.hpp"
#include "util/build_info.hpp"
#include "util/interrupt.hpp"

namespace py = pybind11;
using namespace grainlab;

PYBIND11_MODULE(_grainlab, m) {
  m.doc() = "grainlab: DEM engine and triaxial lab (docs/python.md)";
  m.attr("__version__") = GRAINLAB_VERSION;
  m.def(
      "build_info",
      [] {
        const BuildInfo b = build_info();
        py::dict d;
        d["version"] = b.version, d["commit"] = b.commit, d["compiler"] = b.compiler;
        d["build_type"] = b.build_type, d["simd_levels"] = b.simd_levels;
        return d;
      },
      "This build: version, git commit, compiler, build type, the SIMD levels this CPU runs (as grainlab --version)");

  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted& e) {
      const std::string message =
          e.checkpoint.empty()
              ? fmt::format("interrupted (signal {}) before the first stage: nothing to resume; run again", e.signal)
              : fmt::format("interrupted (signal {}): checkpoint {} written, outputs flushed; continue with "
                            "grainlab.resume(run_dir)", e.signal, e.checkpoint);
      py::object error = py::reinterpret_borrow<py::object>(PyExc_KeyboardInterrupt)(message);
      error.attr("checkpoint") = e.checkpoint;
      error.attr("signal") = e.signal;
      PyErr_SetObject(PyExc_KeyboardInterrupt, error.ptr());
    }
  });

  grainlab::python::bind_engine(m);
  grainlab::python::bind_lab(m);
}
