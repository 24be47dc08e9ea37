// occlusal_axial_split on a synthetic posterior preparation of revolution whose line angle is a
// fillet of radius 1 mm: the loop must pass through the fillet's 45° point at every angle, in any
// scan frame and with vertex noise; labels follow the profile. Phantom cases: phantom_cases_test.cpp.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "analysis/synthetic.hpp"
#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/analysis/occlusal_axial_split.hpp"

using namespace toothprep;
using namespace toothprep::test;

namespace {
template <class S>
OcclusalAxialSplit<S> split_in_frame(const TriMesh<S>& m_T, const Isometry3<S>& X_ST, const OcclusalAxialOptions<S>& o = {}) {
  const auto m = transformed(m_T, X_ST);
  const auto fl = finishing_line(m, build_topology(m), Vec3<S>(X_ST.linear().col(2)));
  return occlusal_axial_split(m, fl, X_ST, o);
}
}  // namespace

TEST(OcclusalAxialSplit, SyntheticLoopIsTheFillet45DegreePoint) {
  const SynthPrep sp;
  const RZ truth = sp.line_angle_45();
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 3; ++trial) {
    const auto X = random_frame(rng, 0.4 * trial);
    const auto s = split_in_frame(sp.mesh(), X);
    ASSERT_TRUE(s.found);
    ASSERT_EQ(s.loop_T.rows(), 360);
    double worst = 0;
    for (Eigen::Index j = 0; j < 360; ++j) {
      const double r = s.loop_T.row(j).head<2>().norm(), z = s.loop_T(j, 2);
      worst = std::max(worst, std::hypot(r - truth.r, z - truth.z));
      EXPECT_NEAR((X * Eigen::Vector3d(s.loop_T.row(j).transpose()) - Eigen::Vector3d(s.loop_S.row(j).transpose())).norm(), 0, 1e-9);
      EXPECT_EQ(s.interpolated[static_cast<std::size_t>(j)], 0);
    }
    // The faceted fillet (96 sectors, 0.2 mm profile steps) deviates from the circle by < 0.01 mm.
    EXPECT_LT(worst, 0.05) << "trial " << trial;
    EXPECT_NEAR(s.length_mm, 2 * std::numbers::pi * truth.r, 0.05);
  }
}

TEST(OcclusalAxialSplit, LabelsFollowTheProfile) {
  const SynthPrep sp;
  const auto m = sp.mesh();
  const auto s = split_in_frame(m, Isometry3<double>::Identity());
  const RZ truth = sp.line_angle_45();
  const auto g = face_geometry(m);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3;
    const double r = c.head<2>().norm();
    const auto lab = s.labels[static_cast<std::size_t>(f)];
    if (c.z() < 1e-9) {
      EXPECT_EQ(lab, SurfaceLabel::shoulder) << f;  // the flat shoulder
    } else if (c.z() < truth.z - 0.2) {
      EXPECT_EQ(lab, SurfaceLabel::axial) << f;  // the wall
    } else if (c.z() > truth.z + 0.2 || r < truth.r - 0.2) {
      EXPECT_EQ(lab, SurfaceLabel::occlusal) << f;
    }
  }
  EXPECT_EQ(s.shoulder_faces + s.axial_faces + s.occlusal_faces, static_cast<int>(m.F.rows()));
  EXPECT_NEAR(s.shoulder_area_mm2 + s.axial_area_mm2 + s.occlusal_area_mm2, g.A.sum(), 1e-9);
}

TEST(OcclusalAxialSplit, RobustToVertexNoise) {
  SynthPrep sp;
  sp.n = 180;
  sp.step = 0.15;
  const RZ truth = sp.line_angle_45();
  for (std::uint64_t seed : {1u, 2u}) {
    const auto m = noisy(sp.mesh(), 0.02, seed);
    const auto s = split_in_frame(m, Isometry3<double>::Identity());
    ASSERT_TRUE(s.found);
    double worst = 0;
    for (Eigen::Index j = 0; j < 360; ++j)
      worst = std::max(worst, std::hypot(s.loop_T.row(j).head<2>().norm() - truth.r, s.loop_T(j, 2) - truth.z));
    EXPECT_LT(worst, 0.3) << "seed " << seed;
  }
}

TEST(OcclusalAxialSplit, FloatAndFewPlanes) {
  const SynthPrep sp;
  const auto mf = to_trimesh<float>(sp.mesh());
  const auto s = split_in_frame(mf, Isometry3<float>::Identity(), OcclusalAxialOptions<float>{.planes = 36});
  ASSERT_TRUE(s.found);
  ASSERT_EQ(s.loop_T.rows(), 36);
  const RZ truth = sp.line_angle_45();
  for (Eigen::Index j = 0; j < 36; ++j) {
    EXPECT_NEAR(s.loop_T.row(j).head<2>().norm(), truth.r, 0.05);
    EXPECT_NEAR(s.loop_T(j, 2), truth.z, 0.05);
  }
}

TEST(OcclusalAxialSplit, FlatDiscHasNoLineAngle) {
  const auto m = disc();
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1));
  const auto s = occlusal_axial_split(m, fl, Isometry3<double>::Identity());
  EXPECT_FALSE(s.found);
  EXPECT_EQ(s.shoulder_faces, static_cast<int>(m.F.rows()));
  EXPECT_THROW(occlusal_axial_split(m, fl, Isometry3<double>::Identity(), OcclusalAxialOptions<double>{.planes = 4}), InputError);
}

// ---- Phantom cases (analysis/phantoms.hpp): molars and premolars, tilts 0°, 12.5°, 25°, arbitrary
// scan frames, the whole pipeline (estimated axis, finishing line, tooth frame), with and without
// 0.02 mm Gaussian vertex noise.
#include "analysis/phantoms.hpp"
#include "toothprep/analysis/tool_axis.hpp"
#include "toothprep/analysis/tooth_frame.hpp"

namespace {
double distance_to_closed_polyline(const Eigen::Vector3d& p, const MatX3<double>& P) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d a = P.row(i).transpose(), b = P.row((i + 1) % P.rows()).transpose();
    const Eigen::Vector3d d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}
}  // namespace

TEST(OcclusalAxialSplitPhantom, LoopWithinPointThreeMillimetresOfTheGeneratedEdge) {
  for (ToothKind kind : {ToothKind::molar, ToothKind::premolar})
    for (int t = 0; t < 3; ++t)
      for (const double sigma : {0.0, 0.02}) {
        const auto& pc = phantom_case(kind, t);
        const std::string what = std::string(to_string(kind)) + " tilt " + std::to_string(kTilts[t]) + " noise " + std::to_string(sigma);
        const auto m = sigma > 0 ? noisy(pc.prepared, sigma, 100 + static_cast<std::uint64_t>(t)) : pc.prepared;
        const auto ax = tool_axis(m, face_geometry(m));
        const auto fl = finishing_line(m, build_topology(m), ax.axis);
        const auto tf = tooth_frame(m, fl, ax.axis, kind, Vec3<double>(pc.outward_S));
        const auto s = occlusal_axial_split(m, fl, tf.X_ST);
        ASSERT_TRUE(s.found) << what;
        const auto& E = pc.occlusal_axial_edge_S;
        double to_loop = 0, to_edge = 0;
        for (Eigen::Index i = 0; i < E.rows(); ++i) to_loop = std::max(to_loop, distance_to_closed_polyline(E.row(i).transpose(), s.loop_S));
        for (Eigen::Index i = 0; i < s.loop_S.rows(); ++i) to_edge = std::max(to_edge, distance_to_closed_polyline(s.loop_S.row(i).transpose(), E));
        EXPECT_LT(to_loop, 0.3) << what;
        EXPECT_LT(to_edge, 0.3) << what;
        // Labels agree with the generator's regions (its line-angle fillet may go either way).
        int agree = 0, judged = 0;
        for (std::size_t f = 0; f < s.labels.size(); ++f) {
          const auto reg = pc.prepared_face_region[f];
          if (reg == phantom::PreparedRegion::line_angle) continue;
          ++judged;
          const SurfaceLabel want = reg == phantom::PreparedRegion::shoulder ? SurfaceLabel::shoulder
                                    : reg == phantom::PreparedRegion::occlusal ? SurfaceLabel::occlusal
                                                                               : SurfaceLabel::axial;
          agree += s.labels[f] == want;
        }
        EXPECT_GT(static_cast<double>(agree) / judged, sigma > 0 ? 0.97 : 0.995) << what;
      }
}
