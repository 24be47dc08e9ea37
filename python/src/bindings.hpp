#pragma once
// Shared helpers of the Python bindings: numpy <-> Eigen without copies where the layout allows.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::python {
namespace py = pybind11;

using VArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

/// A non-owning view of (n, 3) float64 and (m, 3) int32 C-contiguous arrays (copied by numpy only when
/// the caller's dtype or layout differs). Throws ValueError on bad shapes.
inline MeshView<double> view_of(const VArray& V, const FArray& F) {
  if (V.ndim() != 2 || V.shape(1) != 3) throw py::value_error("V must have shape (n, 3)");
  if (F.ndim() != 2 || F.shape(1) != 3) throw py::value_error("F must have shape (m, 3)");
  const auto nv = static_cast<std::size_t>(V.shape(0));
  const int* f = F.data();
  for (py::ssize_t i = 0; i < F.size(); ++i)
    if (f[i] < 0 || static_cast<std::size_t>(f[i]) >= nv) throw py::value_error("F has a vertex index out of range");
  return MeshView<double>(V.data(), nv, f, static_cast<std::size_t>(F.shape(0)));
}

/// Moves a row-major Eigen matrix into a numpy array that owns it (no copy).
template <class Mat>
py::array to_numpy(Mat&& m) {
  using M = std::decay_t<Mat>;
  auto* heap = new M(std::forward<Mat>(m));
  py::capsule owner(heap, [](void* p) { delete static_cast<M*>(p); });
  using T = typename M::Scalar;
  const auto rows = static_cast<py::ssize_t>(heap->rows()), cols = static_cast<py::ssize_t>(heap->cols());
  if constexpr (M::ColsAtCompileTime == 1) {
    return py::array_t<T>({rows}, {static_cast<py::ssize_t>(sizeof(T))}, heap->data(), owner);
  } else {
    static_assert(M::IsRowMajor, "row-major matrices only");
    return py::array_t<T>({rows, cols}, {static_cast<py::ssize_t>(sizeof(T)) * cols, static_cast<py::ssize_t>(sizeof(T))},
                          heap->data(), owner);
  }
}

inline TriMesh<double> copy_mesh(const VArray& V, const FArray& F) { return to_trimesh<double>(view_of(V, F)); }

void bind_mesh(py::module_& m);
void bind_analysis(py::module_& m);
void bind_planning(py::module_& m);
void bind_simulation(py::module_& m);
void bind_phantom(py::module_& m);
void bind_safety(py::module_& m);

}  // namespace toothprep::python
