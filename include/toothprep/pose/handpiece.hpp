#pragma once
/// \file
/// The dental handpiece and its bur as simple solids in the handpiece frame H, and the TCP in the flange.
///
/// Frame H (see pose/yaw_frame.hpp): origin at the centre of the bur tip (the TCP), z = bur axis from
/// the tip toward the shank, y = perpendicular to z, as aligned as possible with the handpiece body
/// toward the robot flange (the paper's definition), x = y × z. All lengths mm.
///
/// Solids, from the tip up:
/// - flute: cylinder of the cutter's largest radius over [0, flute_length] on z (encloses ball, bull
///   and tapered tips: conservative);
/// - shank: cylinder of the shank radius over the exposed length above the flute, up to the head;
/// - head: cylinder coaxial with the bur, `head.diameter_mm` × `head.height_mm`, bottom face at the top
///   of the exposed shank;
/// - neck and body: each a cylinder (radius) or a box (width along x_H, height in the remaining
///   direction) between two points `from_mm` and `to_mm` given in H;
/// - extras: further cylinders or boxes (a flange adapter, a clamp, a camera), same form.
/// The flute, shank and head are symmetric about the bur axis, so their clearance does not depend on
/// the yaw (`yaw_invariant`); only the neck, body and extras move when the yaw changes.
///
/// JSON (see data/handpiece/default.json and docs/handpiece.md):
/// \code
/// { "name": "...",
///   "bur":  { "tip": "flat:d=1.0,l=4.0", "shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5.0 },
///   "head": { "diameter_mm": 10.5, "height_mm": 13.0 },
///   "neck": { "shape": "cylinder", "radius_mm": 4.0, "from_mm": [0,0,15.5], "to_mm": [0,25,19.9] },
///   "body": { "shape": "box", "width_mm": 13, "height_mm": 13, "from_mm": [...], "to_mm": [...] },
///   "extras": [ { "name": "adapter", "shape": "box", ... } ],
///   "X_HF": { "translation_mm": [0,113,35.4], "rpy_deg": [100,0,0] } }
/// \endcode
/// `X_HF` is the flange in H; alternatively give `X_FH` (the TCP in the flange, what a UR controller
/// takes as "TCP offset"). Either as `{translation_mm, rpy_deg}` with R = Rz(yaw) Ry(pitch) Rx(roll) and
/// rpy_deg = [roll, pitch, yaw], or as `{ "matrix": [16 numbers, row-major, mm] }` (checked rigid).
/// The bur tip uses the CLI's cutter syntax (contact/cutter_spec.hpp). Every length, coordinate and
/// translation must be finite and at most `kHandpieceMaxMm` (10 m) in magnitude, so that no solid
/// derived from the model overflows.

#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/pose/registration.hpp"

namespace toothprep::pose {

/// The largest length, coordinate or translation (mm, in magnitude) a handpiece file may give.
inline constexpr double kHandpieceMaxMm = 1.0e4;

enum class PartShape { cylinder, box };

/// A cylinder or a box between two points in H.
struct HandpiecePart {
  std::string name;
  PartShape shape = PartShape::cylinder;
  Vec3<double> from_mm = Vec3<double>::Zero();
  Vec3<double> to_mm = Vec3<double>::UnitZ();
  double radius_mm = 1.0;   ///< cylinder
  double width_mm = 1.0;    ///< box: extent along x_H projected ⟂ the axis
  double height_mm = 1.0;   ///< box: extent in the third direction
  friend bool operator==(const HandpiecePart&, const HandpiecePart&) = default;
};

struct BurGeometry {
  CutterSpec tip;                      ///< kind, tip radius, flute length (mm)
  std::string tip_text = "flat:d=1.0,l=4.0";   ///< the spec as written (for round trips)
  double shank_diameter_mm = 1.6;      ///< FG (friction grip) shank
  double shank_exposed_length_mm = 5.0;   ///< from the top of the flute to the head's lower face
};

struct HeadGeometry {
  double diameter_mm = 10.5;
  double height_mm = 13.0;
};

struct HandpieceModel {
  std::string name = "unnamed";
  BurGeometry bur;
  HeadGeometry head;
  HandpiecePart neck;
  HandpiecePart body;
  std::vector<HandpiecePart> extras;
  Isometry3<double> X_HF = Isometry3<double>::Identity();   ///< robot flange in the handpiece frame

  /// The TCP (bur tip, frame H) in the flange: what the robot is given as TCP offset.
  Isometry3<double> X_FH() const { return X_HF.inverse(Eigen::Isometry); }
  /// Height of the head's lower face above the tip, mm.
  double exposed_bur_length_mm() const { return bur.tip.flute_length_mm + bur.shank_exposed_length_mm; }
};

/// One solid ready for a collision library: a cylinder (axis = local z, centred) or a box (centred),
/// placed by X_HP in the handpiece frame.
struct PartSolid {
  std::string name;
  PartShape shape = PartShape::cylinder;
  Isometry3<double> X_HP = Isometry3<double>::Identity();
  double radius_mm = 0;               ///< cylinder
  double length_mm = 0;               ///< along local z (both shapes)
  double width_mm = 0, height_mm = 0; ///< box: local x, local y
  bool yaw_invariant = false;         ///< coaxial with the bur: unaffected by the yaw
  /// The largest distance of a point of the solid from the bur axis's origin (tip), mm; bounds how
  /// far the solid moves for a given rotation of H about the tip.
  double max_radius_from_tip_mm = 0;
};

namespace detail {

inline double cutter_max_radius(const CutterSpec& c) {
  double r = c.radius_mm;
  if (c.kind == CutterKind::taper_flat) r = c.radius_mm + c.flute_length_mm * std::tan(c.half_angle_rad);
  if (c.kind == CutterKind::taper_round) r = c.corner_radius_mm + c.flute_length_mm * std::tan(c.half_angle_rad);
  if (c.kind == CutterKind::ball) r = c.radius_mm;
  return r;
}

inline PartSolid solid_between(const HandpiecePart& p) {
  PartSolid s;
  s.name = p.name;
  s.shape = p.shape;
  const Vec3<double> d = p.to_mm - p.from_mm;
  s.length_mm = d.norm();
  const Vec3<double> z = d / s.length_mm;
  Vec3<double> x = Vec3<double>::UnitX() - z.x() * z;
  if (x.norm() < 1e-9) x = Vec3<double>::UnitY() - z.y() * z;
  x.normalize();
  s.X_HP.linear().col(0) = x;
  s.X_HP.linear().col(1) = z.cross(x);
  s.X_HP.linear().col(2) = z;
  s.X_HP.translation() = 0.5 * (p.from_mm + p.to_mm);
  s.radius_mm = p.radius_mm;
  s.width_mm = p.width_mm;
  s.height_mm = p.height_mm;
  const double cross = p.shape == PartShape::cylinder ? p.radius_mm : 0.5 * std::hypot(p.width_mm, p.height_mm);
  s.max_radius_from_tip_mm = std::max(p.from_mm.norm(), p.to_mm.norm()) + cross;
  return s;
}

inline PartSolid coaxial_cylinder(std::string name, double r, double z0, double z1) {
  HandpiecePart p{std::move(name), PartShape::cylinder, Vec3<double>(0, 0, z0), Vec3<double>(0, 0, z1), r};
  PartSolid s = solid_between(p);
  s.X_HP.linear().setIdentity();
  s.yaw_invariant = true;
  return s;
}

}  // namespace detail

/// The solids of the bur and handpiece in H: flute, shank, head, neck, body, then the extras.
/// Zero-length or zero-radius parts (e.g. shank_exposed_length_mm = 0) are left out.
inline std::vector<PartSolid> handpiece_solids(const HandpieceModel& m) {
  std::vector<PartSolid> out;
  const double lf = m.bur.tip.flute_length_mm, zh = m.exposed_bur_length_mm();
  if (lf > 0) out.push_back(detail::coaxial_cylinder("flute", detail::cutter_max_radius(m.bur.tip), 0, lf));
  if (m.bur.shank_exposed_length_mm > 0)
    out.push_back(detail::coaxial_cylinder("shank", 0.5 * m.bur.shank_diameter_mm, lf, zh));
  out.push_back(detail::coaxial_cylinder("head", 0.5 * m.head.diameter_mm, zh, zh + m.head.height_mm));
  for (const HandpiecePart* p : {&m.neck, &m.body}) out.push_back(detail::solid_between(*p));
  for (const auto& p : m.extras) out.push_back(detail::solid_between(p));
  return out;
}

namespace detail {

[[noreturn]] inline void hp_error(const std::string& src, const std::string& what) {
  throw InputError(src + ": " + what);
}

inline double hp_positive(const nlohmann::json& j, const char* key, const std::string& src, const std::string& ctx) {
  if (!j.contains(key)) hp_error(src, ctx + "." + key + " is missing");
  if (!j.at(key).is_number()) hp_error(src, ctx + "." + key + " must be a number");
  const double v = j.at(key).get<double>();
  if (!(v > 0) || !std::isfinite(v)) hp_error(src, ctx + "." + key + " must be positive, got " + std::to_string(v));
  if (v > kHandpieceMaxMm) hp_error(src, ctx + "." + key + " must be at most 10000 mm, got " + std::to_string(v));
  return v;
}

inline Vec3<double> hp_vec3(const nlohmann::json& j, const char* key, const std::string& src, const std::string& ctx) {
  if (!j.contains(key) || !j.at(key).is_array() || j.at(key).size() != 3)
    hp_error(src, ctx + "." + key + " must be an array of 3 numbers");
  Vec3<double> v;
  for (int i = 0; i < 3; ++i) {
    const auto& e = j.at(key).at(static_cast<std::size_t>(i));
    if (!e.is_number()) hp_error(src, ctx + "." + key + " must be an array of 3 numbers");
    v[i] = e.get<double>();
  }
  if (!v.allFinite()) hp_error(src, ctx + "." + key + " is not finite");
  if (v.cwiseAbs().maxCoeff() > kHandpieceMaxMm) hp_error(src, ctx + "." + key + " has a coordinate beyond 10000 mm");
  return v;
}

inline HandpiecePart hp_part(const nlohmann::json& j, const std::string& name, const std::string& src) {
  if (!j.is_object()) hp_error(src, name + " must be an object");
  HandpiecePart p;
  p.name = j.contains("name") ? j.at("name").get<std::string>() : name;
  const std::string shape = j.contains("shape") ? j.at("shape").get<std::string>() : "cylinder";
  if (shape == "cylinder") {
    p.shape = PartShape::cylinder;
    p.radius_mm = hp_positive(j, "radius_mm", src, name);
  } else if (shape == "box") {
    p.shape = PartShape::box;
    p.width_mm = hp_positive(j, "width_mm", src, name);
    p.height_mm = hp_positive(j, "height_mm", src, name);
  } else {
    hp_error(src, name + ".shape '" + shape + "' unknown (cylinder or box)");
  }
  p.from_mm = hp_vec3(j, "from_mm", src, name);
  p.to_mm = hp_vec3(j, "to_mm", src, name);
  if ((p.to_mm - p.from_mm).norm() < 1e-9) hp_error(src, name + ": from_mm and to_mm coincide");
  return p;
}

inline Mat3<double> rpy_deg(const Vec3<double>& rpy) {
  const double k = std::numbers::pi / 180;
  return (Eigen::AngleAxisd(rpy[2] * k, Vec3<double>::UnitZ()) * Eigen::AngleAxisd(rpy[1] * k, Vec3<double>::UnitY()) *
          Eigen::AngleAxisd(rpy[0] * k, Vec3<double>::UnitX()))
      .toRotationMatrix();
}

inline Isometry3<double> hp_transform(const nlohmann::json& j, const std::string& key, const std::string& src) {
  if (!j.is_object()) hp_error(src, key + " must be an object");
  if (j.contains("matrix")) {
    const auto& a = j.at("matrix");
    if (!a.is_array() || a.size() != 16) hp_error(src, key + ".matrix must hold 16 numbers (row-major 4x4)");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        const auto& e = a.at(static_cast<std::size_t>(4 * r + c));
        if (!e.is_number()) hp_error(src, key + ".matrix must hold 16 numbers (row-major 4x4)");
        M(r, c) = e.get<double>();
      }
    const Isometry3<double> X = rigid_from_matrix(M, src + ": " + key);
    if (X.translation().cwiseAbs().maxCoeff() > kHandpieceMaxMm) hp_error(src, key + ".matrix translates beyond 10000 mm");
    return X;
  }
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() = hp_vec3(j, "translation_mm", src, key);
  X.linear() = j.contains("rpy_deg") ? rpy_deg(hp_vec3(j, "rpy_deg", src, key)) : Mat3<double>::Identity();
  return X;
}

}  // namespace detail

/// Parses a handpiece model from JSON text; `source` names it in messages. Throws InputError naming
/// the source and the key at fault.
inline HandpieceModel parse_handpiece(const std::string& text, const std::string& source = "handpiece") {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + e.what() + ")");
  }
  using namespace detail;
  try {
    HandpieceModel m;
    if (!j.is_object()) hp_error(source, "the top level must be an object");
    m.name = j.value("name", std::string("unnamed"));
    if (!j.contains("bur")) hp_error(source, "bur is missing");
    const auto& b = j.at("bur");
    m.bur.tip_text = b.value("tip", std::string("flat:d=1.0,l=4.0"));
    try {
      m.bur.tip = parse_cutter_spec(m.bur.tip_text);
    } catch (const InputError& e) {
      hp_error(source, std::string("bur.tip: ") + e.what());
    }
    if (m.bur.tip.radius_mm > kHandpieceMaxMm || m.bur.tip.flute_length_mm > kHandpieceMaxMm)
      hp_error(source, "bur.tip: dimensions beyond 10000 mm");
    m.bur.shank_diameter_mm = hp_positive(b, "shank_diameter_mm", source, "bur");
    if (!b.contains("shank_exposed_length_mm") || !b.at("shank_exposed_length_mm").is_number() ||
        !(b.at("shank_exposed_length_mm").get<double>() >= 0) || !(b.at("shank_exposed_length_mm").get<double>() <= kHandpieceMaxMm))
      hp_error(source, "bur.shank_exposed_length_mm must be a number in [0, 10000] mm");
    m.bur.shank_exposed_length_mm = b.at("shank_exposed_length_mm").get<double>();
    if (!j.contains("head")) hp_error(source, "head is missing");
    m.head.diameter_mm = hp_positive(j.at("head"), "diameter_mm", source, "head");
    m.head.height_mm = hp_positive(j.at("head"), "height_mm", source, "head");
    if (!j.contains("neck")) hp_error(source, "neck is missing");
    if (!j.contains("body")) hp_error(source, "body is missing");
    m.neck = hp_part(j.at("neck"), "neck", source);
    m.body = hp_part(j.at("body"), "body", source);
    if (j.contains("extras")) {
      if (!j.at("extras").is_array()) hp_error(source, "extras must be an array");
      std::size_t k = 0;
      for (const auto& e : j.at("extras")) m.extras.push_back(hp_part(e, "extras[" + std::to_string(k++) + "]", source));
    }
    if (j.contains("X_HF") == j.contains("X_FH")) hp_error(source, "give exactly one of X_HF (flange in handpiece) or X_FH (TCP in flange)");
    m.X_HF = j.contains("X_HF") ? hp_transform(j.at("X_HF"), "X_HF", source)
                                : hp_transform(j.at("X_FH"), "X_FH", source).inverse(Eigen::Isometry);
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": " + e.what());
  }
}

/// Reads a handpiece JSON file. IoError if it cannot be opened; InputError for bad content.
inline HandpieceModel read_handpiece(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open handpiece file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_handpiece(ss.str(), path);
}

/// The built-in default, equal to data/handpiece/default.json (tested): a standard-head high-speed
/// (air turbine) contra-angle handpiece with an SF-10-like flat-end bur (Ø1.0 mm, 4 mm flute, FG shank
/// Ø1.6 mm, 5 mm exposed), head Ø10.5 × 13 mm, neck Ø8 mm and body Ø13 mm rising 10° from the
/// perpendicular to the bur axis (the 100° contra angle), clamped in a 30 × 30 × 18 mm adapter whose end
/// face is the UR3e flange: the flange sits 113 mm along y_H and 35.4 mm up the bur axis from the tip,
/// with its z axis pointing back along the body toward the tip (R_HF = Rx(100°)). See docs/handpiece.md.
inline HandpieceModel default_handpiece() {
  HandpieceModel m;
  m.name = "standard high-speed contra-angle on UR3e flange adapter";
  m.bur.tip_text = "flat:d=1.0,l=4.0";
  m.bur.tip = parse_cutter_spec(m.bur.tip_text);
  m.bur.shank_diameter_mm = 1.6;
  m.bur.shank_exposed_length_mm = 5.0;
  m.head = {10.5, 13.0};
  m.neck = {"neck", PartShape::cylinder, Vec3<double>(0, 0, 15.5), Vec3<double>(0, 25, 19.9), 4.0, 1.0, 1.0};
  m.body = {"body", PartShape::cylinder, Vec3<double>(0, 25, 19.9), Vec3<double>(0, 100, 33.1), 6.5, 1.0, 1.0};
  m.extras = {{"adapter", PartShape::box, Vec3<double>(0, 95, 32.2), Vec3<double>(0, 113, 35.4), 1.0, 30.0, 30.0}};
  m.X_HF = Isometry3<double>::Identity();
  m.X_HF.translation() << 0, 113, 35.4;
  m.X_HF.linear() = detail::rpy_deg(Vec3<double>(100, 0, 0));
  return m;
}

}  // namespace toothprep::pose
