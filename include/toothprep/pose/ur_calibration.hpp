#pragma once
/// \file
/// A UR arm's factory calibration as its controller reports it (the primary/secondary client
/// interface's kinematics information: per-joint checksums and the calibrated DH values θ, a, d, α),
/// turned into a `DhModel` seeded by the nominal arm, and checked.
///
/// Every UR arm is calibrated at the factory; its controller computes `actual_TCP_pose` and
/// `get_inverse_kin` from the calibrated table, not from the published nominal one. The two differ by
/// up to millimetres at the tool. A calibrated table may express nearly parallel axes (joints 2–4)
/// with large compensating d and θ values; the DH model handles that (it works on the chain, seeded by
/// the nominal arm's analytic branches).
///
/// Checksums: the controller sends one 32-bit checksum per joint. How UR computes them is not
/// published, so they cannot be recomputed from the DH values; they identify the calibration. A
/// calibration is trusted when it matches the one recorded for this arm at commissioning (a DH file
/// with a `checksum` line, written by `toothprep-ur3e --save-calibration`): `compare_calibration`
/// names every difference. Without a record, the live values are used and the caller says that the
/// checksum was not verified.
///
/// Units: the controller's values are metres and radians (`*_m`, `*_rad`); the model is in mm.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/ur_kinematics.hpp"

namespace toothprep::pose {

/// The kinematics information of a UR controller (as received; SI units).
struct UrCalibration {
  std::array<std::uint32_t, 6> checksum{};
  std::array<double, 6> theta_rad{};
  std::array<double, 6> a_m{};
  std::array<double, 6> d_m{};
  std::array<double, 6> alpha_rad{};
  std::uint32_t calibration_status = 0;   ///< reported as received (UR does not document its values)
  friend bool operator==(const UrCalibration&, const UrCalibration&) = default;
};

/// The nominal arm's table in the controller's form (checksums as given).
inline UrCalibration nominal_calibration(const UrModel<double>& ur, const std::array<std::uint32_t, 6>& checksum = {}) {
  const auto dh = dh_model_of(ur);
  UrCalibration c;
  c.checksum = checksum;
  for (std::size_t i = 0; i < 6; ++i) {
    c.theta_rad[i] = dh.joints[i].theta_rad;
    c.a_m[i] = dh.joints[i].a_mm / 1000.0;
    c.d_m[i] = dh.joints[i].d_mm / 1000.0;
    c.alpha_rad[i] = dh.joints[i].alpha_rad;
  }
  return c;
}

/// The calibrated arm: the controller's DH table (converted to mm), the nominal arm's joint limits, and
/// the nominal arm as the seed of every IK branch. `name` defaults to "<nominal> (calibrated)".
inline DhModel<double> calibrated_model(const UrModel<double>& nominal, const UrCalibration& c, std::string name = {}) {
  DhModel<double> m;
  for (std::size_t i = 0; i < 6; ++i)
    m.joints[i] = DhJoint<double>{c.a_m[i] * 1000.0, c.d_m[i] * 1000.0, c.alpha_rad[i], c.theta_rad[i]};
  m.limits = nominal.limits;
  m.seed = nominal;
  m.name = name.empty() ? std::string(nominal.name) + " (calibrated)" : std::move(name);
  return m;
}

/// The calibration in the controller's form from a DH model (inverse of `calibrated_model`).
inline UrCalibration calibration_of(const DhModel<double>& m, const std::array<std::uint32_t, 6>& checksum) {
  UrCalibration c;
  c.checksum = checksum;
  for (std::size_t i = 0; i < 6; ++i) {
    c.theta_rad[i] = m.joints[i].theta_rad;
    c.a_m[i] = m.joints[i].a_mm / 1000.0;
    c.d_m[i] = m.joints[i].d_mm / 1000.0;
    c.alpha_rad[i] = m.joints[i].alpha_rad;
  }
  return c;
}

/// How far two arms' flanges are apart over a fixed, deterministic set of 343 configurations
/// (q1..q3 and q5 on a grid over ±π·0.9, q4 and q6 varied with them).
struct KinematicsDeviation {
  double max_position_mm = 0;
  double max_rotation_rad = 0;
  JointVector<double> q_worst = JointVector<double>::Zero();   ///< where the position differs most
};

template <RobotModel A, RobotModel B>
KinematicsDeviation kinematics_deviation(const A& a, const B& b) {
  KinematicsDeviation d;
  const double g[7] = {-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9};
  const double pi = std::numbers::pi;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 7; ++k) {
        JointVector<double> q;
        q << g[i] * pi, g[j] * pi, g[k] * pi, g[(i + j) % 7] * pi, g[(j + k) % 7] * pi + 0.1, g[(i + k) % 7] * pi;
        const Isometry3<double> Xa = forward(a, q), Xb = forward(b, q);
        const double dp = (Xa.translation() - Xb.translation()).norm();
        const double dr = Eigen::AngleAxisd(Xa.linear().transpose() * Xb.linear()).angle();
        if (dp > d.max_position_mm) {
          d.max_position_mm = dp;
          d.q_worst = q;
        }
        d.max_rotation_rad = std::max(d.max_rotation_rad, dr);
      }
  return d;
}

/// Limits for `check_calibration`: a factory calibration corrects the flange by about a millimetre;
/// more means another arm model, a corrupt message or a wrong unit.
struct CalibrationCheckOptions {
  double max_position_mm = 5.0;
  double max_rotation_rad = 0.02;
};

/// Checks a received calibration against the nominal arm: every value finite, the calibrated flange
/// within the limits of the nominal one over `kinematics_deviation`'s configurations. Returns an empty
/// string if it passes, else the problem in words (naming the joint and value, or the deviation).
inline std::string check_calibration(const UrModel<double>& nominal, const UrCalibration& c,
                                     const CalibrationCheckOptions& o = {}, KinematicsDeviation* dev = nullptr) {
  const char* names[4] = {"theta", "a", "d", "alpha"};
  const std::array<double, 6>* v[4] = {&c.theta_rad, &c.a_m, &c.d_m, &c.alpha_rad};
  for (int k = 0; k < 4; ++k)
    for (std::size_t i = 0; i < 6; ++i)
      if (!std::isfinite((*v[k])[i]))
        return "joint " + std::to_string(i + 1) + " " + names[k] + " is not a finite number";
  const auto d = kinematics_deviation(nominal, calibrated_model(nominal, c));
  if (dev) *dev = d;
  char b[320];
  if (!(d.max_position_mm <= o.max_position_mm) || !(d.max_rotation_rad <= o.max_rotation_rad)) {
    std::snprintf(b, sizeof b,
                  "the calibrated kinematics differ from a nominal %s by up to %.3f mm and %.4f rad at the flange "
                  "(a factory calibration corrects ~1 mm; limits %.1f mm, %.3f rad): another arm model, or a corrupt "
                  "message",
                  std::string(nominal.name).c_str(), d.max_position_mm, d.max_rotation_rad, o.max_position_mm,
                  o.max_rotation_rad);
    return b;
  }
  return {};
}

/// Compares the calibration a controller reports with the one recorded for this arm: every checksum
/// and every DH value (to `value_tolerance`, relative to 1 m / 1 rad). Empty if they agree, else the
/// differences in words.
inline std::string compare_calibration(const UrCalibration& live, const UrCalibration& recorded,
                                       double value_tolerance = 1e-9) {
  std::string out;
  for (std::size_t i = 0; i < 6; ++i)
    if (live.checksum[i] != recorded.checksum[i]) {
      char b[160];
      std::snprintf(b, sizeof b, "%sjoint %zu checksum %u, recorded %u", out.empty() ? "" : "; ", i + 1,
                    static_cast<unsigned>(live.checksum[i]), static_cast<unsigned>(recorded.checksum[i]));
      out += b;
    }
  const char* names[4] = {"theta", "a", "d", "alpha"};
  const std::array<double, 6>* lv[4] = {&live.theta_rad, &live.a_m, &live.d_m, &live.alpha_rad};
  const std::array<double, 6>* rv[4] = {&recorded.theta_rad, &recorded.a_m, &recorded.d_m, &recorded.alpha_rad};
  for (int k = 0; k < 4; ++k)
    for (std::size_t i = 0; i < 6; ++i)
      if (!(std::abs((*lv[k])[i] - (*rv[k])[i]) <= value_tolerance * std::max(1.0, std::abs((*rv[k])[i])))) {
        char b[200];
        std::snprintf(b, sizeof b, "%sjoint %zu %s %.12g, recorded %.12g", out.empty() ? "" : "; ", i + 1, names[k],
                      (*lv[k])[i], (*rv[k])[i]);
        out += b;
      }
  return out;
}

/// A realistic, non-nominal factory calibration for simulation and tests: corrections of tenths of a
/// millimetre and milliradians on every joint (fixed values, not random; `scale` multiplies them).
/// The result moves the UR3e flange by about 0.5–1 mm against the nominal table.
inline UrCalibration example_calibration(const UrModel<double>& nominal, double scale = 1.0,
                                         const std::array<std::uint32_t, 6>& checksum = {0x3a1f27c4u, 0x9b02e611u,
                                                                                        0x51c8d0a3u, 0x0e7f4b92u,
                                                                                        0xc43a9e05u, 0x7d16b2e8u}) {
  UrCalibration c = nominal_calibration(nominal, checksum);
  const double dtheta[6] = {1.2e-4, -8.0e-4, 6.5e-4, -3.0e-4, 9.0e-4, -2.0e-4};   // rad
  const double da[6] = {0.15e-3, -0.32e-3, 0.27e-3, 0.08e-3, -0.11e-3, 0.05e-3};  // m
  const double dd[6] = {0.21e-3, 0.12e-3, -0.18e-3, 0.30e-3, -0.09e-3, 0.14e-3};  // m
  const double dalpha[6] = {1.1e-3, -0.6e-3, 0.9e-3, -1.3e-3, 0.7e-3, 0.4e-3};    // rad
  for (std::size_t i = 0; i < 6; ++i) {
    c.theta_rad[i] += scale * dtheta[i];
    c.a_m[i] += scale * da[i];
    c.d_m[i] += scale * dd[i];
    c.alpha_rad[i] += scale * dalpha[i];
  }
  return c;
}

}  // namespace toothprep::pose
