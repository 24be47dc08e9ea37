#pragma once
#include <map>
#include <string>

#include "toothprep/planning/toolpath.hpp"

namespace toothprep::python {
struct PyPlan {
  Toolpath<double> toolpath;
  double total_time_s = 0, length_mm = 0;
  std::map<std::string, double> stage_time_s;
};
}  // namespace toothprep::python
