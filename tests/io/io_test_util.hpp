#pragma once
// Helpers shared by the io tests: a scratch directory, file writing, small meshes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "toothprep/core/error.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace io_test {

/// A per-process scratch directory under the system temp dir, removed at exit.
inline const std::filesystem::path& scratch() {
  struct Dir {
    std::filesystem::path p;
    Dir() {
      p = std::filesystem::temp_directory_path() / ("toothprep_io_test_" + std::to_string(::getpid()));
      std::filesystem::create_directories(p);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  };
  static Dir d;
  return d.p;
}

inline std::filesystem::path write_bytes(const std::string& name, std::string_view bytes) {
  const auto path = scratch() / name;
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The unit tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1), faces outward.
template <class S = double>
toothprep::TriMesh<S> tetrahedron() {
  toothprep::TriMesh<S> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  return m;
}

/// A seeded random indexed mesh: nv vertices uniform in [-20, 20]^3 mm (values rounded to float,
/// so binary STL keeps them exactly), nf faces with distinct random indices.
template <class S = double>
toothprep::TriMesh<S> random_mesh(int nv, int nf, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::uniform_int_distribution<int> iv(0, nv - 1);
  toothprep::TriMesh<S> m;
  m.V.resize(nv, 3);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) m.V(i, k) = static_cast<S>(static_cast<float>(u(rng)));
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    int a = iv(rng), b = iv(rng), c = iv(rng);
    while (b == a) b = iv(rng);
    while (c == a || c == b) c = iv(rng);
    m.F.row(f) << a, b, c;
  }
  return m;
}

/// Runs f and returns the IoError message, failing the test when nothing or something else is thrown.
template <class F>
std::string io_error_of(F&& f) {
  try {
    f();
  } catch (const toothprep::IoError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected IoError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected IoError, nothing was thrown";
  return {};
}

/// Runs f: std::nullopt when it returns, the message when it throws IoError; any other exception
/// fails the test (and counts as a refusal with an empty message).
template <class F>
std::optional<std::string> io_refusal(F&& f) {
  try {
    f();
    return std::nullopt;
  } catch (const toothprep::IoError& e) {
    return std::string(e.what());
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected IoError or success, got another exception: " << e.what();
    return std::string();
  }
}

}  // namespace io_test
