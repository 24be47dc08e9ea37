#pragma once
/// \file
/// Umbrella header of the contact module: cutters, the contact mesh, push-cutter, drop-cutter, the
/// overlap check and the clearance check.

#include "toothprep/contact/clearance.hpp"
#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/drop_cutter.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/contact/push_cutter.hpp"
