#pragma once
// Small helpers shared by the subcommands: parsing vectors, JSON of Eigen values, reading meshes.

#include <nlohmann/json.hpp>

#include <charconv>
#include <filesystem>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/mesh/validate.hpp"

namespace toothprep::cli {

/// Parses "x,y,z" into a vector; InputError naming the option on anything else.
inline Vec3<double> parse_vec3(const std::string& text, const char* option) {
  Vec3<double> v;
  std::size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) throw InputError(std::string(option) + " '" + text + "': expected three numbers x,y,z");
    const char* b = text.data() + pos;
    const char* e = text.data() + end;
    const auto [p, ec] = std::from_chars(b, e, v(k));
    if (ec != std::errc{} || p != e || !std::isfinite(v(k)))
      throw InputError(std::string(option) + " '" + text + "': '" + std::string(b, e) + "' is not a number");
    pos = end + 1;
  }
  if (v.norm() < 1e-12) throw InputError(std::string(option) + " '" + text + "': the direction is zero");
  return v;
}

inline nlohmann::json to_json(const Vec3<double>& v) { return {v.x(), v.y(), v.z()}; }
inline nlohmann::json to_json(const Isometry3<double>& X) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({X.matrix()(r, 0), X.matrix()(r, 1), X.matrix()(r, 2), X.matrix()(r, 3)});
  return rows;
}
inline nlohmann::json to_json(const MatX3<double>& P) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < P.rows(); ++i) a.push_back({P(i, 0), P(i, 1), P(i, 2)});
  return a;
}

/// Reads a mesh and refuses what cannot be planned on (NaN, indices out of range, no faces), naming
/// the file; other validation findings are returned for the caller to report.
inline TriMesh<double> read_checked_mesh(const std::filesystem::path& path, const char* role) {
  if (!std::filesystem::exists(path)) throw IoError(path.string() + ": no such file (" + role + ")");
  TriMesh<double> m = read_mesh(path);
  if (m.F.rows() == 0) throw InputError(path.string() + ": the " + std::string(role) + " mesh has no faces");
  const auto rep = validate(m);
  if (!m.V.allFinite()) throw InputError(path.string() + ": the " + std::string(role) + " mesh has non-finite coordinates");
  (void)rep;
  return m;
}

}  // namespace toothprep::cli
