#pragma once
// The plan options of the fast planning and simulation tests: fewer ray directions, thicker axial and
// pre-finishing layers and a wider occlusal step-over than the defaults, so a phantom plans in about a
// second while every stage still runs.
#include <algorithm>

#include "toothprep/phantom/phantom_case.hpp"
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

/// The coarse plan of a phantom case from what the case knows: its tooth frame, finishing line,
/// occluso-axial edge (posterior teeth) and the top of its unprepared tooth.
inline PlanResult<double> coarse_phantom_plan(const phantom::PhantomCase& pc) {
  PlanInputs<double> in;
  in.tooth = pc.options.kind;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  if (is_posterior(pc.options.kind)) in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  double zt = -1e300;
  for (Eigen::Index i = 0; i < pc.unprepared.V.rows(); ++i)
    zt = std::max(zt, (pc.X_ST.inverse() * Vec3<double>(pc.unprepared.V.row(i).transpose())).z());
  in.stock_top_z_T = zt;
  return plan_preparation(pc.prepared, in, coarse_plan_options());
}

}  // namespace toothprep::test
