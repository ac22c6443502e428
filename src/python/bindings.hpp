#pragma once
// Shared pieces of the Python module (docs/python.md): NumPy views of the particle arrays,
// 3-vectors from Python sequences, JSON to Python objects, and the two binding groups.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/vec3.hpp"

namespace grainlab::python {

namespace py = pybind11;

// The NumPy arrays are views of the model's own storage: a Vec3 must be three contiguous doubles.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "Vec3 must be three contiguous doubles for the (n, 3) NumPy views");

inline Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> from_vec3(const Vec3& v) { return {v.x, v.y, v.z}; }

// An (n, 3) float64 view of a Vec3 array; `base` (the Python object owning the model) is kept
// alive by the array. Read-only unless `writable`.
inline py::array vec3_view(std::vector<Vec3>& v, py::handle base, bool writable) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
              {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))},
              reinterpret_cast<double*>(v.data()), base);
  if (!writable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// An (n,) view of a scalar array.
template <class T>
py::array scalar_view(std::vector<T>& v, py::handle base, bool writable) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))},
              v.data(), base);
  if (!writable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A fresh (n, 3) array holding copies (computed quantities: contact branches, forces ...).
inline py::array_t<double> vec3_copy(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto out = a.mutable_unchecked<2>();
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int c = 0; c < 3; ++c) out(static_cast<py::ssize_t>(k), c) = v[k][c];
  return a;
}

// JSON (summaries, stage ends) as Python dicts and lists, through the json module.
inline py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

void bind_engine(py::module_& m);
void bind_lab(py::module_& m);

}  // namespace grainlab::python
