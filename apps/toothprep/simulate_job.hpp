#pragma once
// The simulate job shared by `toothprep simulate` and `toothprep demo`.

#include <filesystem>

#include "cli_common.hpp"
#include "report.hpp"
#include "toothprep/safety/plan_safety.hpp"

namespace toothprep::cli {

struct SimulateOptions {
  double resolution_mm = 0.02;          ///< dexel spacing
  /// Over-reduction limit: the simulated prepared tooth may lie at most this far inside the design
  /// (in situ), outside the samples near the plan's protection points.
  double max_over_reduction_mm = 0.1;
};

struct SimulateOutcome {
  DeviationTable table;
  safety::PlanSafety verdict;   ///< neighbour_intersection, over_reduction
  bool safe = false;            ///< no check failed (a check without its input is "not checked")
  nlohmann::json summary;
};

/// Simulates the plan in `dir` (toolpath.json, design.stl, original.stl or a box stock, neighbours.stl),
/// writes simulated.stl, deviation_map.ply (+ legend), simulation.json and refreshes report.html. The
/// earlier simulation's files are removed first and the new ones moved into place only when all are
/// written, so the folder never holds a stale or partial simulation. `safe` is false (the CLI exits 3)
/// when the swept bur intersects a neighbour or the prepared tooth lies deeper inside the design than
/// the limit away from protection points.
SimulateOutcome simulate_plan_dir(const Context& ctx, const std::filesystem::path& dir, const SimulateOptions& opt);

}  // namespace toothprep::cli
