#pragma once
// Phantom cases shared by the analysis tests, generated once per test run (function-local statics
// are shared across the executable's translation units). Every case is placed in an arbitrary scan
// frame; tilts 0°, 12.5° and 25° tip the tooth against its neighbours.
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::test {

/// An arbitrary but fixed scan frame per case index.
inline Isometry3<double> scan_frame(int i) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = Eigen::AngleAxisd(0.3 + 0.7 * i, Eigen::Vector3d(std::sin(1.0 + i), std::cos(2.0 * i), 0.5 + 0.1 * i).normalized())
                   .toRotationMatrix();
  X.translation() << 10.0 * std::sin(0.5 * i), -15.0 + 2.0 * i, 7.0 * std::cos(0.3 * i);
  return X;
}

inline constexpr double kTilts[3] = {0.0, 12.5, 25.0};
inline constexpr ToothKind kKinds[4] = {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor};

/// kind × tilt index (0..2), with neighbours, gingiva and cheek, in scan frame (kind*3 + tilt).
inline const phantom::PhantomCase& phantom_case(ToothKind kind, int tilt_index) {
  static std::map<std::pair<int, int>, phantom::PhantomCase> cache;
  const auto key = std::make_pair(static_cast<int>(kind), tilt_index);
  auto it = cache.find(key);
  if (it == cache.end()) {
    phantom::PhantomOptions o;
    o.kind = kind;
    o.seed = 17 + static_cast<std::uint64_t>(tilt_index);
    o.tilt_deg = kTilts[tilt_index];
    o.tilt_axis_deg = 90.0 - 40.0 * tilt_index;  // mesiodistal, then oblique tipping
    o.cheek = true;
    o.X_ST = scan_frame(static_cast<int>(kind) * 3 + tilt_index);
    it = cache.emplace(key, phantom::make_phantom(o)).first;
  }
  return it->second;
}

/// A case with a deliberate undercut (the distal wall leans outward by `undercut_deg`), no neighbours.
inline const phantom::PhantomCase& undercut_case(ToothKind kind, double undercut_deg) {
  static std::map<std::pair<int, int>, phantom::PhantomCase> cache;
  const auto key = std::make_pair(static_cast<int>(kind), static_cast<int>(std::lround(undercut_deg * 10)));
  auto it = cache.find(key);
  if (it == cache.end()) {
    phantom::PhantomOptions o;
    o.kind = kind;
    o.seed = 5;
    o.undercut_deg = undercut_deg;
    o.neighbours = false;
    o.gingiva = false;
    o.X_ST = scan_frame(20 + static_cast<int>(kind));
    it = cache.emplace(key, phantom::make_phantom(o)).first;
  }
  return it->second;
}

}  // namespace toothprep::test
