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
#include "toothprep/planning/toolpath.hpp"
