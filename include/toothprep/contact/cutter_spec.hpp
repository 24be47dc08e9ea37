#pragma once
/// \file
/// A run-time description of a bur, as the CLI, the toolpath files and the simulation carry it.
/// The exact contact kernels use the compile-time cutter types in `contact/cutters.hpp`;
/// `visit_cutter(spec, f)` there maps a spec onto them.

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "toothprep/core/error.hpp"

namespace toothprep {

enum class CutterKind {
  flat,         ///< flat-end cylinder (the paper's SF-10: radius 0.5 mm)
  ball,         ///< ball-end: a hemisphere of radius `radius_mm` on a cylinder
  bull,         ///< corner-radius (toroidal) end: cylinder radius `radius_mm`, corner `corner_radius_mm`
  taper_flat,   ///< conical flank, flat tip of radius `radius_mm`, half angle `half_angle_rad`
  taper_round,  ///< conical flank on a spherical tip of radius `corner_radius_mm` (round-end taper diamond)
};

/// Radii in mm, angles in rad. `radius_mm` is the tip radius (flat, bull, taper_flat), the ball radius
/// (ball), or unused for taper_round, whose tip sphere is `corner_radius_mm`.
struct CutterSpec {
  CutterKind kind = CutterKind::flat;
  double radius_mm = 0.5;
  double flute_length_mm = 4.0;
  double corner_radius_mm = 0.0;
  double half_angle_rad = 0.0;
};

/// The bur's shank above the flute, modelled as a cylinder: radius and exposed length (from the top
/// of the flute to the handpiece head), mm. Defaults: the FG (friction-grip) shank of the default
/// handpiece (data/handpiece/default.json: 1.6 mm diameter, 5 mm exposed). Length or radius 0: no shank.
struct BurShank {
  double radius_mm = 0.8;
  double length_mm = 5.0;
  friend bool operator==(const BurShank&, const BurShank&) = default;
};

inline std::string_view to_string(CutterKind k) {
  switch (k) {
    case CutterKind::flat: return "flat";
    case CutterKind::ball: return "ball";
    case CutterKind::bull: return "bull";
    case CutterKind::taper_flat: return "taper_flat";
    case CutterKind::taper_round: return "taper_round";
  }
  return "unknown";
}

/// Parses the CLI form `kind:key=value,...`, e.g. `flat:d=1.0,l=4.0`, `ball:d=1.2`,
/// `bull:d=1.0,rc=0.2`, `taper_flat:d=0.8,angle=3`, `taper_round:d=0.8,angle=3`.
/// Keys: d (tip diameter, mm), l (flute length, mm), rc (corner radius, mm), angle (half angle, degrees).
/// Throws InputError naming the bad part.
inline CutterSpec parse_cutter_spec(std::string_view text) {
  CutterSpec c;
  const auto colon = text.find(':');
  const std::string_view kind = text.substr(0, colon);
  if (kind == "flat") c.kind = CutterKind::flat;
  else if (kind == "ball") c.kind = CutterKind::ball;
  else if (kind == "bull") c.kind = CutterKind::bull;
  else if (kind == "taper_flat") c.kind = CutterKind::taper_flat;
  else if (kind == "taper_round") c.kind = CutterKind::taper_round;
  else throw InputError("bur '" + std::string(text) + "': unknown kind '" + std::string(kind) +
                        "' (expected flat, ball, bull, taper_flat or taper_round)");
  double d = 2 * c.radius_mm;
  double angle_deg = 0;
  if (colon != std::string_view::npos) {
    std::string_view rest = text.substr(colon + 1);
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      const std::string_view kv = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      const auto eq = kv.find('=');
      if (eq == std::string_view::npos)
        throw InputError("bur '" + std::string(text) + "': expected key=value, got '" + std::string(kv) + "'");
      const std::string_view key = kv.substr(0, eq), val = kv.substr(eq + 1);
      double x = 0;
      const auto [p, ec] = std::from_chars(val.data(), val.data() + val.size(), x);
      if (ec != std::errc{} || p != val.data() + val.size() || !std::isfinite(x))
        throw InputError("bur '" + std::string(text) + "': '" + std::string(val) + "' is not a number");
      if (key == "d") d = x;
      else if (key == "l") c.flute_length_mm = x;
      else if (key == "rc") c.corner_radius_mm = x;
      else if (key == "angle") angle_deg = x;
      else throw InputError("bur '" + std::string(text) + "': unknown key '" + std::string(key) + "' (d, l, rc, angle)");
    }
  }
  c.radius_mm = d / 2;
  c.half_angle_rad = angle_deg * 3.14159265358979323846 / 180.0;
  if (c.kind == CutterKind::ball) c.corner_radius_mm = c.radius_mm;
  if (c.kind == CutterKind::taper_round && c.corner_radius_mm <= 0) c.corner_radius_mm = c.radius_mm;
  if (!(c.radius_mm > 0) || !(c.flute_length_mm > 0) || c.corner_radius_mm < 0 || c.corner_radius_mm > c.radius_mm + 1e-12 ||
      c.half_angle_rad < 0 || c.half_angle_rad >= 3.14159265358979323846 / 4)
    throw InputError("bur '" + std::string(text) + "': dimensions out of range (d > 0, l > 0, 0 <= rc <= d/2, 0 <= angle < 45)");
  return c;
}

}  // namespace toothprep
