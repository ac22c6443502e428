#pragma once
// Shared pieces of the Python module (docs/python.md): NumPy views of the particle arrays,
// 3-vectors from Python sequences, JSON to Python objects, and the two binding groups.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/simulation.hpp"
#include "geometry/vec3.hpp"

namespace grainlab::python {

namespace py = pybind11;

// The NumPy arrays are views of the model's own storage: a Vec3 must be three contiguous doubles.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "Vec3 must be three contiguous doubles for the (n, 3) NumPy views");

inline Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> from_vec3(const Vec3& v) { return {v.x, v.y, v.z}; }

// The NumPy views alive of each model (by the address of its Simulation). A view's base is a
// guard that keeps the model's Python object alive and counts itself here while it lives (a
// slice or np.asarray of a view shares that base). What would move the particle arrays
// (adding particles, loading a state, preparing a specimen) is refused while any is alive:
// a view would otherwise point at freed memory.
inline std::unordered_map<const void*, long>& live_views() {
  static std::unordered_map<const void*, long> views;
  return views;
}

struct ViewGuard {
  PyObject* owner;
  const void* model;
};

inline py::capsule view_guard(py::handle owner, const void* model) {
  ++live_views()[model];
  owner.inc_ref();
  return py::capsule(new ViewGuard{owner.ptr(), model}, [](void* p) {
    auto* guard = static_cast<ViewGuard*>(p);
    if (--live_views()[guard->model] == 0) live_views().erase(guard->model);
    Py_DECREF(guard->owner);
    delete guard;
  });
}

// Raises RuntimeError when views of `model`'s arrays are alive: `what` would move the arrays.
inline void refuse_with_live_views(const void* model, const char* what) {
  const auto it = live_views().find(model);
  if (it == live_views().end() || it->second == 0) return;
  throw std::runtime_error(std::string(what) + ": " + std::to_string(it->second) +
                           " NumPy view(s) of this model's particle arrays (positions, velocities, radii, ...) are "
                           "still alive, and this moves the arrays: the views would read freed memory. Delete them "
                           "(del x) or keep copies (x.copy()) instead, then take the property again afterwards");
}

// An (n, 3) float64 view of a Vec3 array of `model`; `owner` (the Python object owning the
// model) is kept alive by the array. Read-only unless `writable`.
inline py::array vec3_view(std::vector<Vec3>& v, py::handle owner, const void* model, bool writable) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
              {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))},
              reinterpret_cast<double*>(v.data()), view_guard(owner, model));
  if (!writable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// An (n,) view of a scalar array.
template <class T>
py::array scalar_view(std::vector<T>& v, py::handle owner, const void* model, bool writable) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))},
              v.data(), view_guard(owner, model));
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

// The touching pairs and grain-wall contacts of the contact view as dicts of arrays.
py::dict contact_arrays(const Simulation& sim);
py::dict wall_contact_arrays(const Simulation& sim);

void bind_engine(py::module_& m);
void bind_lab(py::module_& m);

}  // namespace grainlab::python
