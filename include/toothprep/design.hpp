#pragma once
/// \file
/// Umbrella header of the design module: preparation targets derived from unprepared teeth.
#include "toothprep/design/prepare_crown.hpp"
#include "toothprep/design/arch_direction.hpp"
#include "toothprep/design/clinical_crown.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/design/insertion_axis.hpp"
#include "toothprep/design/long_axis.hpp"
#include "toothprep/design/outward_suggestion.hpp"
