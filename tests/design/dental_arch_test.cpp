// label_dental_arch and arch_outward: a synthetic arch of capped crowns placed on a known parabola
// (any rigid pose, either jaw, with and without a missing tooth), where every number, side and
// direction is known by construction; and the two real arches of tests/data/real/sjtu-case0-arch,
// whose frame SOURCE.md gives (x = patient's left, +y occlusal for the lower jaw and −y for the
// upper, molars at −z).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "toothprep/design/dental_arch.hpp"
#include "toothprep/io/read_mesh.hpp"

namespace tp = toothprep;
using tp::Vec3;

namespace {

/// A closed crown about local +z: flat cervical cap of radius r0 at z = 0, a wall widening to r1 at
/// z = h, closed by a dome of height 0.6·r1 (the occlusal end is wider and not flat).
tp::TriMesh<double> crown(double r0, double r1, double h, int n = 24) {
  std::vector<Vec3<double>> V;
  std::vector<std::array<int, 3>> F;
  const int rings = 6;   // ring 0: cap rim, 1: wall top, 2..rings: dome
  for (int i = 0; i <= rings; ++i) {
    double r, z;
    if (i == 0) r = r0, z = 0;
    else {
      const double t = double(i - 1) / (rings - 1) * std::numbers::pi / 2 * 0.95;
      r = r1 * std::cos(t), z = h + 0.6 * r1 * std::sin(t);
    }
    for (int k = 0; k < n; ++k) {
      const double a = 2 * std::numbers::pi * k / n;
      V.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  const int bottom = int(V.size());
  V.emplace_back(0, 0, 0);
  const int top = int(V.size());
  V.emplace_back(0, 0, h + 0.6 * r1);
  for (int i = 0; i < rings; ++i)
    for (int k = 0; k < n; ++k) {
      const int a = i * n + k, b = i * n + (k + 1) % n, c = a + n, d = b + n;
      F.push_back({a, b, d});
      F.push_back({a, d, c});
    }
  for (int k = 0; k < n; ++k) {
    F.push_back({bottom, (k + 1) % n, k});
    F.push_back({top, rings * n + k, rings * n + (k + 1) % n});
  }
  tp::TriMesh<double> m;
  m.V.resize(Eigen::Index(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(Eigen::Index(i)) = V[i].transpose();
  m.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(Eigen::Index(f)) << F[f][0], F[f][1], F[f][2];
  return m;
}

struct Synthetic {
  tp::TriMesh<double> mesh;
  std::map<int, Vec3<double>> centre_S;   // expected FDI -> crown base centre
  Vec3<double> up_S, left_S, anterior_S;
};

/// Seven crowns a side on v = k u² (u = the patient's left, v = posterior, local axes), every 9 mm
/// of arc from the midline (the first at half a step), crowns pointing along local +z; placed in S by
/// X_SL. The jaw decides which local side is the patient's left: for the lower jaw local +z (occlusal)
/// is superior and left = z × anterior = +u; for the upper jaw occlusal is inferior and left = −z ×
/// anterior, so the same layout is mirrored by placing the upper crowns at u → −u.
Synthetic synthetic_arch(tp::Jaw jaw, const tp::Isometry3<double>& X_SL, int missing_fdi = 0) {
  const double k = 0.025, step = 9.0;
  Synthetic s;
  const Vec3<double> up(0, 0, 1), anterior(0, -1, 0);
  const Vec3<double> left = jaw == tp::Jaw::lower ? up.cross(anterior) : Vec3<double>(-up).cross(anterior);
  s.up_S = X_SL.linear() * up;
  s.left_S = X_SL.linear() * left;
  s.anterior_S = X_SL.linear() * anterior;
  bool first = true;
  for (int side : {+1, -1})
    for (int pos = 1; pos <= 7; ++pos) {
      const int quadrant = jaw == tp::Jaw::upper ? (side > 0 ? 2 : 1) : (side > 0 ? 3 : 4);
      const int fdi = quadrant * 10 + pos;
      if (fdi == missing_fdi) continue;
      // Arc length (pos − 0.5)·step from the vertex: invert the parabola's arc numerically.
      const double target = (pos - 0.5) * step;
      double u = 0;
      while (tp::design::detail::parabola_arc(k, u) < target) u += 0.001;
      const double uu = side * u * left.x();   // local u coordinate of the patient's side
      const Vec3<double> base(uu, k * uu * uu, 0);
      const bool molar = pos >= 6;
      tp::TriMesh<double> c = crown(molar ? 3.6 : 2.6, molar ? 4.3 : 3.3, 5.0);
      for (Eigen::Index i = 0; i < c.V.rows(); ++i) c.V.row(i) = (X_SL * (base + Vec3<double>(c.V.row(i).transpose()))).transpose();
      s.mesh = first ? c : tp::concatenate(s.mesh, c);
      first = false;
      s.centre_S[fdi] = X_SL * base;
    }
  return s;
}

tp::Isometry3<double> pose(double ax, double ay, double az, const Vec3<double>& t) {
  tp::Isometry3<double> X = tp::Isometry3<double>::Identity();
  X.linear() = (Eigen::AngleAxisd(az, Vec3<double>::UnitZ()) * Eigen::AngleAxisd(ay, Vec3<double>::UnitY()) *
                Eigen::AngleAxisd(ax, Vec3<double>::UnitX())).toRotationMatrix();
  X.translation() = t;
  return X;
}

void expect_labels_match(const Synthetic& s, const tp::DentalArch<double>& arch) {
  ASSERT_EQ(arch.teeth.size(), s.centre_S.size());
  for (const auto& t : arch.teeth) {
    ASSERT_TRUE(s.centre_S.count(t.fdi)) << "unexpected tooth " << t.fdi;
    // The crown's base centre lies under its centroid along the occlusal normal.
    const Vec3<double> d = t.centroid_S - s.centre_S.at(t.fdi);
    EXPECT_LT((d - d.dot(s.up_S) * s.up_S).norm(), 1e-6) << "tooth " << t.fdi << " labelled at the wrong crown";
    EXPECT_EQ(t.kind, tp::fdi_tooth_kind(t.fdi));
    const bool on_left = t.fdi / 10 == 2 || t.fdi / 10 == 3;   // quadrants on the patient's left
    EXPECT_EQ(t.arch_position_mm > 0, on_left) << t.fdi;
  }
  EXPECT_GT(arch.occlusal_S.dot(s.up_S), std::cos(std::numbers::pi / 180));   // centroids of unequal crowns: within 1°
  EXPECT_GT(arch.left_S.dot(s.left_S), 0.999);
  EXPECT_GT(arch.anterior_S.dot(s.anterior_S), 0.999);
}

}  // namespace

TEST(FdiNumbers, KindsAndJawsFollowTheScheme) {
  EXPECT_EQ(tp::fdi_tooth_kind(11), tp::ToothKind::incisor);
  EXPECT_EQ(tp::fdi_tooth_kind(42), tp::ToothKind::incisor);
  EXPECT_EQ(tp::fdi_tooth_kind(23), tp::ToothKind::canine);
  EXPECT_EQ(tp::fdi_tooth_kind(34), tp::ToothKind::premolar);
  EXPECT_EQ(tp::fdi_tooth_kind(15), tp::ToothKind::premolar);
  EXPECT_EQ(tp::fdi_tooth_kind(36), tp::ToothKind::molar);
  EXPECT_EQ(tp::fdi_tooth_kind(48), tp::ToothKind::molar);
  EXPECT_EQ(tp::fdi_jaw(26), tp::Jaw::upper);
  EXPECT_EQ(tp::fdi_jaw(41), tp::Jaw::lower);
  for (int bad : {0, 9, 10, 19, 20, 49, 50, 51, 101, -11}) {
    EXPECT_FALSE(tp::is_fdi_tooth(bad)) << bad;
    EXPECT_THROW(tp::fdi_tooth_kind(bad), tp::InputError) << bad;
  }
}

TEST(LabelDentalArch, NumbersEverySyntheticCrownInAnyPoseAndJaw) {
  const tp::Isometry3<double> poses[] = {pose(0, 0, 0, Vec3<double>::Zero()), pose(0.4, -1.1, 2.5, Vec3<double>(10, -3, 40)),
                                         pose(-2.0, 0.3, -0.7, Vec3<double>(-5, 7, 1))};
  for (tp::Jaw jaw : {tp::Jaw::lower, tp::Jaw::upper})
    for (const auto& X : poses) {
      const Synthetic s = synthetic_arch(jaw, X);
      const auto arch = tp::label_dental_arch(s.mesh, jaw, tp::DentalArchOptions<double>{.min_faces = 50});
      SCOPED_TRACE(std::string(tp::to_string(jaw)));
      expect_labels_match(s, arch);
      EXPECT_TRUE(arch.warnings.empty());
      // Along the arch from the patient's right to the left: right quadrant 7..1, then left 1..7.
      const int right = jaw == tp::Jaw::upper ? 1 : 4, left = jaw == tp::Jaw::upper ? 2 : 3;
      std::vector<int> expected;
      for (int p = 7; p >= 1; --p) expected.push_back(right * 10 + p);
      for (int p = 1; p <= 7; ++p) expected.push_back(left * 10 + p);
      std::vector<int> got;
      for (const auto& t : arch.teeth) got.push_back(t.fdi);
      EXPECT_EQ(got, expected);
      // Neighbours: a central incisor's mesial neighbour is the other central incisor.
      const auto n1 = arch.neighbours(left * 10 + 1);
      ASSERT_EQ(n1.size(), 2u);
      EXPECT_EQ(n1[0]->fdi, right * 10 + 1);
      EXPECT_EQ(n1[1]->fdi, left * 10 + 2);
      const auto n7 = arch.neighbours(right * 10 + 7);
      ASSERT_EQ(n7.size(), 1u);
      EXPECT_EQ(n7[0]->fdi, right * 10 + 6);
      EXPECT_THROW(arch.neighbours(right * 10 + 8), tp::InputError);
    }
}

TEST(LabelDentalArch, AMissingToothKeepsTheNumbersBehindIt) {
  const Synthetic s = synthetic_arch(tp::Jaw::lower, pose(0.2, 0.1, 0.3, Vec3<double>(1, 2, 3)), 35);
  const auto arch = tp::label_dental_arch(s.mesh, tp::Jaw::lower, tp::DentalArchOptions<double>{.min_faces = 50});
  expect_labels_match(s, arch);
  EXPECT_EQ(arch.find(35), nullptr);
  ASSERT_NE(arch.find(36), nullptr);
  EXPECT_EQ(arch.warnings.size(), 1u);
  const auto n = arch.neighbours(36);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[0]->fdi, 34);   // across the gap
  EXPECT_EQ(n[1]->fdi, 37);
}

TEST(ArchOutward, IsTheCurvesConvexSideNormalOrthogonalToTheAxis) {
  const tp::Isometry3<double> X = pose(0.3, -0.2, 1.0, Vec3<double>(4, 5, 6));
  const Synthetic s = synthetic_arch(tp::Jaw::lower, X);
  const auto arch = tp::label_dental_arch(s.mesh, tp::Jaw::lower, tp::DentalArchOptions<double>{.min_faces = 50});
  // Incisors face anterior; the last molars face laterally (mostly along ±left), both away from the arch centre.
  const Vec3<double> up = s.up_S;
  const Vec3<double> o31 = tp::arch_outward(arch, 31, up), o37 = tp::arch_outward(arch, 37, up), o47 = tp::arch_outward(arch, 47, up);
  EXPECT_NEAR(o31.dot(up), 0.0, 1e-12);
  EXPECT_GT(o31.dot(s.anterior_S), 0.95);
  EXPECT_GT(o37.dot(s.left_S), 0.5);
  EXPECT_GT(o47.dot(-s.left_S), 0.5);
  // Exactly the parabola's normal at the crown's base: v = k u², normal ∝ (2k u, −1) in (left, posterior).
  const Vec3<double> b = X.inverse() * s.centre_S.at(37);   // local: u = x (left for the lower jaw), v = y
  const Vec3<double> n_local = Vec3<double>(2 * 0.025 * b.x(), -1, 0).normalized();
  EXPECT_GT(o37.dot(X.linear() * n_local), 1 - 1e-4);
  // A tilted axis: still orthogonal.
  const Vec3<double> tilted = (up + 0.3 * s.left_S).normalized();
  EXPECT_NEAR(tp::arch_outward(arch, 36, tilted).dot(tilted), 0.0, 1e-12);
  EXPECT_THROW(tp::arch_outward(arch, 38, up), tp::InputError);
}

TEST(LabelDentalArch, RefusesWhatIsNotASegmentedArch) {
  const Synthetic s = synthetic_arch(tp::Jaw::lower, pose(0, 0, 0, Vec3<double>::Zero()));
  // Three crowns are not an arch.
  tp::TriMesh<double> three = crown(3, 3.5, 5);
  for (double x : {8.0, 16.0}) {
    tp::TriMesh<double> c = crown(3, 3.5, 5);
    c.V.col(0).array() += x;
    three = tp::concatenate(three, c);
  }
  EXPECT_THROW(tp::label_dental_arch(three, tp::Jaw::lower, tp::DentalArchOptions<double>{.min_faces = 50}), tp::InputError);
  // Crowns in a straight row are not an arch either.
  tp::TriMesh<double> row = crown(3, 3.5, 5);
  for (int i = 1; i < 8; ++i) {
    tp::TriMesh<double> c = crown(3, 3.5, 5);
    c.V.col(0).array() += 8.0 * i;
    row = tp::concatenate(row, c);
  }
  EXPECT_THROW(tp::label_dental_arch(row, tp::Jaw::lower, tp::DentalArchOptions<double>{.min_faces = 50}), tp::InputError);
  // Crowns smaller than min_faces (336 faces each here) are debris: an explicit message, not a crash.
  EXPECT_THROW(tp::label_dental_arch(s.mesh, tp::Jaw::lower, tp::DentalArchOptions<double>{.min_faces = 400}), tp::InputError);
}

namespace {
tp::DentalArch<double> real_arch(tp::Jaw jaw) {
  const std::string file = std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-arch/Ref_" + (jaw == tp::Jaw::upper ? "Upper" : "Lower") + "_Mesh_Tag=0.obj";
  return tp::label_dental_arch(tp::read_mesh(file), jaw);
}
}  // namespace

TEST(LabelDentalArch, RealArchesAreNumberedInTheirDataFrame) {
  for (tp::Jaw jaw : {tp::Jaw::lower, tp::Jaw::upper}) {
    SCOPED_TRACE(std::string(tp::to_string(jaw)));
    const auto arch = real_arch(jaw);
    std::set<int> got, expected;
    for (const auto& t : arch.teeth) got.insert(t.fdi);
    const int q0 = jaw == tp::Jaw::upper ? 1 : 3;
    for (int q : {q0, q0 + 1})
      for (int p = 1; p <= 7; ++p) expected.insert(q * 10 + p);
    EXPECT_EQ(got, expected);
    EXPECT_TRUE(arch.warnings.empty());
    // SOURCE.md: +y occlusal (lower) / −y (upper), +x the patient's left, molars at −z.
    const Vec3<double> occl(0, jaw == tp::Jaw::lower ? 1 : -1, 0);
    EXPECT_GT(arch.occlusal_S.dot(occl), std::cos(15 * std::numbers::pi / 180));
    EXPECT_GT(arch.left_S.x(), 0.9);
    EXPECT_GT(arch.anterior_S.z(), 0.9);
    // Left teeth at +x, right at −x; molars behind premolars behind canines.
    for (const auto& t : arch.teeth) {
      const bool left = jaw == tp::Jaw::upper ? t.fdi / 10 == 2 : t.fdi / 10 == 3;
      EXPECT_EQ(t.centroid_S.x() > 0, left) << t.fdi;
      if (t.fdi % 10 == 6) {
        EXPECT_LT(t.centroid_S.z(), arch.at(t.fdi - 2).centroid_S.z()) << t.fdi;
      }
    }
    // Outward: a first molar's buccal side is lateral, a central incisor's labial side anterior.
    const int left_quadrant = jaw == tp::Jaw::upper ? 2 : 3;
    const int m6 = left_quadrant * 10 + 6, i1 = left_quadrant * 10 + 1;
    const Vec3<double> o6 = tp::arch_outward(arch, m6, arch.occlusal_S), o1 = tp::arch_outward(arch, i1, arch.occlusal_S);
    EXPECT_GT(o6.x(), 0.8) << "first molar " << m6 << " should face +x (the patient's left, buccal)";
    EXPECT_GT(o1.z(), 0.8) << "central incisor " << i1 << " should face +z (anterior, labial)";
  }
}

TEST(LabelDentalArch, TheLabelledLowerFirstMolarIsTheBundledFdi36) {
  const auto arch = real_arch(tp::Jaw::lower);
  const auto m36 = tp::read_mesh(std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-lower-molar36/Ref_Mesh_Tag=0_FDI=36.obj");
  const auto& t = arch.at(36);
  EXPECT_EQ(t.mesh_S.F.rows(), m36.F.rows());
  EXPECT_EQ(t.mesh_S.V.rows(), m36.V.rows());
  EXPECT_LT((t.mesh_S.V.colwise().mean() - m36.V.colwise().mean()).norm(), 1e-6);
  EXPECT_LT((t.mesh_S.V.colwise().maxCoeff() - m36.V.colwise().maxCoeff()).norm(), 1e-6);
  EXPECT_EQ(arch.others(36).F.rows(), 83262 - m36.F.rows());
}
