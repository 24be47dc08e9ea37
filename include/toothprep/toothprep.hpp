#pragma once
/// \file
/// The whole header-only core (everything but `safety/`, which needs FCL: include
/// `toothprep/safety.hpp` and link `toothprep::safety` for that).

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh.hpp"
#include "toothprep/analysis.hpp"
#include "toothprep/contact.hpp"
#include "toothprep/design.hpp"
#include "toothprep/phantom.hpp"
#include "toothprep/planning.hpp"
#include "toothprep/pose.hpp"
#include "toothprep/robot.hpp"
#include "toothprep/simulation.hpp"
