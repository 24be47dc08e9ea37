#pragma once
// The design job shared by `toothprep design` and `toothprep demo`: a preparation target from an
// unprepared tooth (a crown, or a whole tooth with roots), its files, and an out-of-the-mouth
// direction from its arch or its neighbours.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/design/clinical_crown.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::cli {

struct DesignJob {
  TriMesh<double> unprepared;
  std::string unprepared_name;
  std::vector<TriMesh<double>> neighbours;  ///< 0, 1 or 2 closed crowns (mesial, distal)
  ToothKind tooth = ToothKind::molar;
  std::optional<int> fdi;                   ///< the tooth's FDI number, when known
  /// The labelled arch holding the tooth (`--arch`): its occlusal normal is the axis search's
  /// reference, its curve gives the outward direction, and scan.stl is the whole arch.
  std::optional<DentalArch<double>> arch;
  std::string arch_name;
  std::optional<Vec3<double>> axis;
  /// The arch's occlusal-plane normal (occlusal side) when known without `arch` (`--occlusal-normal`):
  /// the axis search's reference, and the axis reported against it.
  std::optional<Vec3<double>> occlusal_normal;
  std::optional<double> neighbour_clearance_mm;  ///< footprint clearance sought (default 0.08 mm)
  std::optional<Vec3<double>> outward;      ///< given by the user: used as it is (made orthogonal to the axis)
  ClinicalCrownMode clinical_crown = ClinicalCrownMode::automatic;
  std::optional<double> axial_mm, occlusal_mm, convergence_deg, shoulder_mm;
  std::filesystem::path out;
};

struct DesignOutcome {
  TriMesh<double> prepared;
  std::optional<TriMesh<double>> neighbours;  ///< the neighbours as one mesh
  /// As scan.stl: the unprepared tooth (its faces first: `scan_target_faces` of them), then the
  /// neighbours, or with an arch every other crown of it.
  TriMesh<double> scan;
  int scan_target_faces = 0;
  Vec3<double> axis = Vec3<double>::UnitZ();
  std::optional<Vec3<double>> outward;  ///< given, or suggested (none when the cues are missing or disagree)
  std::vector<std::string> warnings;
  nlohmann::json summary;
};

/// Designs, writes DIR/{prepared.stl, unprepared.stl, [crown.stl], [neighbours.stl], scan.stl,
/// design.json} and prints the report. Throws Infeasible when no preparation can be designed.
DesignOutcome run_design(const Context& ctx, const DesignJob& job);

}  // namespace toothprep::cli
