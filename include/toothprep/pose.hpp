#pragma once
/// \file
/// Umbrella header of the pose module: yaw framing, registration, handpiece, robot models (UR3e, UR5e,
/// UR10e, generic DH, a UR's factory calibration, choice by name), reachability. Header-only, no FCL (the explicit collision checks are in `toothprep/safety.hpp`).

#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/registration.hpp"
#include "toothprep/pose/robot_model.hpp"
#include "toothprep/pose/robot_spec.hpp"
#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/ur_models.hpp"
#include "toothprep/pose/yaw_frame.hpp"
