#pragma once
// The plan options of the fast planning and simulation tests: fewer ray directions, thicker axial and
// pre-finishing layers and a wider occlusal step-over than the defaults, so a phantom plans in about a
// second while every stage still runs.
#include "toothprep/planning/plan_preparation.hpp"

namespace toothprep::test {

inline PlanOptions<double> coarse_plan_options() {
  PlanOptions<double> o;
  o.rays.num_directions = 120;
  o.axial.max_layer_step_mm = 0.3;
  o.occlusal.step_over_mm = 0.3;
  o.occlusal.transition_layers = 2;
  o.prefinishing.depth_per_layer_mm = 1.0;
  return o;
}

}  // namespace toothprep::test
