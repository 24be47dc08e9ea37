// tooth_frame: axes and origin rules on hand-made cases (the synthetic preparation's finishing line
// is the ring r = 5 at z = 0 centred on the origin), error cases, the suggestion overloads.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "analysis/synthetic.hpp"
#include "toothprep/analysis/tooth_frame.hpp"

using namespace toothprep;
using namespace toothprep::test;

TEST(ToothFrame, PosteriorOriginIsTheFinishingLineCentreAtItsLowestZ) {
  std::mt19937_64 rng(4);
  const auto m0 = SynthPrep{}.mesh();
  for (int trial = 0; trial < 5; ++trial) {
    const auto X = random_frame(rng, 0.1 * trial);
    const auto m = transformed(m0, X);
    const Vec3<double> z = X.linear().col(2), y = X.linear().col(1);
    const auto fl = finishing_line(m, build_topology(m), z);
    // An outward direction that is not orthogonal to z: y tilted 30° towards z.
    const Vec3<double> out = std::cos(0.5) * y + std::sin(0.5) * z;
    for (ToothKind k : {ToothKind::molar, ToothKind::premolar}) {
      const auto tf = tooth_frame(m, fl, z, k, out);
      EXPECT_LT((tf.X_ST.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
      EXPECT_EQ(tf.outward_source, OutwardSource::given);
      EXPECT_NEAR(tf.X_ST.linear().determinant(), 1.0, 1e-12);
      EXPECT_EQ(tf.highest_vertex, -1);
    }
  }
}

TEST(ToothFrame, AnteriorOriginIsTheHighestPointDroppedToTheLowestFinishingLineZ) {
  auto m = SynthPrep{}.mesh();
  const Eigen::Index apex = m.V.rows() - 1;
  m.V.row(apex) << 0.5, 0.3, 6.0;  // the unique highest vertex
  // Lower one finishing-line vertex: the lowest finishing-line z becomes −0.4.
  const auto topo = build_topology(m);
  const int low = topo.boundary_loops[0][5];
  m.V(low, 2) = -0.4;
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1));
  for (ToothKind k : {ToothKind::incisor, ToothKind::canine}) {
    const auto tf = tooth_frame(m, fl, Vec3<double>(0, 0, 1), k, Vec3<double>(0, 1, 0));
    EXPECT_EQ(tf.highest_vertex, static_cast<int>(apex));
    EXPECT_NEAR((tf.X_ST.translation() - Eigen::Vector3d(0.5, 0.3, -0.4)).norm(), 0.0, 1e-15);
    EXPECT_NEAR(tf.finishing_line_min_z, -0.4, 1e-15);
    EXPECT_EQ(tf.X_ST.linear(), Eigen::Matrix3d::Identity());
  }
  // Posterior: the centre of the finishing line (96 ring points, one lowered in z only) at z = −0.4.
  const auto tf = tooth_frame(m, fl, Vec3<double>(0, 0, 1), ToothKind::molar, Vec3<double>(0, 1, 0));
  const Eigen::Vector3d mean = fl.points.colwise().mean().transpose();
  EXPECT_NEAR((tf.X_ST.translation() - Eigen::Vector3d(mean.x(), mean.y(), -0.4)).norm(), 0.0, 1e-15);
}

TEST(ToothFrame, CentreDefinitions) {
  // A 2×2 square loop with three extra vertices on its right side: the vertex mean moves right, the
  // curve and area centroids stay at the square's centre (1, 1).
  TriMesh<double> m;
  m.V.resize(8, 3);
  m.V << 0, 0, 0, 2, 0, 0, 2, 0.5, 0, 2, 1, 0, 2, 1.5, 0, 2, 2, 0, 0, 2, 0, 1, 1, 0;
  m.F.resize(7, 3);
  m.F << 0, 1, 7, 1, 2, 7, 2, 3, 7, 3, 4, 7, 4, 5, 7, 5, 6, 7, 6, 0, 7;
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1));
  auto origin = [&](FinishingLineCentre c) {
    return tooth_frame(m, fl, Vec3<double>(0, 0, 1), ToothKind::molar, Vec3<double>(0, 1, 0),
                       ToothFrameOptions<double>{.centre = c}).X_ST.translation().eval();
  };
  EXPECT_NEAR((origin(FinishingLineCentre::vertex_mean) - Eigen::Vector3d(10.0 / 7, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((origin(FinishingLineCentre::curve_centroid) - Eigen::Vector3d(1, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((origin(FinishingLineCentre::area_centroid) - Eigen::Vector3d(1, 1, 0)).norm(), 0, 1e-12);
}

TEST(ToothFrame, OutwardTooCloseToTheAxisIsAnInputError) {
  const auto m = SynthPrep{}.mesh();
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1));
  const Vec3<double> z(0, 0, 1);
  auto dir = [](double deg) { const double a = deg * std::numbers::pi / 180; return Vec3<double>(std::sin(a), 0, std::cos(a)); };
  EXPECT_THROW(tooth_frame(m, fl, z, ToothKind::molar, dir(4.9)), InputError);
  EXPECT_THROW(tooth_frame(m, fl, z, ToothKind::molar, Vec3<double>(-dir(4.9))), InputError);
  EXPECT_NO_THROW(tooth_frame(m, fl, z, ToothKind::molar, dir(5.1)));
  const auto tf = tooth_frame(m, fl, z, ToothKind::molar, dir(5.1));
  EXPECT_NEAR((tf.X_ST.linear().col(1) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((tf.X_ST.linear().col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);  // x = y × z
  EXPECT_THROW(tooth_frame(m, fl, z, ToothKind::molar, Vec3<double>(0, 0, 0)), InputError);
  EXPECT_THROW(tooth_frame(m, fl, Vec3<double>(0, 0, 0), ToothKind::molar, Vec3<double>(0, 1, 0)), InputError);
}

TEST(ToothFrame, SuggestionOrOverride) {
  const auto m = SynthPrep{}.mesh();
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1));
  OutwardSuggestion<double> s;
  s.found = true;
  s.outward_S = Vec3<double>(1, 0, 0);
  s.confidence = 0.8;
  const auto a = tooth_frame(m, fl, Vec3<double>(0, 0, 1), ToothKind::molar, s);
  EXPECT_EQ(a.outward_source, OutwardSource::suggested);
  EXPECT_DOUBLE_EQ(a.outward_confidence, 0.8);
  EXPECT_NEAR(a.X_ST.linear()(0, 1), 1.0, 1e-15);
  const auto b = tooth_frame(m, fl, Vec3<double>(0, 0, 1), ToothKind::molar, s, Vec3<double>(0, -1, 0));
  EXPECT_EQ(b.outward_source, OutwardSource::given);
  EXPECT_NEAR(b.X_ST.linear()(1, 1), -1.0, 1e-15);
  s.found = false;
  EXPECT_THROW(tooth_frame(m, fl, Vec3<double>(0, 0, 1), ToothKind::molar, s), InputError);
}

TEST(ToothFrame, Float) {
  auto m = to_trimesh<float>(SynthPrep{}.mesh());
  m.V(m.V.rows() - 1, 2) += 0.5f;  // a unique highest point above the origin (the flat table ties otherwise)
  const auto fl = finishing_line(m, build_topology(m), Vec3<float>(0, 0, 1));
  const auto tf = tooth_frame(m, fl, Vec3<float>(0, 0, 1), ToothKind::incisor, Vec3<float>(0, 1, 0));
  static_assert(std::is_same_v<decltype(tf.X_ST), Isometry3<float>>);
  EXPECT_NEAR(tf.X_ST.translation().norm(), 0.0f, 1e-5f);
}

// ---- Phantom cases (analysis/phantoms.hpp): 4 kinds × tilts 0°, 12.5°, 25°, arbitrary scan frames.
#include "analysis/phantoms.hpp"
#include "toothprep/analysis/tool_axis.hpp"

TEST(ToothFramePhantom, OriginRulesExactForEachKind) {
  // With the true axis and outward, the frame must equal the generator's X_ST (its origin follows the
  // paper's rule per kind: area centroid of the finishing line for molars/premolars, highest vertex
  // for canines/incisors, both dropped to the lowest finishing-line z).
  for (ToothKind kind : kKinds)
    for (int t = 0; t < 3; ++t) {
      const auto& pc = phantom_case(kind, t);
      const std::string what = std::string(to_string(kind)) + " tilt " + std::to_string(kTilts[t]);
      const Vec3<double> z = pc.insertion_axis_S;
      const auto fl = finishing_line(pc.prepared, build_topology(pc.prepared), z);
      const auto tf = tooth_frame(pc.prepared, fl, z, kind, Vec3<double>(pc.outward_S));
      EXPECT_LT((tf.X_ST.translation() - pc.X_ST.translation()).norm(), 1e-9) << what;
      EXPECT_LT((tf.X_ST.linear() - pc.X_ST.linear()).cwiseAbs().maxCoeff(), 1e-12) << what;
      EXPECT_EQ(tf.highest_vertex >= 0, !is_posterior(kind)) << what;
      // The other rule gives a different origin (the rules are not interchangeable on these shapes).
      const ToothKind other = is_posterior(kind) ? ToothKind::incisor : ToothKind::molar;
      const auto tf2 = tooth_frame(pc.prepared, fl, z, other, Vec3<double>(pc.outward_S));
      EXPECT_GT((tf2.X_ST.translation() - pc.X_ST.translation()).norm(), 1e-3) << what;
      // The whole pipeline (estimated axis) lands within 0.1 mm and 1° on undercut-free designs.
      if (pc.undercut_area_mm2 == 0) {
        const auto ax = tool_axis(pc.prepared, face_geometry(pc.prepared));
        const auto fle = finishing_line(pc.prepared, build_topology(pc.prepared), ax.axis);
        const auto tfe = tooth_frame(pc.prepared, fle, ax.axis, kind, Vec3<double>(pc.outward_S));
        EXPECT_LT((tfe.X_ST.translation() - pc.X_ST.translation()).norm(), 0.1) << what;
        EXPECT_LT(angle_deg(tfe.X_ST.linear().col(1), pc.outward_S), 1.0) << what;
      }
    }
}
