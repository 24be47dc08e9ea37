#pragma once
/// \file
/// Umbrella header of the simulation module: tri-dexel material removal, prepared-surface extraction,
/// signed deviation, ICP, deviation maps, scan evaluation and removal-rate feed scheduling.

#include "toothprep/contact/cutter_profile.hpp"
#include "toothprep/simulation/deviation.hpp"
#include "toothprep/simulation/deviation_map.hpp"
#include "toothprep/simulation/dexel_stock.hpp"
#include "toothprep/simulation/dexel_surface.hpp"
#include "toothprep/simulation/evaluation.hpp"
#include "toothprep/simulation/feed_schedule.hpp"
#include "toothprep/simulation/icp.hpp"
#include "toothprep/simulation/removal.hpp"
#include "toothprep/simulation/simulate.hpp"
#include "toothprep/simulation/sweep.hpp"
