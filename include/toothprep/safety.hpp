#pragma once
/// \file
/// Umbrella header of the safety module: explicit collision checks of the bur and handpiece against the
/// scan with FCL (link `toothprep::safety`).

#include "toothprep/safety/collision_world.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/path_clearance.hpp"
#include "toothprep/safety/plan_safety.hpp"
#include "toothprep/safety/yaw_search.hpp"
