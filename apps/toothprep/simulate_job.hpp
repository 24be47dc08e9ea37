#pragma once
// The simulate job shared by `toothprep simulate` and `toothprep demo`.

#include <filesystem>

#include "cli_common.hpp"
#include "report.hpp"

namespace toothprep::cli {

struct SimulateOutcome {
  DeviationTable table;
  nlohmann::json summary;
};

/// Simulates the plan in `dir` (toolpath.json, design.stl, original.stl or a box stock, neighbours.stl),
/// writes simulated.stl, deviation_map.ply (+ legend), simulation.json and refreshes report.html.
SimulateOutcome simulate_plan_dir(const Context& ctx, const std::filesystem::path& dir, double resolution_mm);

}  // namespace toothprep::cli
