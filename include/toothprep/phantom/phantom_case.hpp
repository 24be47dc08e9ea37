#pragma once
/// \file
/// A full-crown preparation case with its ground truth, as `make_phantom` (phantom/make_phantom.hpp)
/// generates it and as tests, the demo and users without data plan on it. All in millimetres.
///
/// Frames (see docs/phantom.md for the full geometry):
/// - T, the tooth frame of the truth: z = insertion axis of the preparation (occlusal/incisal up),
///   y = outward (out of the mouth: buccal for posterior, labial for anterior teeth), x = y × z
///   mesiodistal (mesial neighbour at −x, distal neighbour at +x). Origin by the paper's rule:
///   * molar, premolar: the **area centroid** of the finishing line's projection onto the XY plane of T
///     (shoelace formula over the closed polygon `finishing_line_S` expressed in T, vertices in order),
///     at z = the lowest z of the finishing line's vertices;
///   * canine, incisor: the x, y of the **highest vertex** (largest z in T) of `prepared`, at z = the
///     lowest z of the finishing line's vertices. The generator makes that vertex unique (the apex of
///     a slightly domed incisal edge, at least 1e-3 mm above every other vertex).
///   The case satisfies both rules exactly (to ~1e-12 mm) in T.
/// - A, the arch frame of the neighbours and the cheek: A = T without tilt; with tilt, the tooth
///   (prepared, unprepared, gingiva) is rotated against A (and so against the neighbours) about an axis
///   in the XY plane through T's origin: X_AT = AngleAxis(tilt_deg, (cos β, sin β, 0)), β = tilt_axis_deg.
/// - S, the scan frame: X_ST = options.X_ST exactly; X_SA = X_ST · X_TA.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::phantom {

struct PhantomOptions {
  ToothKind kind = ToothKind::molar;
  std::uint64_t seed = 1;
  double shoulder_width_mm = 1.0;         ///< [0, 2]; 0 = knife-edge (no shoulder rows)
  double convergence_deg = 10.0;          ///< total convergence angle of the axial walls, [0, 30]
  double interproximal_gap_mm = 0.2;      ///< at the contact with each neighbour, [0, 3]
  bool neighbours = true;
  bool gingiva = true;
  bool cheek = false;                     ///< buccal mucosa surface on the outward side
  double tilt_deg = 0.0;                  ///< tilt of the insertion axis against the neighbours, [0, 30]
  double undercut_deg = 0.0;              ///< >0: the distal (+x) axial wall leans outward by this much, [0, 15]
  double resolution_mm = 0.15;            ///< target edge length of the generated meshes, [0.005, 1]
  /// Tooth frame T (the truth) in the scan frame. The case's X_ST equals it exactly.
  Isometry3<double> X_ST = Isometry3<double>::Identity();
  /// Direction of the tilt axis in T's XY plane, degrees from +x towards +y. 90 (about y) tips the crown
  /// towards a neighbour (mesiodistal tipping, the common clinical case); 0 tips it bucco-lingually.
  double tilt_axis_deg = 90.0;
  /// Roots of the unprepared tooth, which then is a whole tooth as a CBCT segmentation gives it (see
  /// docs/phantom.md, "Roots"). 0: none, a 2.8–3.2 mm root stump (the default). Otherwise by kind:
  /// molar 2 (lower: mesial and distal roots, a buccolingual furcation) or 3 (upper: mesiobuccal,
  /// distobuccal, palatal); premolar 1, or 2 (buccal and lingual); canine and incisor 1.
  /// Only the unprepared tooth changes, and only below its finishing line.
  int root_count = 0;
  /// Length of the longest root, from the cervical line (the lowest finishing-line point) to its apex
  /// along −z of T. 0: by kind (molar 13, premolar 14, canine 15, incisor 12.5 mm, ±5 % seeded); else
  /// exactly this, in [8, 20]. The other roots are 6–14 % shorter.
  double root_length_mm = 0;
  /// Multi-rooted teeth: from the cervical line down to the furcation. 0: by kind (molar 3.5, upper
  /// molar 4, premolar 7 mm, ±10 % seeded); else exactly this, in [1.5, 10]. Every root must be at least
  /// 3 mm longer than the trunk.
  double root_trunk_mm = 0;
};

/// Face labels of `PhantomCase::prepared` (one per face), the generator's own segmentation.
enum class PreparedRegion : std::uint8_t {
  shoulder = 0,       ///< the horizontal shoulder between the finishing line and the axial wall
  axial_wall = 1,     ///< the axial wall at the requested convergence (half-angle lean inwards)
  incisal_plane = 2,  ///< anterior only: the incisal-third reduction plane, steeper than the wall
  line_angle = 3,     ///< the rounded transition: posterior occluso-axial fillet, anterior incisal ridge
  occlusal = 4,       ///< posterior occlusal table (cusps, fossa); anterior: top of the incisal edge
};

/// Geometry of the optional cheek sheet, in the arch frame A (see docs/phantom.md): part of a vertical
/// cylinder about A's z axis, radius `radius_mm`, z in [z_min_mm, z_max_mm], covering every azimuth
/// except the window |azimuth − 90°| < window_half_angle_rad around +y (outward). Normals face the axis.
struct CheekGeometry {
  double radius_mm = 0;
  double z_min_mm = 0;
  double z_max_mm = 0;
  double window_half_angle_rad = 0;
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

  // Additional truth (added by the generator; see docs/phantom.md).
  Isometry3<double> X_SA;                    ///< arch frame (neighbours, cheek) in the scan frame
  std::vector<PreparedRegion> prepared_face_region;  ///< one label per face of `prepared`
  std::array<ToothKind, 2> neighbour_kinds{ToothKind::premolar, ToothKind::molar};  ///< mesial, distal
  std::array<double, 2> neighbour_gap_mm{0, 0};  ///< measured min distance unprepared–neighbour (mesial, distal)
  std::optional<CheekGeometry> cheek_geometry;   ///< present when `cheek` is
  /// Vertex ids of `prepared` lying on `occlusal_axial_edge_S` (row by row: the edge points are mesh vertices).
  std::vector<int> occlusal_axial_edge_vertices;

  // Roots (root_count > 0), one entry per root in the order of `root_names`.
  std::vector<std::string> root_names;       ///< e.g. "mesial", "distal"; "single" for one root
  std::vector<Vec3<double>> root_apex_S;     ///< the apex: the lowest point of each root
  std::vector<double> root_length_mm;        ///< cervical line (lowest finishing-line point) to apex, along −z of T
  double root_trunk_mm = 0;                  ///< multi-rooted: cervical line to the furcation; else 0
};

}  // namespace toothprep::phantom
