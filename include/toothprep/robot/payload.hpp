#pragma once
/// \file
/// The payload the arm carries (handpiece, bur, flange adapter): mass and centre of gravity in the
/// flange frame, as the control program declares it with `set_payload` so that the controller's
/// collision detection and dynamics account for it.
///
/// Sources, in order of preference:
/// 1. a `"payload"` block in the handpiece JSON (pose/handpiece.hpp's file; the handpiece reader ignores
///    it): `{ "mass_kg": 0.112, "cog_mm": [0, 71.5, 27.8] }` with the centre of gravity in the
///    handpiece frame H — weigh the assembly and find its balance point;
/// 2. an estimate from the handpiece's solids (`estimate_payload`): the bur, head, neck and body at an
///    effective density of 5.0 g/cm³ (a hollow steel/brass handpiece with its turbine: a 65 g
///    contra-angle over its 12.5 cm³ envelope) and the extras (adapter, clamp) at 2.7 g/cm³ (solid
///    aluminium). The built-in handpiece comes to ≈ 0.11 kg. An estimate, to be replaced by a
///    measurement: UR's collision detection is tuned to the declared payload.
/// Frames: H handpiece (origin at the bur tip), F flange; `cog_F_mm` = X_FH · cog_H. Units kg, mm.

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/pose/handpiece.hpp"

namespace toothprep::robot {

struct Payload {
  double mass_kg = 0;
  Vec3<double> cog_F_mm = Vec3<double>::Zero();   ///< centre of gravity in the flange frame
  std::string source = "none";                    ///< where the values come from (for reports)
};

struct PayloadEstimateOptions {
  double handpiece_density_g_cm3 = 5.0;   ///< bur, head, neck, body (effective, hollow)
  double extras_density_g_cm3 = 2.7;      ///< adapter, clamps (aluminium)
};

/// Mass and centre of gravity from the handpiece solids (see the file comment).
inline Payload estimate_payload(const pose::HandpieceModel& hp, const PayloadEstimateOptions& o = {}) {
  double m_g = 0;
  Vec3<double> moment_H = Vec3<double>::Zero();
  const auto solids = pose::handpiece_solids(hp);
  const std::size_t n_extras = hp.extras.size();
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const auto& s = solids[i];
    const double v_mm3 = s.shape == pose::PartShape::cylinder ? std::numbers::pi * s.radius_mm * s.radius_mm * s.length_mm
                                                              : s.width_mm * s.height_mm * s.length_mm;
    const bool extra = i + n_extras >= solids.size();
    const double rho = extra ? o.extras_density_g_cm3 : o.handpiece_density_g_cm3;
    const double mg = rho * v_mm3 / 1000.0;
    m_g += mg;
    moment_H += mg * s.X_HP.translation();
  }
  Payload p;
  p.mass_kg = m_g / 1000.0;
  const Vec3<double> cog_H = m_g > 0 ? Vec3<double>(moment_H / m_g) : Vec3<double>::Zero();
  p.cog_F_mm = hp.X_FH() * cog_H;
  p.source = "estimated from the handpiece solids";
  return p;
}

/// The `"payload"` block of a handpiece JSON text, if present (nullopt if absent). InputError naming
/// `source` for a malformed block (mass not in (0, 5] kg, centre of gravity not three finite numbers).
inline std::optional<Payload> parse_payload_block(const std::string& text, const pose::HandpieceModel& hp,
                                                  const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("payload")) return std::nullopt;
  const auto& b = j.at("payload");
  if (!b.is_object()) throw InputError(source + ": payload must be an object {mass_kg, cog_mm}");
  if (!b.contains("mass_kg") || !b.at("mass_kg").is_number())
    throw InputError(source + ": payload.mass_kg must be a number");
  Payload p;
  p.mass_kg = b.at("mass_kg").get<double>();
  if (!(p.mass_kg > 0 && p.mass_kg <= 5.0))
    throw InputError(source + ": payload.mass_kg must be in (0, 5] kg, got " + std::to_string(p.mass_kg));
  if (!b.contains("cog_mm") || !b.at("cog_mm").is_array() || b.at("cog_mm").size() != 3)
    throw InputError(source + ": payload.cog_mm must be an array of 3 numbers (handpiece frame, mm)");
  Vec3<double> c;
  for (int i = 0; i < 3; ++i) {
    const auto& e = b.at("cog_mm").at(static_cast<std::size_t>(i));
    if (!e.is_number()) throw InputError(source + ": payload.cog_mm must be an array of 3 numbers");
    c[i] = e.get<double>();
  }
  if (!c.allFinite()) throw InputError(source + ": payload.cog_mm is not finite");
  p.cog_F_mm = hp.X_FH() * c;
  p.source = source + " (payload block)";
  return p;
}

/// The payload for a handpiece file: its payload block, else the estimate. IoError if unreadable.
inline Payload read_payload(const std::string& handpiece_path, const pose::HandpieceModel& hp) {
  std::ifstream f(handpiece_path, std::ios::binary);
  if (!f) throw IoError(handpiece_path + ": cannot open handpiece file");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (auto p = parse_payload_block(ss.str(), hp, handpiece_path)) return *p;
  return estimate_payload(hp);
}

}  // namespace toothprep::robot
