#pragma once
// The design job shared by `toothprep design` and `toothprep demo`: a preparation target from an
// unprepared tooth, its files and an out-of-the-mouth direction from its neighbours.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::cli {

struct DesignJob {
  TriMesh<double> unprepared;
  std::string unprepared_name;
  std::vector<TriMesh<double>> neighbours;  ///< 0 or 2 closed crowns (mesial, distal)
  ToothKind tooth = ToothKind::molar;
  std::optional<Vec3<double>> axis;
  std::optional<double> axial_mm, occlusal_mm, convergence_deg, shoulder_mm;
  std::filesystem::path out;
};

struct DesignOutcome {
  TriMesh<double> prepared;
  std::optional<TriMesh<double>> neighbours;  ///< the neighbours as one mesh
  TriMesh<double> scan;                       ///< unprepared tooth + neighbours (its faces first), as scan.stl
  Vec3<double> axis = Vec3<double>::UnitZ();
  std::optional<Vec3<double>> outward;  ///< buccal of the neighbours' chord (two neighbours given)
  std::vector<std::string> warnings;
  nlohmann::json summary;
};

/// Designs, writes DIR/{prepared.stl, unprepared.stl, neighbours.stl, scan.stl, design.json} and
/// prints the report. Throws Infeasible when no preparation can be designed.
DesignOutcome run_design(const Context& ctx, const DesignJob& job);

}  // namespace toothprep::cli
