#pragma once
/// \file
/// Toolpath files: a versioned JSON document (schema in docs/toolpath-format.md) with a reader, and
/// the executor's CSV (scan frame) with a reader. Readers throw IoError naming the file and the problem.

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/planning/feeds.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

inline constexpr std::string_view kToolpathFormat = "toothprep.toolpath";
inline constexpr int kToolpathFormatVersion = 1;
/// The CSV header, exactly.
inline constexpr std::string_view kToolpathCsvHeader =
    "index,segment,x,y,z,axis_x,axis_y,axis_z,yaw_x,yaw_y,yaw_z,feed_mm_s,time_s";

/// Parses a segment name (entry, prefinishing, axial, transition, occlusal, exit, link); nullopt otherwise.
inline std::optional<Segment> parse_segment(std::string_view s) {
  for (Segment g : kAllSegments)
    if (to_string(g) == s) return g;
  return std::nullopt;
}

inline std::optional<CutterKind> parse_cutter_kind(std::string_view s) {
  for (CutterKind k : {CutterKind::flat, CutterKind::ball, CutterKind::bull, CutterKind::taper_flat, CutterKind::taper_round})
    if (to_string(k) == s) return k;
  return std::nullopt;
}

/// The JSON document of a toolpath (see docs/toolpath-format.md). Points stay in the tooth frame;
/// `X_ST` maps them to the scan frame. Stage summaries are recomputed from the points.
template <class S>
nlohmann::json toolpath_to_json(const Toolpath<S>& tp) {
  using nlohmann::json;
  json j;
  j["format"] = kToolpathFormat;
  j["version"] = kToolpathFormatVersion;
  j["units"] = {{"length", "mm"}, {"time", "s"}, {"feed", "mm/s"}, {"angle", "rad"}};
  j["frame"] = "tooth";
  j["tooth"] = to_string(tp.tooth);
  j["cutter"] = {{"kind", to_string(tp.cutter.kind)},
                 {"radius_mm", tp.cutter.radius_mm},
                 {"flute_length_mm", tp.cutter.flute_length_mm},
                 {"corner_radius_mm", tp.cutter.corner_radius_mm},
                 {"half_angle_rad", tp.cutter.half_angle_rad}};
  json X = json::array();
  const Eigen::Matrix<S, 4, 4> M = tp.X_ST.matrix();
  for (int r = 0; r < 4; ++r) X.push_back({double(M(r, 0)), double(M(r, 1)), double(M(r, 2)), double(M(r, 3))});
  j["X_ST"] = X;
  j["axis_T"] = {0.0, 0.0, 1.0};
  j["safe_point_T"] = {double(tp.safe_point_T.x()), double(tp.safe_point_T.y()), double(tp.safe_point_T.z())};
  const PathSummary<S> sum = summarize(tp);
  json stages = json::array();
  for (const auto& st : sum.stages)
    stages.push_back({{"segment", to_string(st.segment)}, {"points", st.points}, {"length_mm", double(st.length_mm)},
                      {"time_s", double(st.time_s)}, {"feed_mm_s", double(st.feed_mm_s)}});
  j["stages"] = stages;
  j["total_length_mm"] = double(sum.length_mm);
  j["total_time_s"] = double(tp.total_time_s());
  json prot = json::array();
  for (const auto& p : tp.protection_points)
    prot.push_back({{"index", p.index}, {"penetration_mm", double(p.penetration_mm)}});
  j["protection_points"] = prot;
  j["point_columns"] = {"x", "y", "z", "yaw_x", "yaw_y", "yaw_z", "segment", "feed_mm_s", "time_s", "layer", "contact"};
  json pts = json::array();
  for (const auto& q : tp.points)
    pts.push_back({double(q.p_T.x()), double(q.p_T.y()), double(q.p_T.z()), double(q.yaw_T.x()), double(q.yaw_T.y()),
                   double(q.yaw_T.z()), to_string(q.segment), double(q.feed_mm_s), double(q.time_s), q.layer, q.contact});
  j["points"] = pts;
  return j;
}

namespace planning::detail {
[[noreturn]] inline void json_fail(const std::string& source, const std::string& what) {
  throw IoError("toolpath JSON '" + source + "': " + what);
}
inline const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& source,
                                    const std::string& where) {
  if (!j.is_object() || !j.contains(key)) json_fail(source, where + ": missing \"" + key + "\"");
  return j.at(key);
}
inline double number(const nlohmann::json& j, const std::string& source, const std::string& where) {
  if (!j.is_number()) json_fail(source, where + ": expected a number");
  const double v = j.template get<double>();
  if (!std::isfinite(v)) json_fail(source, where + ": not finite");
  return v;
}
}  // namespace planning::detail

/// Reads the document written by `toolpath_to_json`. `source` names the input in error messages.
/// Throws IoError on a wrong format tag, an unsupported version, a missing or mistyped field, an
/// unknown segment, tooth or cutter kind, a non-rigid X_ST (rotation not orthonormal with determinant
/// +1, or last row not 0 0 0 1, both to 1e-6), a point row of the wrong length or a protection point
/// indexing past the points.
template <class S = double>
Toolpath<S> toolpath_from_json(const nlohmann::json& j, const std::string& source = "<json>") {
  using planning::detail::json_fail;
  using planning::detail::member;
  using planning::detail::number;
  if (!j.is_object()) json_fail(source, "the document is not a JSON object");
  const auto& fmt = member(j, "format", source, "document");
  if (!fmt.is_string() || fmt.template get<std::string>() != kToolpathFormat)
    json_fail(source, "\"format\" is not \"" + std::string(kToolpathFormat) + "\"");
  const auto& ver = member(j, "version", source, "document");
  if (!ver.is_number_integer() || ver.template get<int>() < 1 || ver.template get<int>() > kToolpathFormatVersion)
    json_fail(source, "unsupported \"version\" " + ver.dump() + " (this reader knows 1.." + std::to_string(kToolpathFormatVersion) + ")");
  Toolpath<S> tp;
  const auto& tooth = member(j, "tooth", source, "document");
  if (!tooth.is_string()) json_fail(source, "\"tooth\" is not a string");
  try {
    tp.tooth = parse_tooth_kind(tooth.template get<std::string>());
  } catch (const InputError& e) {
    json_fail(source, e.what());
  }
  const auto& cut = member(j, "cutter", source, "document");
  const auto& kind = member(cut, "kind", source, "cutter");
  if (!kind.is_string() || !parse_cutter_kind(kind.template get<std::string>()))
    json_fail(source, "cutter: unknown \"kind\" " + kind.dump());
  tp.cutter.kind = *parse_cutter_kind(kind.template get<std::string>());
  tp.cutter.radius_mm = number(member(cut, "radius_mm", source, "cutter"), source, "cutter.radius_mm");
  tp.cutter.flute_length_mm = number(member(cut, "flute_length_mm", source, "cutter"), source, "cutter.flute_length_mm");
  tp.cutter.corner_radius_mm = number(member(cut, "corner_radius_mm", source, "cutter"), source, "cutter.corner_radius_mm");
  tp.cutter.half_angle_rad = number(member(cut, "half_angle_rad", source, "cutter"), source, "cutter.half_angle_rad");
  if (!(tp.cutter.radius_mm > 0)) json_fail(source, "cutter.radius_mm must be positive");
  const auto& X = member(j, "X_ST", source, "document");
  if (!X.is_array() || X.size() != 4) json_fail(source, "\"X_ST\" is not a 4×4 array");
  Eigen::Matrix<S, 4, 4> M;
  for (int r = 0; r < 4; ++r) {
    if (!X[std::size_t(r)].is_array() || X[std::size_t(r)].size() != 4) json_fail(source, "\"X_ST\" is not a 4×4 array");
    for (int c = 0; c < 4; ++c)
      M(r, c) = S(number(X[std::size_t(r)][std::size_t(c)], source, "X_ST[" + std::to_string(r) + "][" + std::to_string(c) + "]"));
  }
  const Mat3<S> R = M.template topLeftCorner<3, 3>();
  if (!((R.transpose() * R - Mat3<S>::Identity()).cwiseAbs().maxCoeff() < S(1e-6)) || !(R.determinant() > 0))
    json_fail(source, "\"X_ST\" is not a rigid transform (its rotation is not orthonormal)");
  if (!((M.row(3) - Eigen::Matrix<S, 1, 4>(0, 0, 0, 1)).cwiseAbs().maxCoeff() < S(1e-6)))
    json_fail(source, "\"X_ST\" is not a rigid transform (its last row is not 0 0 0 1)");
  tp.X_ST.matrix() = M;
  tp.X_ST.makeAffine();  // exactly 0 0 0 1
  const auto& sp = member(j, "safe_point_T", source, "document");
  if (!sp.is_array() || sp.size() != 3) json_fail(source, "\"safe_point_T\" is not a 3-vector");
  for (int k = 0; k < 3; ++k) tp.safe_point_T[k] = S(number(sp[std::size_t(k)], source, "safe_point_T"));
  const auto& pts = member(j, "points", source, "document");
  if (!pts.is_array()) json_fail(source, "\"points\" is not an array");
  tp.points.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& row = pts[i];
    const std::string where = "points[" + std::to_string(i) + "]";
    if (!row.is_array() || row.size() != 11) json_fail(source, where + ": expected 11 values (see point_columns)");
    ToolpathPoint<S> q;
    for (int k = 0; k < 3; ++k) q.p_T[k] = S(number(row[std::size_t(k)], source, where));
    for (int k = 0; k < 3; ++k) q.yaw_T[k] = S(number(row[std::size_t(3 + k)], source, where));
    if (!row[6].is_string() || !parse_segment(row[6].template get<std::string>()))
      json_fail(source, where + ": unknown segment " + row[6].dump());
    q.segment = *parse_segment(row[6].template get<std::string>());
    q.feed_mm_s = S(number(row[7], source, where + ".feed_mm_s"));
    q.time_s = S(number(row[8], source, where + ".time_s"));
    if (!row[9].is_number_integer()) json_fail(source, where + ": layer is not an integer");
    q.layer = row[9].template get<int>();
    if (!row[10].is_boolean()) json_fail(source, where + ": contact is not a boolean");
    q.contact = row[10].template get<bool>();
    tp.points.push_back(q);
  }
  const auto& prot = member(j, "protection_points", source, "document");
  if (!prot.is_array()) json_fail(source, "\"protection_points\" is not an array");
  for (std::size_t i = 0; i < prot.size(); ++i) {
    const std::string where = "protection_points[" + std::to_string(i) + "]";
    const auto& idx = member(prot[i], "index", source, where);
    if (!idx.is_number_unsigned() || idx.template get<std::size_t>() >= tp.points.size())
      json_fail(source, where + ": index is not a valid point index");
    tp.protection_points.push_back({idx.template get<std::size_t>(), S(number(member(prot[i], "penetration_mm", source, where), source, where))});
  }
  return tp;
}

/// Writes the JSON document to `path` (2-space indented). Throws IoError when the file cannot be written.
template <class S>
void write_toolpath_json(const std::string& path, const Toolpath<S>& tp) {
  std::ofstream f(path);
  if (!f) throw IoError("toolpath JSON '" + path + "': cannot open for writing");
  f << toolpath_to_json(tp).dump(2) << '\n';
  if (!f) throw IoError("toolpath JSON '" + path + "': write failed");
}

/// Reads a JSON toolpath file. Throws IoError naming the file: unreadable, not JSON (with the parser's
/// byte position), or any problem `toolpath_from_json` reports.
template <class S = double>
Toolpath<S> read_toolpath_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw IoError("toolpath JSON '" + path + "': cannot open for reading");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    throw IoError("toolpath JSON '" + path + "': not valid JSON (byte " + std::to_string(e.byte) + "): " + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw IoError("toolpath JSON '" + path + "': not valid JSON: " + e.what());
  }
  return toolpath_from_json<S>(j, path);
}

/// The CSV text: the header `kToolpathCsvHeader`, then one row per point with x, y, z the bur tip
/// centre in the scan (input mesh) frame (mm), axis the unit bur axis tip → shank in the scan frame,
/// yaw the handpiece y axis in the scan frame (zeros until yaw framing), feed in mm/s and cumulative
/// time in s. Numbers with 17 significant digits (round-trip exact for double).
template <class S>
std::string toolpath_csv(const Toolpath<S>& tp) {
  std::string out(kToolpathCsvHeader);
  out += '\n';
  const Vec3<S> a = tp.axis_S();
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out += ',';
    out += buf;
  };
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const auto& q = tp.points[i];
    const Vec3<S> p = tp.p_S(i);
    const Vec3<S> y = tp.X_ST.linear() * q.yaw_T;
    out += std::to_string(i);
    out += ',';
    out += to_string(q.segment);
    for (int k = 0; k < 3; ++k) num(double(p[k]));
    for (int k = 0; k < 3; ++k) num(double(a[k]));
    for (int k = 0; k < 3; ++k) num(double(y[k]));
    num(double(q.feed_mm_s));
    num(double(q.time_s));
    out += '\n';
  }
  return out;
}

template <class S>
void write_toolpath_csv(const std::string& path, const Toolpath<S>& tp) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw IoError("toolpath CSV '" + path + "': cannot open for writing");
  f << toolpath_csv(tp);
  if (!f) throw IoError("toolpath CSV '" + path + "': write failed");
}

/// One CSV row as read back (scan frame).
struct ToolpathCsvRow {
  std::size_t index = 0;
  Segment segment = Segment::link;
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_S = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d yaw_S = Eigen::Vector3d::Zero();
  double feed_mm_s = 0;
  double time_s = 0;
};

/// Parses CSV text in the format of `toolpath_csv`. Throws IoError naming `source`, the line and the
/// problem (wrong header, wrong column count, a bad number, an unknown segment, indices out of order).
inline std::vector<ToolpathCsvRow> parse_toolpath_csv(std::string_view text, const std::string& source = "<csv>") {
  std::vector<ToolpathCsvRow> rows;
  std::size_t line_no = 0, pos = 0;
  auto fail = [&](const std::string& what) -> void {
    throw IoError("toolpath CSV '" + source + "' line " + std::to_string(line_no) + ": " + what);
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1) {
      if (line != kToolpathCsvHeader) fail("header is not '" + std::string(kToolpathCsvHeader) + "'");
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cols;
    std::size_t a = 0;
    while (true) {
      const std::size_t c = line.find(',', a);
      cols.emplace_back(line.substr(a, c == std::string_view::npos ? std::string_view::npos : c - a));
      if (c == std::string_view::npos) break;
      a = c + 1;
    }
    if (cols.size() != 13) fail("expected 13 columns, got " + std::to_string(cols.size()));
    auto num = [&](std::size_t k) {
      char* e = nullptr;
      const double v = std::strtod(cols[k].c_str(), &e);
      if (cols[k].empty() || e != cols[k].c_str() + cols[k].size() || !std::isfinite(v))
        fail("column " + std::to_string(k + 1) + " '" + cols[k] + "' is not a finite number");
      return v;
    };
    ToolpathCsvRow r;
    // The index is an integer: converting an arbitrary number to size_t is undefined when it is out of range.
    const auto [end_index, ec_index] = std::from_chars(cols[0].data(), cols[0].data() + cols[0].size(), r.index);
    if (cols[0].empty() || ec_index != std::errc{} || end_index != cols[0].data() + cols[0].size())
      fail("column 1 '" + cols[0] + "' is not an index (a non-negative integer)");
    if (r.index != rows.size()) fail("index " + cols[0] + " out of order");
    const auto seg = parse_segment(cols[1]);
    if (!seg) fail("unknown segment '" + cols[1] + "'");
    r.segment = *seg;
    r.p_S = {num(2), num(3), num(4)};
    r.axis_S = {num(5), num(6), num(7)};
    r.yaw_S = {num(8), num(9), num(10)};
    r.feed_mm_s = num(11);
    r.time_s = num(12);
    rows.push_back(r);
  }
  if (line_no == 0) {
    line_no = 1;
    fail("empty file (no header)");
  }
  return rows;
}

inline std::vector<ToolpathCsvRow> read_toolpath_csv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError("toolpath CSV '" + path + "': cannot open for reading");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_toolpath_csv(ss.str(), path);
}

}  // namespace toothprep
