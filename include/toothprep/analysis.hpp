#pragma once
/// \file
/// Umbrella header of the analysis module (paper §IV-A): finishing line, tool axis and undercuts,
/// suggested outward direction, tooth frame, occluso-axial separation.

#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/analysis/occlusal_axial_split.hpp"
#include "toothprep/analysis/suggest_outward.hpp"
#include "toothprep/analysis/tool_axis.hpp"
#include "toothprep/analysis/tooth_frame.hpp"
#include "toothprep/analysis/undercut_report.hpp"
