#pragma once
// Small conversions shared by the module's files: C++ vectors into numpy arrays (copied: the
// arrays own their memory, so they outlive the database or the simulation they came from),
// optional values into None, and JSON text into Python objects (through Python's own json).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rigtwin::python {

namespace py = pybind11;

/// A 1-D numpy array holding a copy of `values`.
template <class T>
py::array_t<T> to_numpy(std::span<const T> values) {
  py::array_t<T> a(static_cast<py::ssize_t>(values.size()));
  T* out = a.mutable_data();
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = values[i];
  return a;
}
template <class T>
py::array_t<T> to_numpy(const std::vector<T>& values) {
  return to_numpy(std::span<const T>(values));
}

/// None for an empty optional, else the value.
template <class T>
py::object optional_value(const std::optional<T>& v) {
  return v ? py::cast(*v) : py::object(py::none());
}

/// None for NaN (a value not measured or not measurable), else the number.
inline py::object finite_or_none(double v) { return std::isnan(v) ? py::object(py::none()) : py::cast(v); }

/// The JSON text as Python objects (dict, list, ...), parsed by Python's json module.
inline py::object json_to_python(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

}  // namespace rigtwin::python
