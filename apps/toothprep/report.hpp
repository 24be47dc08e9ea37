#pragma once
// The offline HTML report: one self-contained file with a three.js 3D view (inlined at build time), SVG
// plots of the feed profile, the clearance profile and the deviation histogram, and the deviation table.

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep::cli {

/// The rows of the paper's Table I, mm, in the two frames.
struct DeviationRows {
  double min_in_situ = 0, max_in_situ = 0, rmse_in_situ = 0, p90_in_situ = 0;
  double min_best_fit = 0, max_best_fit = 0, rmse_best_fit = 0, p90_best_fit = 0;
};

struct DeviationTable : DeviationRows {
  std::size_t samples = 0;                  ///< design samples in the main rows (0: not stated)
  std::vector<double> histogram_edges_mm;   ///< bin edges (n + 1)
  std::vector<double> histogram_counts;     ///< n counts (best-fit frame)
  /// Further, labelled sets of the same rows over a subset of the samples (e.g. without the samples
  /// near protection points), printed after the main rows.
  struct Variant : DeviationRows {
    std::string label;
    std::size_t samples = 0;
  };
  std::vector<Variant> variants;
};

struct ReportInput {
  std::string title;
  const TriMesh<double>* design_S = nullptr;    ///< prepared-tooth design, scan frame
  const TriMesh<double>* scan_S = nullptr;      ///< optional intraoral scan
  const TriMesh<double>* simulated_S = nullptr; ///< optional simulated prepared tooth
  const Toolpath<double>* path = nullptr;
  std::vector<double> clearance_mm;             ///< optional, per toolpath point: the gate's clearance to the obstacles, mm
  std::vector<double> removal_rate_mm3_s;       ///< optional, per toolpath point: the simulated removal rate, mm³/s
  std::optional<DeviationTable> deviation;
  nlohmann::json summary;                       ///< plan.json (+ the simulation's keys): shown as rounded values with units
  /// Per design vertex: the predicted signed deviation (mm; + material left, - over-reduction), drawn as a
  /// colour map on the prepared tooth in the 3D view with its legend. Empty: no simulation yet.
  std::vector<double> design_deviation_mm;
  double deviation_range_mm = 0.3;              ///< colours saturate at ±range
  /// Per design vertex: the rest material the plan leaves (mm, ≥ 0; planning/rest_material.hpp), drawn as
  /// a highlight on the prepared tooth where it exceeds `rest_tolerance_mm`. Empty: not known.
  std::vector<double> rest_mm;
  double rest_tolerance_mm = 0.05;
  double handpiece_head_diameter_mm = 10.0, handpiece_head_height_mm = 12.0, bur_length_mm = 10.0;
  double handpiece_body_length_mm = 60.0;
};

/// The report as one HTML string (no external resources).
std::string render_report(const ReportInput& in);

/// Deviation table as fixed-width text (the paper's Table I).
std::string format_deviation_table(const DeviationTable& t);

}  // namespace toothprep::cli
