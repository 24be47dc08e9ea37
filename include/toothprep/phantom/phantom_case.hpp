#pragma once
/// \file
/// A full-crown preparation case with its ground truth, as `make_phantom` (phantom/make_phantom.hpp)
/// generates it and as tests, the demo and users without data plan on it. All in millimetres.

#include <cstdint>
#include <optional>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::phantom {

struct PhantomOptions {
  ToothKind kind = ToothKind::molar;
  std::uint64_t seed = 1;
  double shoulder_width_mm = 1.0;
  double convergence_deg = 10.0;          ///< total convergence angle of the axial walls
  double interproximal_gap_mm = 0.2;      ///< at the contact with each neighbour
  bool neighbours = true;
  bool gingiva = true;
  bool cheek = false;                     ///< buccal mucosa surface on the outward side
  double tilt_deg = 0.0;                  ///< tilt of the insertion axis against the neighbours
  double undercut_deg = 0.0;              ///< >0: one axial wall leans outward by this much (a design defect)
  double resolution_mm = 0.15;            ///< target edge length of the generated meshes
  /// Tooth frame in the scan frame; identity = the tooth frame's axes at the scan origin.
  Isometry3<double> X_ST = Isometry3<double>::Identity();
};

/// Everything is given in the scan frame S. The tooth frame T of the truth has z = insertion axis,
/// y = outward (out of the mouth), origin at the finishing line's lowest z per the paper's rules.
struct PhantomCase {
  PhantomOptions options;
  TriMesh<double> prepared;                  ///< open; its only boundary is the finishing line
  TriMesh<double> unprepared;                ///< closed; meets `prepared` along the finishing line
  std::vector<TriMesh<double>> neighbours;   ///< closed crowns, mesial then distal
  std::optional<TriMesh<double>> gingiva;    ///< an open band around the cervical region
  std::optional<TriMesh<double>> cheek;      ///< an open sheet on the outward side
  TriMesh<double> scan;                      ///< unprepared tooth, neighbours, gingiva (and cheek) in one mesh
  std::vector<int> scan_target_faces;        ///< face ids of `scan` that belong to the target tooth

  // Ground truth.
  Vec3<double> insertion_axis_S;             ///< unit
  Vec3<double> outward_S;                    ///< unit, orthogonal to the insertion axis
  Isometry3<double> X_ST;                    ///< tooth frame in scan frame, from the paper's origin rule
  MatX3<double> finishing_line_S;            ///< the exact boundary polyline of `prepared`, ordered
                                             ///< counter-clockwise seen from +z of the tooth frame
  MatX3<double> occlusal_axial_edge_S;       ///< posterior teeth: the occluso-axial line angle (closed)
  double undercut_area_mm2 = 0;              ///< exact area of faces with z·n < 0 along the insertion axis
};

}  // namespace toothprep::phantom
