#pragma once
#include <map>
#include <string>
#include <vector>

#include "toothprep/planning/toolpath.hpp"

namespace toothprep::python {
/// A plan as Python sees it: the yaw-framed toolpath and its summary.
struct PyPlan {
  Toolpath<double> toolpath;
  double total_time_s = 0, length_mm = 0;
  std::map<std::string, double> stage_time_s;
  std::vector<std::string> warnings;
};
}  // namespace toothprep::python
