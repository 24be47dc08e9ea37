#pragma once
/// \file
/// Umbrella header of the phantom module: seeded full-crown preparation cases with ground truth.

#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/phantom/phantom_case.hpp"
