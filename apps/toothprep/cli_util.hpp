#pragma once
// Small helpers shared by the subcommands: parsing vectors, JSON of Eigen values, reading meshes.

#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/contact/bur_catalogue.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/pose/robot_spec.hpp"

std::string_view toothprep_bur_catalogue_json();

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

/// The version of the JSON files the CLI writes (plan.json, simulation.json, truth.json, design.json):
/// readers refuse a newer one. toolpath.json has its own "format" and "version" (docs/toolpath-format.md).
inline constexpr int kJsonFormatVersion = 1;

/// Reads a JSON file the CLI wrote and checks its format_version: IoError naming the file when it cannot
/// be read or parsed, InputError when it is from a newer toothprep (or has no version).
inline nlohmann::json read_versioned_json(const std::filesystem::path& file, const char* what) {
  std::ifstream f(file);
  if (!f) throw IoError(file.string() + ": cannot open (" + what + ")");
  nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw IoError(file.string() + ": not a JSON object (" + what + ")");
  if (!j.contains("format_version") || !j["format_version"].is_number_integer())
    throw InputError(file.string() + ": no \"format_version\" (written by an older toothprep: run that step again)");
  const int v = j["format_version"].get<int>();
  if (v < 1 || v > kJsonFormatVersion)
    throw InputError(file.string() + ": format_version " + std::to_string(v) + " is not supported (this toothprep reads 1.." +
                     std::to_string(kJsonFormatVersion) + ")");
  return j;
}

/// A tooth as the user names it: a kind, or an FDI number (11–18, 21–28, 31–38, 41–48) whose kind it is.
struct ToothArg {
  ToothKind kind = ToothKind::molar;
  std::optional<int> fdi;
};

inline const char* tooth_choices() {
  return "a tooth kind (molar, premolar, canine, incisor) or an FDI number (11-18, 21-28, 31-38, 41-48, e.g. 36)";
}

/// Parses --tooth; InputError naming the option and the valid choices.
inline ToothArg parse_tooth_arg(const std::string& text, const char* option = "--tooth") {
  ToothArg t;
  int fdi = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), fdi);
  if (!text.empty() && ec == std::errc{} && p == text.data() + text.size()) {
    if (!is_fdi_tooth(fdi)) throw InputError(std::string(option) + " " + text + ": not an FDI tooth number; give " + tooth_choices());
    t.fdi = fdi;
    t.kind = fdi_tooth_kind(fdi);
    return t;
  }
  for (const char* k : {"molar", "premolar", "canine", "incisor"})
    if (text == k) {
      t.kind = parse_tooth_kind(text);
      return t;
    }
  throw InputError(std::string(option) + " '" + text + "': give " + tooth_choices());
}

/// How a tooth reads in output: "36 (molar)" or "molar".
inline std::string tooth_name(const ToothArg& t) {
  return t.fdi ? std::to_string(*t.fdi) + " (" + std::string(to_string(t.kind)) + ")" : std::string(to_string(t.kind));
}

/// The --tooth check at parse time (a bad value is a usage error, exit 2, with the valid choices).
inline CLI::Validator tooth_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          parse_tooth_arg(v);
        } catch (const InputError& e) {
          return e.what();
        }
        return {};
      },
      "KIND|FDI", "tooth");
}

/// The shipped bur catalogue (data/burs.json, compiled into the CLI; docs/cli.md lists it).
inline const BurCatalogue& bur_catalogue() {
  static const BurCatalogue cat = parse_bur_catalogue(toothprep_bur_catalogue_json(), "the bur catalogue (data/burs.json)");
  return cat;
}

/// The --bur check at parse time: a catalogue code or a cutter description; otherwise the valid choices.
inline CLI::Validator bur_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          resolve_bur(bur_catalogue(), v);
        } catch (const InputError& e) {
          return e.what();
        }
        return {};
      },
      "CODE|KIND:d=..", "bur");
}

/// The --robot check at parse time: ur3e, ur5e, ur10e or dh:FILE (the DH file read and checked).
inline CLI::Validator robot_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          (void)pose::parse_robot_spec(v);
        } catch (const std::runtime_error& e) {  // InputError, or the DH file's IoError
          return e.what();
        }
        return {};
      },
      "ur3e|ur5e|ur10e|dh:FILE", "robot");
}

/// Worker threads at the CLI boundary: 0 = every hardware thread, 1 = the calling thread only.
inline int resolve_threads(int n) {
  if (n < 0) throw InputError("--threads " + std::to_string(n) + ": expected 0 (all hardware threads) or a count >= 1");
  if (n == 0) return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return n;
}

/// What a mesh of this size probably is in, when not millimetres: a tooth crown is about 5-25 mm across
/// and an arch scan at most about 150 mm, so a bounding-box diagonal far outside [2, 300] mm is a unit
/// mistake. Returns the hint ("" when the size is plausible).
inline std::string units_hint(double diagonal) {
  if (!(diagonal > 0)) return {};
  if (diagonal >= 2.0 && diagonal <= 300.0) return {};
  char b[200];
  if (diagonal < 2.0 && diagonal * 1000.0 >= 2.0 && diagonal * 1000.0 <= 300.0)
    std::snprintf(b, sizeof b, "the mesh looks like metres: scale by 1000?");
  else if (diagonal < 2.0 && diagonal * 25.4 >= 2.0 && diagonal * 25.4 <= 300.0)
    std::snprintf(b, sizeof b, "the mesh looks like inches: scale by 25.4?");
  else if (diagonal > 300.0 && diagonal / 1000.0 >= 2.0 && diagonal / 1000.0 <= 300.0)
    std::snprintf(b, sizeof b, "the mesh looks like micrometres: scale by 0.001?");
  else
    std::snprintf(b, sizeof b, "no tooth or scan is that size in millimetres");
  return b;
}

/// Reads a mesh and refuses what cannot be planned on (NaN, indices out of range, no faces, a size that
/// is not millimetres), naming the file; other validation findings are returned for the caller to report.
inline TriMesh<double> read_checked_mesh(const std::filesystem::path& path, const char* role) {
  if (!std::filesystem::exists(path)) throw IoError(path.string() + ": no such file (" + role + ")");
  TriMesh<double> m = read_mesh(path);
  if (m.F.rows() == 0) throw InputError(path.string() + ": the " + std::string(role) + " mesh has no faces");
  const auto rep = validate(m);
  if (!m.V.allFinite()) throw InputError(path.string() + ": the " + std::string(role) + " mesh has non-finite coordinates");
  (void)rep;
  const double diag = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  if (const std::string hint = units_hint(diag); !hint.empty()) {
    char b[120];
    std::snprintf(b, sizeof b, "%.4g", diag);
    throw InputError(path.string() + ": the " + std::string(role) + " mesh is " + b +
                     " across (bounding-box diagonal), but toothprep works in millimetres and a tooth is about 5-25 mm: " + hint);
  }
  return m;
}

}  // namespace toothprep::cli
