#pragma once
// Shared helpers of the Python bindings: numpy <-> Eigen without copies where the layout allows, paths as
// os.PathLike, teeth as kinds or FDI numbers, burs as catalogue codes, thread counts, and the
// exceptions the module raises.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <charconv>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/contact/bur_catalogue.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/pose/registration.hpp"

namespace toothprep::python {
namespace py = pybind11;

using VArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FArray = py::array_t<int, py::array::c_style | py::array::forcecast>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using MeshArg = std::pair<VArray, FArray>;

/// Raised (as toothprep.PlanInfeasible) when no plan can be made for valid input.
struct PlanInfeasibleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Raised (as toothprep.DesignInfeasible) when no preparation can be designed for a valid crown.
struct DesignInfeasibleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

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

/// Moves a row-major Eigen matrix (or a vector) into a numpy array that owns it (no copy).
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

/// A std::vector as a 1-D numpy array that owns it (no copy).
template <class T>
py::array vec_to_numpy(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {static_cast<py::ssize_t>(sizeof(T))}, heap->data(), owner);
}

/// Points as an (n, 3) float64 array.
inline py::array points_to_numpy(const std::vector<Vec3<double>>& p) {
  MatX3<double> P(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
  return to_numpy(std::move(P));
}

inline py::array vec3(const Vec3<double>& v) { return py::array_t<double>(3, v.data()); }

inline py::array mat4(const Isometry3<double>& X) {
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = X.matrix();
  return py::array_t<double>({4, 4}, M.data());
}

/// Strings as a numpy array of str (dtype '<U…').
inline py::array str_array(const std::vector<std::string>& s) {
  py::list l;
  for (const auto& x : s) l.append(x);
  return py::module_::import("numpy").attr("array")(l, "str");
}

/// (V, F) of a mesh as numpy arrays that own their data.
inline py::tuple mesh_tuple(TriMesh<double>&& t) { return py::make_tuple(to_numpy(std::move(t.V)), to_numpy(std::move(t.F))); }

inline TriMesh<double> copy_mesh(const VArray& V, const FArray& F) { return to_trimesh<double>(view_of(V, F)); }

/// A 3-vector argument: any array-like of three finite numbers.
inline Vec3<double> vec3_of(const DArray& a, const char* name) {
  if (a.size() != 3) throw py::value_error(std::string(name) + " must have three components");
  const Vec3<double> v(a.data()[0], a.data()[1], a.data()[2]);
  if (!v.allFinite()) throw py::value_error(std::string(name) + " must be finite");
  return v;
}

/// A rigid 4×4 transform argument (mm); InputError if not rigid.
inline Isometry3<double> iso_of(const DArray& a, const char* name) {
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw py::value_error(std::string(name) + " must be a 4x4 array");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = a.at(r, c);
  return pose::rigid_from_matrix(M, name);
}

/// A tooth as a kind ("molar") or an FDI number (36 or "36"). InputError names the valid choices.
inline ToothKind tooth_of(const py::object& t) {
  std::string s;
  if (py::isinstance<py::int_>(t) && !py::isinstance<py::bool_>(t)) s = std::to_string(t.cast<long long>());
  else if (py::isinstance<py::str>(t)) s = t.cast<std::string>();
  else throw InputError("tooth must be a kind (molar, premolar, canine, incisor) or an FDI number (11-18, 21-28, 31-38, 41-48)");
  int fdi = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), fdi);
  if (ec == std::errc{} && p == s.data() + s.size()) {
    if (!is_fdi_tooth(fdi))
      throw InputError("tooth " + s + " is not an FDI tooth number: valid are 11-18, 21-28, 31-38, 41-48, or a kind (molar, premolar, canine, incisor)");
    return fdi_tooth_kind(fdi);
  }
  try {
    return parse_tooth_kind(s);
  } catch (const InputError&) {
    throw InputError("tooth '" + s + "' is neither a tooth kind (molar, premolar, canine, incisor) nor an FDI number (11-18, 21-28, 31-38, 41-48)");
  }
}

/// Worker threads at the Python boundary: 0 = every hardware thread, 1 = the calling thread only.
inline int threads_of(int n) {
  if (n < 0) throw py::value_error("threads must be >= 0 (0: all hardware threads, 1: the calling thread only)");
  if (n == 0) return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return n;
}

/// The shipped bur catalogue (data/burs.json, compiled into the module).
const BurCatalogue& bur_catalogue();

/// A bur from a catalogue code ("856-016"), an alias ("SF-10") or a description ("flat:d=1.0,l=4.0").
inline CutterSpec bur_of(const std::string& text) { return resolve_bur(bur_catalogue(), text).spec; }

void bind_mesh(py::module_& m);
void bind_analysis(py::module_& m);
void bind_contact(py::module_& m);
void bind_design(py::module_& m);
void bind_planning(py::module_& m);
void bind_robot(py::module_& m);
void bind_simulation(py::module_& m);
void bind_phantom(py::module_& m);
void bind_safety(py::module_& m);

}  // namespace toothprep::python
