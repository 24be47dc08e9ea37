#pragma once
/// \file
/// Choosing the arm by name on a command line (`--robot ur3e|ur5e|ur10e|dh:FILE`): the spec parsed
/// into a robot model, and the reachability check over whichever model it is.
///
/// `AnyRobotModel` holds one of the built-in model types; code that is generic over `RobotModel`
/// is instantiated for each alternative through `visit_robot`.

#include <cctype>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "toothprep/core/error.hpp"
#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/ur_models.hpp"

namespace toothprep::pose {

/// A UR arm with analytic kinematics, or a generic DH arm (a DH file, a calibrated UR).
using AnyRobotModel = std::variant<UrModel<double>, DhModel<double>>;

/// Parses `ur3e`, `ur5e`, `ur10e` (case-insensitive) or `dh:FILE` (pose/dh_model.hpp's format).
/// InputError naming the option and the accepted forms for anything else; the DH file's own errors
/// (IoError, InputError naming the file and line) pass through.
inline AnyRobotModel parse_robot_spec(std::string_view spec, std::string_view option = "--robot") {
  std::string s(spec);
  if (s.rfind("dh:", 0) == 0) {
    const std::string file = s.substr(3);
    if (file.empty()) throw InputError(std::string(option) + " dh:FILE needs a file name");
    return read_dh_file<double>(file);
  }
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (auto m = ur_model_by_name<double>(s)) return *m;
  throw InputError(std::string(option) + " '" + std::string(spec) + "': expected ur3e, ur5e, ur10e or dh:FILE");
}

/// Calls `f(model)` with the concrete model type.
template <class F>
decltype(auto) visit_robot(const AnyRobotModel& r, F&& f) {
  return std::visit(std::forward<F>(f), r);
}

inline std::string_view model_name(const AnyRobotModel& r) {
  return std::visit([](const auto& m) { return model_name(m); }, r);
}

inline JointLimits<double> joint_limits(const AnyRobotModel& r) {
  return std::visit([](const auto& m) { return joint_limits(m); }, r);
}

inline Isometry3<double> forward(const AnyRobotModel& r, const JointVector<double>& q) {
  return std::visit([&](const auto& m) { return forward(m, q); }, r);
}

/// `check_reachability` (pose/reachability.hpp) for whichever model `r` holds.
inline ReachabilityReport<double> check_reachability(const AnyRobotModel& r, std::span<const Isometry3<double>> X_BF,
                                                     std::span<const double> time_s,
                                                     const ReachabilityOptions<double>& opt = {}) {
  return std::visit([&](const auto& m) { return check_reachability(m, X_BF, time_s, opt); }, r);
}

}  // namespace toothprep::pose
