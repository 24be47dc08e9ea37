#pragma once
/// \file
/// Umbrella header of the robot module: the abstract connection, trajectory planning with pre-move
/// checks, the executor, the run log, the payload, UR modes in words and URScript generation. The RTDE
/// backend, the dashboard and primary-interface clients and the UR simulator are compiled code in
/// apps/ur3e (the `ur` component, toothprep::ur).

#include "toothprep/robot/executor.hpp"
#include "toothprep/robot/payload.hpp"
#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/run_log.hpp"
#include "toothprep/robot/trajectory.hpp"
#include "toothprep/robot/ur_state.hpp"
#include "toothprep/robot/urscript.hpp"
