// suggest_outward: synthetic arches (a prepared tooth of revolution at the origin, unprepared crowns
// as domes along a circular arch of radius 25 mm centred at (0, −25): outward = +y), straight arches
// with and without soft tissue, one neighbour, no neighbour; and the phantom cases.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "analysis/phantoms.hpp"
#include "analysis/synthetic.hpp"
#include "toothprep/analysis/suggest_outward.hpp"
#include "toothprep/analysis/tool_axis.hpp"

using namespace toothprep;
using namespace toothprep::test;

namespace {
TriMesh<double> crown(const Eigen::Vector3d& at) {  // an unprepared dome about 11 mm wide, 6.5 mm high
  TriMesh<double> m = revolve({{5.0, -1.0}, {5.5, 2.0}, {5.0, 5.0}, {3.0, 6.2}, {0.0, 6.5}}, 48);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) += at.transpose();
  return m;
}
/// Scan of the target and `n` neighbours each side along an arch of radius R (0 = straight along x).
TriMesh<double> arch_scan(double R, int mesial, int distal) {
  TriMesh<double> scan = crown(Eigen::Vector3d::Zero());
  const double pitch = 11.2;
  for (int k = -mesial; k <= distal; ++k) {
    if (k == 0) continue;
    Eigen::Vector3d p(pitch * k, 0, 0);
    if (R > 0) {
      const double a = pitch * k / R;
      p = Eigen::Vector3d(R * std::sin(a), -R + R * std::cos(a), 0);
    }
    scan = concatenate(scan, crown(p));
  }
  return scan;
}
/// A vertical soft-tissue sheet at y = y0 (x in [−6, 6], z in [−1, 9]) facing the tooth.
TriMesh<double> sheet(double y0) {
  TriMesh<double> m;
  m.V.resize(4, 3);
  m.V << -6, y0, -1, 6, y0, -1, 6, y0, 9, -6, y0, 9;
  m.F.resize(2, 3);
  if (y0 < 0) m.F << 0, 2, 1, 0, 3, 2;  // normal +y (towards the tooth)
  else m.F << 0, 1, 2, 0, 2, 3;         // normal −y
  return m;
}
}  // namespace

TEST(SuggestOutward, ConvexArchInArbitraryFrames) {
  const auto prep0 = SynthPrep{}.mesh();
  const auto scan0 = arch_scan(25.0, 1, 1);
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 6; ++trial) {
    const auto X = random_frame(rng, 0.1 * trial);
    const auto prep = transformed(prep0, X);
    const auto scan = transformed(scan0, X);
    const auto s = suggest_outward(prep, scan, Vec3<double>(X.linear().col(2)));
    ASSERT_TRUE(s.found) << s.reason;
    EXPECT_LT(angle_deg(s.outward_S, X.linear().col(1)), 15.0) << "trial " << trial;
    EXPECT_NEAR(s.outward_S.dot(X.linear().col(2)), 0.0, 1e-12);
    EXPECT_EQ(s.neighbour_centroids_S.size(), 2u);
    EXPECT_GT(s.arch_offset_mm, 1.0);  // sagitta of a 25 mm arch over ±11.2 mm: 2.5 mm
    EXPECT_GT(s.confidence, 0.8);
    EXPECT_EQ(s.reason, "arch convexity");
    EXPECT_LT(angle_deg(s.mesiodistal_S, X.linear().col(0)), 15.0);
  }
}

TEST(SuggestOutward, StraightArchNeedsTheOpenSide) {
  const auto prep = SynthPrep{}.mesh();
  const Vec3<double> z(0, 0, 1);
  const auto straight = arch_scan(0.0, 1, 1);
  const auto none = suggest_outward(prep, straight, z);
  EXPECT_FALSE(none.found);
  EXPECT_LT(angle_deg(none.mesiodistal_S.cwiseAbs(), Eigen::Vector3d::UnitX()), 1.0);  // still known
  // Soft tissue on the −y side only: the mouth is open towards +y.
  const auto s = suggest_outward(prep, concatenate(straight, sheet(-12.0)), z);
  ASSERT_TRUE(s.found);
  EXPECT_LT(angle_deg(s.outward_S, Eigen::Vector3d::UnitY()), 1.0);
  EXPECT_EQ(s.reason, "open side (soft tissue)");
  const auto s2 = suggest_outward(prep, concatenate(straight, sheet(12.0)), z);
  ASSERT_TRUE(s2.found);
  EXPECT_LT(angle_deg(s2.outward_S, -Eigen::Vector3d::UnitY()), 1.0);
}

TEST(SuggestOutward, OneNeighbourOrNone) {
  const auto prep = SynthPrep{}.mesh();
  const Vec3<double> z(0, 0, 1);
  // The last tooth of a scan: only the mesial neighbour; the arch curvature is then unknown but the
  // mesiodistal line is the direction to that neighbour; tissue decides the side.
  const auto s = suggest_outward(prep, concatenate(arch_scan(0.0, 1, 0), sheet(-12.0)), z);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.neighbour_centroids_S.size(), 1u);
  EXPECT_LT(angle_deg(s.outward_S, Eigen::Vector3d::UnitY()), 1.0);
  const auto lone = suggest_outward(prep, crown(Eigen::Vector3d::Zero()), z);
  EXPECT_FALSE(lone.found);
  EXPECT_FALSE(lone.reason.empty());
  EXPECT_THROW(suggest_outward(prep, lone.found ? prep : crown(Eigen::Vector3d::Zero()), Vec3<double>(0, 0, 0)), InputError);
}

TEST(SuggestOutward, Float) {
  const auto prep = to_trimesh<float>(SynthPrep{}.mesh());
  const auto scan = to_trimesh<float>(arch_scan(25.0, 1, 1));
  const auto s = suggest_outward(prep, scan, Vec3<float>(0, 0, 1));
  static_assert(std::is_same_v<decltype(s.outward_S), Vec3<float>>);
  ASSERT_TRUE(s.found);
  EXPECT_GT(s.outward_S.y(), std::cos(15.0f * std::numbers::pi_v<float> / 180));
}

TEST(SuggestOutwardPhantom, WithinFifteenDegreesOnPhantomsWithNeighbours) {
  // Phantoms with neighbours and cheek (a sheet round the teeth with a window out of the mouth),
  // with the estimated tool axis.
  for (ToothKind kind : kKinds)
    for (int t = 0; t < 3; ++t) {
      const auto& pc = phantom_case(kind, t);
      const std::string what = std::string(to_string(kind)) + " tilt " + std::to_string(kTilts[t]);
      const auto ax = tool_axis(pc.prepared, face_geometry(pc.prepared));
      const auto s = suggest_outward(pc.prepared, pc.scan, ax.axis);
      ASSERT_TRUE(s.found) << what << ": " << s.reason;
      EXPECT_LT(angle_deg(s.outward_S, pc.outward_S), 15.0) << what;
      EXPECT_EQ(s.neighbour_centroids_S.size(), 2u) << what;
      // Posterior cases read a strong open-side cue; tipped anterior ones are right but unsure
      // (the narrow crowns make the neighbours' chord wobble by a few tenths of a millimetre).
      EXPECT_GT(s.confidence, is_posterior(kind) ? 0.3 : 0.0) << what;
    }
}

TEST(SuggestOutwardPhantom, WithoutCheekNeverConfidentlyWrong) {
  // The phantom's neighbours stand on a straight line: without the cheek there is no buccal/lingual
  // cue, and the suggestion must say so rather than guess (or, given an arch cue, be right).
  for (ToothKind kind : {ToothKind::molar, ToothKind::incisor}) {
    phantom::PhantomOptions o;
    o.kind = kind;
    o.X_ST = scan_frame(30 + static_cast<int>(kind));
    const auto pc = phantom::make_phantom(o);
    const auto s = suggest_outward(pc.prepared, pc.scan, Vec3<double>(pc.insertion_axis_S));
    EXPECT_LT(angle_deg(s.mesiodistal_S.cwiseAbs(), pc.X_ST.linear().col(0).cwiseAbs()), 15.0);
    if (s.found) {
      EXPECT_LT(angle_deg(s.outward_S, pc.outward_S), 15.0) << to_string(kind);
    } else {
      EXPECT_FALSE(s.reason.empty());
    }
  }
}
