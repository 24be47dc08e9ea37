#pragma once
/// \file
/// Umbrella header of the planning module: toolpath type and files, offsets, spirals, feeds, the
/// stages and the top-level planner.

#include "toothprep/planning/feeds.hpp"
#include "toothprep/planning/linking.hpp"
#include "toothprep/planning/occlusal.hpp"
#include "toothprep/planning/offset.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/planning/prefinishing.hpp"
#include "toothprep/planning/radial_layers.hpp"
#include "toothprep/planning/spiral.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/planning/toolpath_io.hpp"
