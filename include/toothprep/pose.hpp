#pragma once
/// \file
/// Umbrella header of the pose module: yaw framing, registration, handpiece, UR kinematics,
/// reachability. Header-only, no FCL (the explicit collision checks are in `toothprep/safety.hpp`).

#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/registration.hpp"
#include "toothprep/pose/robot_model.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
