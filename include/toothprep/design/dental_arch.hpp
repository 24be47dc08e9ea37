#pragma once
/// \file
/// A dental arch given as separate crowns in one mesh (a segmented intraoral scan, or the crowns of a
/// reconstruction exported together): `label_dental_arch` splits it into its teeth, numbers them in
/// the FDI scheme and fits the arch's occlusal plane and curve; `arch_outward` gives the buccal or
/// labial (out-of-the-mouth) direction at a tooth from that curve.
///
/// Construction (all in the scan frame S, mm):
/// 1. crowns: the mesh's connected components with at least `min_faces` faces;
/// 2. occlusal plane: through the crowns' area centroids, normal = their direction of least spread;
///    oriented occlusally by the crowns' flat cervical caps (each crown's largest planar region, an
///    area-weighted vote: the caps face away from the occlusal side);
/// 3. arch curve: a parabola v = a·u² + b·u + c in the plane, fitted by least squares to the centroids
///    on both in-plane principal axes (the better fit wins); its vertex is the midline, the side it
///    opens to is posterior;
/// 4. sides: the patient's left is superior × anterior (superior = the occlusal normal for the lower
///    jaw, its opposite for the upper); teeth are ordered on each side by arc length from the vertex
///    and numbered 1, 2, … from the midline, skipping a number where the gap to the previous crown (or
///    from the midline to the first) leaves room for a missing tooth (`missing_gap_mm`).
/// Quadrants: 1 upper right, 2 upper left, 3 lower left, 4 lower right. Kinds: 1–2 incisors, 3 canine,
/// 4–5 premolars, 6–8 molars.
///
/// Limits: the arch must hold at least four crowns spread along a curved arch; crowns joined into one
/// component (no segmentation) are one "tooth". Failures throw InputError naming the problem.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/components.hpp"
#include "toothprep/mesh/face_geometry.hpp"

namespace toothprep {

enum class Jaw { upper, lower };

inline std::string_view to_string(Jaw j) { return j == Jaw::upper ? "upper" : "lower"; }

/// True for a permanent-dentition FDI number: quadrant 1–4, position 1–8 (11–18, 21–28, 31–38, 41–48).
constexpr bool is_fdi_tooth(int fdi) { return fdi / 10 >= 1 && fdi / 10 <= 4 && fdi % 10 >= 1 && fdi % 10 <= 8; }

namespace design::detail {
inline void require_fdi(int fdi) {
  if (!is_fdi_tooth(fdi))
    throw InputError("tooth " + std::to_string(fdi) + " is not an FDI tooth number (11–18, 21–28, 31–38, 41–48)");
}
}  // namespace design::detail

/// The tooth kind of an FDI number (1–2 incisor, 3 canine, 4–5 premolar, 6–8 molar); InputError otherwise.
inline ToothKind fdi_tooth_kind(int fdi) {
  design::detail::require_fdi(fdi);
  const int p = fdi % 10;
  return p <= 2 ? ToothKind::incisor : p == 3 ? ToothKind::canine : p <= 5 ? ToothKind::premolar : ToothKind::molar;
}

/// The jaw of an FDI number (quadrants 1, 2 upper; 3, 4 lower); InputError for a non-FDI number.
inline Jaw fdi_jaw(int fdi) {
  design::detail::require_fdi(fdi);
  return fdi / 10 <= 2 ? Jaw::upper : Jaw::lower;
}

template <class S>
struct ArchTooth {
  int fdi = 0;
  ToothKind kind = ToothKind::molar;
  TriMesh<S> mesh_S;
  Vec3<S> centroid_S = Vec3<S>::Zero();   ///< area centroid of the crown surface
  S arch_position_mm = 0;                 ///< arc length along the arch curve from the midline; > 0 on the patient's left
};

template <class S>
struct DentalArch {
  Jaw jaw = Jaw::lower;
  std::vector<ArchTooth<S>> teeth;        ///< along the arch, from the patient's right to the left
  Vec3<S> occlusal_S = Vec3<S>::UnitZ();  ///< occlusal-plane normal, unit, from the crowns' cervical ends toward their occlusal ends
  Vec3<S> anterior_S = Vec3<S>::UnitY();  ///< unit, in the plane, toward the incisors
  Vec3<S> left_S = Vec3<S>::UnitX();      ///< unit, in the plane: the patient's left
  Vec3<S> midline_S = Vec3<S>::Zero();    ///< the arch curve's vertex (between the central incisors)
  /// The arch curve in the plane: left coordinate u and posterior coordinate v from `midline_S`,
  /// v = curvature · u² (curvature > 0: the curve opens posteriorly).
  S curvature_per_mm = 0;
  S fit_rms_mm = 0;                       ///< RMS distance of the centroids from the fitted curve, in the plane
  std::vector<std::string> warnings;

  const ArchTooth<S>* find(int fdi) const {
    for (const auto& t : teeth)
      if (t.fdi == fdi) return &t;
    return nullptr;
  }
  /// The tooth `fdi`; InputError naming the arch's teeth if it is not there.
  const ArchTooth<S>& at(int fdi) const { return teeth[index_of(fdi)]; }
  /// The crowns next to `fdi` along the arch (mesial first, then distal): 0, 1 or 2 of them. The
  /// mesial neighbour of a central incisor is the other central incisor. InputError if `fdi` is not in the arch.
  std::vector<const ArchTooth<S>*> neighbours(int fdi) const {
    std::size_t k = index_of(fdi);
    std::vector<const ArchTooth<S>*> out;
    const S s = teeth[k].arch_position_mm;
    // Mesial = toward the midline: the next tooth on the side of smaller |s| (across the midline for a 1).
    const bool left = s > 0;
    const std::size_t mesial = left ? k - 1 : k + 1, distal = left ? k + 1 : k - 1;
    if (mesial < teeth.size()) out.push_back(&teeth[mesial]);
    if (distal < teeth.size()) out.push_back(&teeth[distal]);
    return out;
  }
  /// Every crown but `fdi`, as one mesh (the rest of the arch, e.g. the obstacles of a scan).
  TriMesh<S> others(int fdi) const {
    const std::size_t k = index_of(fdi);
    TriMesh<S> out;
    for (std::size_t i = 0; i < teeth.size(); ++i)
      if (i != k) out = out.F.rows() == 0 ? teeth[i].mesh_S : concatenate(out, teeth[i].mesh_S);
    return out;
  }

 private:
  std::size_t index_of(int fdi) const {
    for (std::size_t i = 0; i < teeth.size(); ++i)
      if (teeth[i].fdi == fdi) return i;
    std::string have;
    for (const auto& t : teeth) {
      if (!have.empty()) have += ' ';
      have += std::to_string(t.fdi);
    }
    throw InputError("tooth " + std::to_string(fdi) + " is not in the " + std::string(to_string(jaw)) + " arch (it holds " + have + ")");
  }
};

template <class S>
struct DentalArchOptions {
  std::size_t min_faces = 200;   ///< smaller components are debris, not crowns
  S missing_gap_mm = S(4);       ///< a gap this wide between crowns (or from the midline) means a missing tooth
  S missing_tooth_mm = S(7);     ///< the mesio-distal width a missing tooth is counted as
};

namespace design::detail {

template <class S>
Vec3<S> area_centroid(const TriMesh<S>& m, const FaceGeometry<S>& g) {
  Vec3<S> c = Vec3<S>::Zero();
  S a = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3<S> fc = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / S(3);
    c += g.A(f) * fc;
    a += g.A(f);
  }
  return a > 0 ? Vec3<S>(c / a) : c;
}

/// The crown's largest planar region: the face normal (of up to 400 evenly picked faces) with the
/// most surface area within 8° of it, and that area. On a crown segmented from a scan this is the flat
/// cervical cap (its normal points cervically) wherever the occlusal table is not flatter, which holds
/// for premolars and molars, whose caps are the largest.
template <class S>
std::pair<Vec3<S>, S> dominant_plane(const FaceGeometry<S>& g) {
  const Eigen::Index nf = g.N.rows();
  const Eigen::Index stride = std::max<Eigen::Index>(1, nf / 400);
  const S cos8 = S(std::cos(8 * std::numbers::pi / 180));
  Vec3<S> best = Vec3<S>::Zero();
  S best_area = 0;
  for (Eigen::Index i = 0; i < nf; i += stride) {
    const Vec3<S> n = g.N.row(i).transpose();
    S a = 0;
    for (Eigen::Index f = 0; f < nf; ++f)
      if (g.N.row(f).dot(n.transpose()) > cos8) a += g.A(f);
    if (a > best_area) best_area = a, best = n;
  }
  return {best, best_area};
}

struct Parabola {
  double a = 0, b = 0, c = 0, rms = std::numeric_limits<double>::infinity();
};

/// Least-squares v = a u² + b u + c.
inline Parabola fit_parabola(const std::vector<Eigen::Vector2d>& uv) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(uv.size()), 3);
  Eigen::VectorXd y(static_cast<Eigen::Index>(uv.size()));
  for (std::size_t i = 0; i < uv.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) << uv[i].x() * uv[i].x(), uv[i].x(), 1.0;
    y(static_cast<Eigen::Index>(i)) = uv[i].y();
  }
  const Eigen::Vector3d p = A.colPivHouseholderQr().solve(y);
  Parabola q{p(0), p(1), p(2), 0};
  q.rms = std::sqrt((A * p - y).squaredNorm() / double(uv.size()));
  return q;
}

/// Arc length of v = k u² from the vertex to u (signed like u).
inline double parabola_arc(double k, double u) {
  const double t = 2 * std::abs(k) * u;
  if (std::abs(k) < 1e-12) return u;
  return (t * std::sqrt(1 + t * t) + std::asinh(t)) / (4 * std::abs(k));
}

/// The parameter u of the point of v = k u² nearest (u0, v0), by dense search then Newton polish.
inline double parabola_foot(double k, double u0, double v0) {
  const auto d2 = [&](double u) { return (u - u0) * (u - u0) + (k * u * u - v0) * (k * u * u - v0); };
  double best = u0, bd = d2(u0);
  for (double u = u0 - 30; u <= u0 + 30; u += 0.05)
    if (d2(u) < bd) bd = d2(u), best = u;
  for (int it = 0; it < 20; ++it) {  // f'(u)/2 = (u − u0) + 2k u (k u² − v0)
    const double g = (best - u0) + 2 * k * best * (k * best * best - v0);
    const double h = 1 + 2 * k * (3 * k * best * best - v0);
    if (!(h > 1e-12)) break;
    best -= g / h;
  }
  return best;
}

/// Smallest distance between two crowns (vertices of one against the surface of the other).
template <class S>
S crown_gap(const TriMesh<S>& a, const AabbTree<S>& tree_b, S cap) {
  S best = cap * cap;
  for (Eigen::Index i = 0; i < a.V.rows(); ++i) {
    const auto cp = tree_b.closest_point(Vec3<S>(a.V.row(i).transpose()), best);
    if (cp.face >= 0) best = std::min(best, cp.sq_distance);
  }
  return std::sqrt(best);
}

}  // namespace design::detail

/// Splits and numbers the crowns of one jaw (see the file comment). Throws InputError when fewer than
/// four crowns are found, the crowns do not lie along a curve, or a side holds more than eight teeth.
template <class S = double, TriangleMesh M>
DentalArch<S> label_dental_arch(const M& arch_S, Jaw jaw, const DentalArchOptions<S>& opt = {}) {
  using namespace design::detail;
  auto comps = split_components<S>(arch_S, opt.min_faces);
  if (comps.size() < 4)
    throw InputError("label_dental_arch: found " + std::to_string(comps.size()) + " crown(s) of at least " +
                     std::to_string(opt.min_faces) + " faces; an arch needs at least four separate crowns (is the scan segmented into teeth?)");
  DentalArch<S> arch;
  arch.jaw = jaw;
  std::vector<FaceGeometry<S>> geo;
  std::vector<Vec3<S>> cen;
  for (const auto& c : comps) {
    geo.push_back(face_geometry(c.mesh));
    cen.push_back(area_centroid(c.mesh, geo.back()));
  }
  // 2. Occlusal plane.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : cen) mean += c.template cast<double>();
  mean /= double(cen.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& c : cen) C += (c.template cast<double>() - mean) * (c.template cast<double>() - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  // Occlusal side: the crowns' cervical caps face away from it (area-weighted vote of their planes).
  double evidence = 0, cap_area = 0;
  for (const auto& g : geo) {
    const auto [cap_n, area] = dominant_plane(g);
    evidence -= double(area) * cap_n.template cast<double>().dot(n);
    cap_area += double(area);
  }
  if (evidence < 0) n = -n;
  if (!(std::abs(evidence) > 0.3 * cap_area))
    arch.warnings.push_back("the crowns show no clear cervical caps across the occlusal plane: check the occlusal direction");
  // 3. Arch curve on the better of the two in-plane axes.
  Parabola best;
  Eigen::Vector3d eu = Eigen::Vector3d::Zero(), ev = Eigen::Vector3d::Zero();
  for (int swap = 0; swap < 2; ++swap) {
    const Eigen::Vector3d u_ax = es.eigenvectors().col(swap ? 1 : 2), v_ax = n.cross(u_ax);
    std::vector<Eigen::Vector2d> uv;
    for (const auto& c : cen) uv.emplace_back((c.template cast<double>() - mean).dot(u_ax), (c.template cast<double>() - mean).dot(v_ax));
    const Parabola p = fit_parabola(uv);
    if (p.rms < best.rms) best = p, eu = u_ax, ev = v_ax;
  }
  if (!(std::abs(best.a) > 1e-3))
    throw InputError("label_dental_arch: the crowns lie along a straight line, not an arch (curvature " + std::to_string(best.a) + " /mm)");
  // Orientation: posterior = the side the parabola opens to; left = superior × anterior. Then refit in
  // those axes (u = left, v = posterior) for the vertex (the midline) and the curvature k > 0.
  if (best.a < 0) ev = -ev;
  const Eigen::Vector3d anterior = -ev;
  const Eigen::Vector3d superior = jaw == Jaw::lower ? n : Eigen::Vector3d(-n);
  eu = superior.cross(anterior).normalized();
  std::vector<Eigen::Vector2d> uv;
  for (const auto& c : cen) uv.emplace_back((c.template cast<double>() - mean).dot(eu), (c.template cast<double>() - mean).dot(ev));
  const Parabola f = fit_parabola(uv);
  const double fu0 = -f.b / (2 * f.a), fv0 = f.c - f.b * f.b / (4 * f.a);
  const double kk = f.a;
  const Eigen::Vector3d mid = mean + fu0 * eu + fv0 * ev;
  arch.occlusal_S = n.cast<S>();
  arch.anterior_S = anterior.cast<S>();
  arch.left_S = eu.cast<S>();
  arch.midline_S = mid.cast<S>();
  arch.curvature_per_mm = S(kk);
  arch.fit_rms_mm = S(f.rms);
  // 4. Order along the arch and number from the midline.
  struct Placed {
    std::size_t comp;
    double s;
  };
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const Eigen::Vector3d d = cen[i].template cast<double>() - mid;
    const double uf = parabola_foot(kk, d.dot(eu), d.dot(ev));
    placed.push_back({i, parabola_arc(kk, uf)});
  }
  std::sort(placed.begin(), placed.end(), [](const Placed& a, const Placed& b) { return a.s < b.s; });
  std::vector<int> fdi(comps.size(), 0);
  for (int side : {+1, -1}) {
    const int quadrant = jaw == Jaw::upper ? (side > 0 ? 2 : 1) : (side > 0 ? 3 : 4);
    std::vector<std::size_t> order;   // indices into `placed`, from the midline outward
    for (std::size_t j = 0; j < placed.size(); ++j)
      if ((placed[j].s > 0) == (side > 0)) order.push_back(j);
    if (side < 0) std::reverse(order.begin(), order.end());
    int pos = 0;
    for (std::size_t q = 0; q < order.size(); ++q) {
      const auto& c = comps[placed[order[q]].comp].mesh;
      double gap = 0;
      if (q == 0) {
        // From the midline plane (through the vertex, across the left axis) to the crown's mesial surface.
        double m_mesial = std::numeric_limits<double>::infinity();
        for (Eigen::Index v = 0; v < c.V.rows(); ++v)
          m_mesial = std::min(m_mesial, side * (c.V.row(v).transpose().template cast<double>() - mid).dot(eu));
        gap = 2 * std::max(0.0, m_mesial);   // both central incisors missing would leave twice this
      } else {
        const AabbTree<S> prev(comps[placed[order[q - 1]].comp].mesh);
        gap = double(crown_gap(c, prev, S(3 * opt.missing_tooth_mm)));
      }
      pos += 1;
      if (gap >= double(opt.missing_gap_mm)) {
        const int missing = std::max(1, int(std::lround(gap / double(opt.missing_tooth_mm))));
        const int skipped = q == 0 ? missing / 2 : missing;   // at the midline, both sides share the gap
        pos += skipped;
        if (skipped > 0)
          arch.warnings.push_back("a gap of " + std::to_string(gap) + " mm before tooth " + std::to_string(quadrant * 10 + pos) +
                                  ": counted as " + std::to_string(skipped) + " missing tooth/teeth");
      }
      if (pos > 8)
        throw InputError("label_dental_arch: more than eight crowns on the patient's " + std::string(side > 0 ? "left" : "right") +
                         " side of the " + std::string(to_string(jaw)) + " arch (is the jaw right, or are crowns split into pieces?)");
      fdi[placed[order[q]].comp] = quadrant * 10 + pos;
    }
  }
  for (const auto& p : placed) {
    ArchTooth<S> t;
    t.fdi = fdi[p.comp];
    t.kind = fdi_tooth_kind(t.fdi);
    t.mesh_S = std::move(comps[p.comp].mesh);
    t.centroid_S = cen[p.comp];
    t.arch_position_mm = S(p.s);
    arch.teeth.push_back(std::move(t));
  }
  return arch;
}

/// The out-of-the-mouth (buccal or labial) direction at tooth `fdi`: the arch curve's outward normal
/// (away from the tongue) at the tooth, made orthogonal to `axis` (the tooth's insertion axis).
/// InputError if the tooth is not in the arch or the normal is parallel to the axis.
template <class S>
Vec3<S> arch_outward(const DentalArch<S>& arch, int fdi, const Vec3<S>& axis) {
  const Vec3<S> d = arch.at(fdi).centroid_S - arch.midline_S;
  const S k = arch.curvature_per_mm;
  const S u = S(design::detail::parabola_foot(double(k), double(d.dot(arch.left_S)), double(d.dot(-arch.anterior_S))));
  // Curve point m(u) = u·left + k u²·posterior; outward (convex side) normal ∝ 2k u·left − posterior.
  const Vec3<S> posterior = -arch.anterior_S;
  Vec3<S> out = S(2) * k * u * arch.left_S - posterior;
  const Vec3<S> a = axis.normalized();
  out -= out.dot(a) * a;
  if (!(out.norm() > S(1e-6))) throw InputError("arch_outward: the arch's outward normal at tooth " + std::to_string(fdi) + " is parallel to the axis");
  return out.normalized();
}

}  // namespace toothprep
