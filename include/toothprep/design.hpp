#pragma once
/// \file
/// Umbrella header of the design module: preparation targets derived from unprepared teeth.
#include "toothprep/design/prepare_crown.hpp"
#include "toothprep/design/arch_direction.hpp"
#include "toothprep/design/dental_arch.hpp"
