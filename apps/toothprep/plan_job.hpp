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
#include "toothprep/planning/rest_material.hpp"
#include "toothprep/safety/plan_safety.hpp"

namespace toothprep::cli {

struct PlanJob {
  TriMesh<double> prep;
  std::string prep_name;
  std::optional<TriMesh<double>> scan, original;
  std::optional<TriMesh<double>> neighbours;  ///< closed neighbouring crowns (for the simulation's intersection check)
  std::vector<int> scan_target_faces;      ///< faces of the scan that are the target tooth (phantoms know them)
  ToothKind tooth = ToothKind::molar;
  std::optional<int> fdi;                  ///< the FDI number, when the tooth was given as one
  std::optional<Vec3<double>> outward;
  std::string outward_from;                ///< where `outward` came from (for the summary), e.g. "--outward"
  std::optional<Vec3<double>> tool_axis;   ///< the bur axis (a design's insertion axis); unset: optimised
  CutterSpec bur;
  std::string bur_label;                   ///< the bur as the user named it (catalogue code and shape)
  std::string design_dir;                  ///< the --design folder, if any
  std::vector<std::string> input_warnings; ///< warnings carried from the inputs (the design's), shown with the plan's
  int threads = 2;                         ///< worker threads (resolved: >= 1)
  std::optional<std::string> registration_path, handpiece_path;
  std::string robot = "ur3e";               ///< the arm: ur3e, ur5e, ur10e or dh:FILE (pose/robot_spec.hpp)
  std::filesystem::path out;
  safety::PlanSafetyOptions safety;        ///< the gate's thresholds
  double margin_band_mm = 0.1;             ///< the target tooth more than this below its finishing line is an obstacle
  double footprint_margin_mm = 0.2;        ///< footprint crop (only when nothing else identifies the target in the scan)
  double rest_tolerance_mm = 0.05;         ///< design left more than this under material is rest material
  bool removal_rate_feeds = true;          ///< feeds from the simulated removal (needs the original); false: the paper's staged feeds
  double max_removal_rate_mm3_s = 1.2;     ///< the removal-rate cap of the feed schedule
  bool allow_unsafe = false;               ///< a blocked plan still writes its toolpath files (never the program)
  bool force = false;                      ///< replace a non-empty --out folder written by an earlier plan
};

struct PlanOutcome {
  PreparationPlan<double> plan;
  safety::PlanSafety safety;
  bool safe = false;                       ///< every check passed: program.script was written
  nlohmann::json summary;
  std::vector<double> clearance_mm;
  RestMaterial<double> rest;               ///< what the planned bur leaves on the design
  nlohmann::json feeds;                    ///< how the feeds were set (plan.json "feeds")
};

/// Runs the job and writes DIR/{plan.json, report.html, registration.txt, clearance.csv, rest_material.csv, design.stl,
/// scan.stl, original.stl, neighbours.stl} and, when every safety check passes, toolpath.json, toolpath.csv and
/// program.script (toolpath files also with allow_unsafe; never the program of a blocked plan). The
/// files are written into a temporary folder moved into place at the end. Throws Infeasible for a
/// plan that cannot be made; returns safe = false for a plan the gate blocks.
PlanOutcome run_plan(const Context& ctx, const PlanJob& job);

/// Writes report.html for a plan directory (re-used by simulate to add the deviation table).
void write_report(const std::filesystem::path& dir, const std::string& title, const TriMesh<double>& design,
                  const TriMesh<double>* scan, const TriMesh<double>* simulated, const Toolpath<double>& path,
                  const std::vector<double>& clearance_mm, const nlohmann::json& summary, const struct DeviationTable* deviation,
                  const std::vector<double>* design_deviation_mm = nullptr, const std::vector<double>* rest_mm = nullptr,
                  const std::vector<double>* removal_rate_mm3_s = nullptr);

/// plan.json's "rest_material" object: totals and the largest regions.
nlohmann::json rest_json(const RestMaterial<double>& rest, bool bounded_by_original);

/// rest_material.csv: the residual per design vertex (vertex,x,y,z,residual_mm; scan frame, mm), and its reader
/// (empty when the file is absent; IoError naming the file when it is malformed or does not fit the design).
void write_rest_csv(const std::filesystem::path& path, const TriMesh<double>& design, const std::vector<double>& residual_mm);
std::vector<double> read_rest_csv(const std::filesystem::path& path, std::size_t design_vertices);

}  // namespace toothprep::cli
