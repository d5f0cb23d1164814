#pragma once
// Moving C++ results into numpy without copies, and borrowing numpy inputs without copies.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <tbb/task_arena.h>

#include <string>
#include <vector>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/mesh_arrays.hpp"
#include "shapekit/types.hpp"

namespace shapekit::bindings {

namespace py = pybind11;

using IndexArray = py::array_t<Index, py::array::c_style | py::array::forcecast>;
using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Hands the vector's buffer to numpy: the array owns it through a capsule.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), owner);
}

template <class T>
py::array_t<T> to_numpy(std::vector<T>&& values) {
  const auto n = static_cast<py::ssize_t>(values.size());
  return to_numpy(std::move(values), {n});
}

// (n, width) array from a flat vector of n * width values.
template <class T>
py::array_t<T> to_numpy_rows(std::vector<T>&& values, py::ssize_t width) {
  const auto n = static_cast<py::ssize_t>(values.size()) / width;
  return to_numpy(std::move(values), {n, width});
}

inline py::tuple csr_to_numpy(Csr&& csr) {
  return py::make_tuple(to_numpy(std::move(csr.offsets)), to_numpy(std::move(csr.indices)));
}

// Borrowed (n, 3) float64 points; throws ValueError on any other shape.
inline const double* point_data(const PointArray& points, const char* name = "vertices") {
  if (points.ndim() != 2 || points.shape(1) != 3)
    throw InvalidInput(std::string(name) + " must have shape (n, 3), got ndim " + std::to_string(points.ndim()));
  return points.data();
}

// Borrowed CSR faces; checks only the array shapes (validate_faces checks the contents).
inline FaceListView face_view(const IndexArray& offsets, const IndexArray& indices) {
  if (offsets.ndim() != 1 || indices.ndim() != 1 || offsets.size() < 1)
    throw InvalidInput("face offsets and indices must be 1-D, and offsets needs at least one entry");
  const std::size_t n_faces = static_cast<std::size_t>(offsets.size() - 1);
  const FaceListView view(offsets.data(), indices.data(), n_faces);
  if (offsets.data()[n_faces] != indices.size())
    throw InvalidInput("the last face offset is " + std::to_string(offsets.data()[n_faces]) + " but there are " +
                       std::to_string(indices.size()) + " face indices");
  return view;
}

// Runs fn with the GIL released; fn must not touch Python objects. Inside a progress scope (a
// progress= callback) in isolation: while this thread waits for its parallel loops it runs only
// their tasks, so that a cancel of this call never stops another thread's call whose task it took.
template <class Fn>
auto without_gil(Fn&& fn) {
  py::gil_scoped_release release;
  if (progress_context().progress) return tbb::this_task_arena::isolate(fn);
  return fn();
}

// A mesh handed over as numpy (points, CSR faces), borrowed for the duration of a call.
inline MeshArrays borrow_mesh(const PointArray& points, const IndexArray& offsets, const IndexArray& indices) {
  return {point_data(points), static_cast<std::size_t>(points.shape(0)), face_view(offsets, indices)};
}

}  // namespace shapekit::bindings
