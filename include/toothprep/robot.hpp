#pragma once
/// \file
/// Umbrella header of the robot module: the abstract connection, trajectory planning with pre-move
/// checks, the executor and URScript generation. The RTDE backend and the UR3e simulator are compiled
/// code in apps/ur3e.

#include "toothprep/robot/executor.hpp"
#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/trajectory.hpp"
#include "toothprep/robot/urscript.hpp"
