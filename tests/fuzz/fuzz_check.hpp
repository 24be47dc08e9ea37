#pragma once
// What every reader harness checks, and how it reports a broken invariant.
//
// A harness feeds one input to a reader. The reader either returns, and then what it returned must
// satisfy the reader's documented invariants (finite coordinates, indices in range, a rigid
// transform, ...), or it throws its documented error type with a message that starts with the name
// the harness gave it. Anything else (another exception type, a message that does not name the
// input, a broken invariant) ends the process with a message on stderr: libFuzzer and the corpus
// replay test both report that as a failure. Sanitizer reports, leaks and hangs are caught by the
// fuzzing engine itself.
//
// The checks return a description of the first problem ("" when there is none) so that the replay
// test can show that each of them fires on a broken value.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include <Eigen/Dense>

#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep_fuzz {

/// Prints the harness name and the problem, then aborts (a crash for libFuzzer and for the replay test).
[[noreturn]] inline void violated(std::string_view harness, std::string_view what) {
  std::fprintf(stderr, "\n[%.*s harness] invariant violated: %.*s\n", int(harness.size()), harness.data(), int(what.size()),
               what.data());
  std::fflush(stderr);
  std::abort();
}

/// Aborts through `violated` when `problem` is not empty.
inline void require_none(std::string_view harness, const std::string& problem) {
  if (!problem.empty()) violated(harness, problem);
}

/// Runs `read`. Returns true when it returned normally, false when it threw `Error` with a message
/// starting with `prefix` (the input's name as the harness passed it). Any other exception, or an
/// `Error` whose message does not start with `prefix`, is a violation. The message of a refusal is
/// stored in `*message` when given.
template <class Error, class Read>
bool accepted(std::string_view harness, std::string_view prefix, Read&& read, std::string* message = nullptr) {
  try {
    read();
    return true;
  } catch (const Error& e) {
    if (!std::string_view(e.what()).starts_with(prefix))
      violated(harness, "the error message does not start with '" + std::string(prefix) + "': " + e.what());
    if (message) *message = e.what();
    return false;
  } catch (const std::exception& e) {
    violated(harness, std::string("an exception other than the documented one escaped: ") + e.what());
  } catch (...) {
    violated(harness, "a non-standard exception escaped");
  }
}

/// "" when every coordinate is finite and every face index is in [0, #V); otherwise the first problem.
inline std::string mesh_problem(const toothprep::TriMesh<double>& m) {
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    if (!m.V.row(i).allFinite()) return "vertex " + std::to_string(i) + " is not finite";
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int j = 0; j < 3; ++j)
      if (m.F(f, j) < 0 || m.F(f, j) >= m.V.rows())
        return "face " + std::to_string(f) + " has index " + std::to_string(m.F(f, j)) + " outside [0, " +
               std::to_string(m.V.rows()) + ")";
  return {};
}

/// "" when `a` and `b` hold exactly the same vertices and faces; otherwise what differs.
inline std::string same_mesh_problem(const toothprep::TriMesh<double>& a, const toothprep::TriMesh<double>& b) {
  if (a.V.rows() != b.V.rows() || a.F.rows() != b.F.rows())
    return std::to_string(a.V.rows()) + " vertices / " + std::to_string(a.F.rows()) + " faces became " +
           std::to_string(b.V.rows()) + " / " + std::to_string(b.F.rows());
  for (Eigen::Index i = 0; i < a.V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      // Bitwise equality up to the sign of zero: -0 and +0 are the same coordinate.
      if (!(a.V(i, k) == b.V(i, k))) return "vertex " + std::to_string(i) + " changed";
  if (a.F != b.F) return "the faces changed";
  return {};
}

/// "" when X is a rigid transform: finite, rotation orthonormal to `tol` with determinant +1, bottom
/// row exactly 0 0 0 1; otherwise the first problem.
inline std::string rigid_problem(const Eigen::Matrix4d& X, double tol) {
  if (!X.allFinite()) return "the transform is not finite";
  if (X(3, 0) != 0 || X(3, 1) != 0 || X(3, 2) != 0 || X(3, 3) != 1) return "the bottom row is not 0 0 0 1";
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= tol)) return "the rotation is not orthonormal (max |R^T R - I| = " + std::to_string(err) + ")";
  if (!(R.determinant() > 0)) return "the rotation is a reflection";
  return {};
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The harnesses (one per reader); each returns 0 as libFuzzer expects.
int stl(const std::uint8_t* data, std::size_t size);
int ply(const std::uint8_t* data, std::size_t size);
int obj(const std::uint8_t* data, std::size_t size);
int handpiece(const std::uint8_t* data, std::size_t size);
int registration(const std::uint8_t* data, std::size_t size);
int toolpath_json(const std::uint8_t* data, std::size_t size);
int toolpath_csv(const std::uint8_t* data, std::size_t size);

}  // namespace toothprep_fuzz
