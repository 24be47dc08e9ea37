// Toolpath JSON harness: read_toolpath_json on a file holding the input (the reader takes a path, so
// each input is written to a scratch file first). A refusal must be an IoError naming the file. An
// accepted toolpath must have finite points, yaws, feeds and times, a positive finite cutter radius,
// a rigid X_ST (docs/toolpath-format.md: orthonormal rotation, determinant +1, last row 0 0 0 1),
// protection points indexing the points, and must come back unchanged through toolpath_to_json,
// its text and toolpath_from_json.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/planning/toolpath_io.hpp"

namespace toothprep_fuzz {
namespace {

constexpr std::string_view kToolpath = "toolpath_json";

/// A per-process scratch file, removed at exit.
const std::string& scratch_path() {
  struct File {
    std::string path =
        (std::filesystem::temp_directory_path() / ("toothprep_fuzz_toolpath_" + std::to_string(::getpid()) + ".json")).string();
    ~File() { std::remove(path.c_str()); }
  };
  static const File f;
  return f.path;
}

std::string toolpath_problem(const toothprep::Toolpath<double>& tp) {
  if (!(std::isfinite(tp.cutter.radius_mm) && tp.cutter.radius_mm > 0)) return "the cutter radius is not positive and finite";
  if (!std::isfinite(tp.cutter.flute_length_mm) || !std::isfinite(tp.cutter.corner_radius_mm) ||
      !std::isfinite(tp.cutter.half_angle_rad))
    return "a cutter dimension is not finite";
  if (auto problem = rigid_problem(tp.X_ST.matrix(), 1e-6); !problem.empty()) return "X_ST: " + problem;
  if (!tp.safe_point_T.allFinite()) return "the safe point is not finite";
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const auto& q = tp.points[i];
    if (!q.p_T.allFinite() || !q.yaw_T.allFinite() || !std::isfinite(q.feed_mm_s) || !std::isfinite(q.time_s))
      return "point " + std::to_string(i) + " is not finite";
  }
  for (const auto& p : tp.protection_points) {
    if (p.index >= tp.points.size()) return "a protection point indexes past the points";
    if (!std::isfinite(p.penetration_mm)) return "a protection point's penetration is not finite";
  }
  return {};
}

std::string same_toolpath_problem(const toothprep::Toolpath<double>& a, const toothprep::Toolpath<double>& b) {
  if (a.tooth != b.tooth || a.cutter.kind != b.cutter.kind || a.cutter.radius_mm != b.cutter.radius_mm ||
      a.cutter.flute_length_mm != b.cutter.flute_length_mm || a.cutter.corner_radius_mm != b.cutter.corner_radius_mm ||
      a.cutter.half_angle_rad != b.cutter.half_angle_rad)
    return "the tooth or the cutter changed";
  if (a.X_ST.matrix() != b.X_ST.matrix() || a.safe_point_T != b.safe_point_T) return "X_ST or the safe point changed";
  if (a.points.size() != b.points.size() || a.protection_points.size() != b.protection_points.size())
    return "the number of points or protection points changed";
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const auto &p = a.points[i], &q = b.points[i];
    if (p.p_T != q.p_T || p.yaw_T != q.yaw_T || p.segment != q.segment || p.feed_mm_s != q.feed_mm_s || p.time_s != q.time_s ||
        p.layer != q.layer || p.contact != q.contact)
      return "point " + std::to_string(i) + " changed";
  }
  for (std::size_t i = 0; i < a.protection_points.size(); ++i)
    if (a.protection_points[i].index != b.protection_points[i].index ||
        a.protection_points[i].penetration_mm != b.protection_points[i].penetration_mm)
      return "protection point " + std::to_string(i) + " changed";
  return {};
}

}  // namespace

int toolpath_json(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratch_path();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) violated(kToolpath, "cannot write the scratch file " + path);
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  toothprep::Toolpath<double> tp;
  if (!accepted<toothprep::IoError>(kToolpath, "toolpath JSON '" + path + "': ",
                                    [&] { tp = toothprep::read_toolpath_json<double>(path); }))
    return 0;
  require_none(kToolpath, toolpath_problem(tp));
  const std::string text = toothprep::toolpath_to_json(tp).dump();
  const auto back = toothprep::toolpath_from_json<double>(nlohmann::json::parse(text), "round-trip.json");
  require_none(kToolpath, same_toolpath_problem(tp, back));
  return 0;
}

}  // namespace toothprep_fuzz
