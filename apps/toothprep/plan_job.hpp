#pragma once
// The plan job shared by `toothprep plan` and `toothprep demo`: analysis, planning, yaw framing,
// reachability, clearance, and the files of a plan directory.

#include <filesystem>
#include <optional>
#include <string>

#include "cli_common.hpp"
#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/plan_preparation.hpp"

namespace toothprep::cli {

struct PlanJob {
  TriMesh<double> prep;
  std::string prep_name;
  std::optional<TriMesh<double>> scan, original;
  std::optional<TriMesh<double>> neighbours;  ///< closed neighbouring crowns (for the simulation's intersection check)
  std::vector<int> scan_target_faces;      ///< faces of the scan that are the target tooth (phantoms know them)
  ToothKind tooth = ToothKind::molar;
  std::optional<Vec3<double>> outward;
  CutterSpec bur;
  std::optional<std::string> registration_path, handpiece_path;
  std::filesystem::path out;
  bool check_collisions = true;
};

struct PlanOutcome {
  PreparationPlan<double> plan;
  nlohmann::json summary;
  std::vector<double> clearance_mm;
};

/// Runs the job, writes DIR/{toolpath.json, toolpath.csv, program.script, report.html, plan.json,
/// design.stl, scan.stl, original.stl}. Throws Infeasible for a plan that cannot be carried out.
PlanOutcome run_plan(const Context& ctx, const PlanJob& job);

/// Writes report.html for a plan directory (re-used by simulate to add the deviation table).
void write_report(const std::filesystem::path& dir, const std::string& title, const TriMesh<double>& design,
                  const TriMesh<double>* scan, const TriMesh<double>* simulated, const Toolpath<double>& path,
                  const std::vector<double>& clearance_mm, const nlohmann::json& summary, const struct DeviationTable* deviation);

}  // namespace toothprep::cli
