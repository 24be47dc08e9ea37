// Point-to-plane ICP: recovery of known rigid transforms, robustness to outliers, determinism.
#include <gtest/gtest.h>

#include <random>

#include "simulation/shapes.hpp"
#include "toothprep/simulation/evaluation.hpp"
#include "toothprep/simulation/icp.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {
Isometry3<double> known_motion(double deg, Vec3<double> axis, Vec3<double> t) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = Eigen::AngleAxisd(deg * 3.14159265358979323846 / 180, axis.normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}
double max_point_error(const MatX3<double>& P, const Isometry3<double>& A, const Isometry3<double>& B) {
  double e = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Vec3<double> p = P.row(i).transpose();
    e = std::max(e, (A * p - B * p).norm());
  }
  return e;
}
}  // namespace

// Samples on the noiseless tooth-sized blob, target = the blob moved by 3° about a skew axis and
// (0.3, −0.2, 0.25) mm: ICP from identity recovers the motion to 1e-6 mm at every sample, for each loss.
TEST(Icp, RecoversKnownTransformOnNoiselessTooth) {
  const auto m = sim_test::blob(4);
  const auto X_true = known_motion(3.0, {0.3, -0.5, 1.0}, {0.3, -0.2, 0.25});
  const auto target = transformed(m, X_true);
  const auto src = sample_surface<double>(m, SamplingOptions<double>{.samples = 4000, .seed = 11});
  for (auto loss : {RobustLoss::least_squares, RobustLoss::huber, RobustLoss::tukey}) {
    IcpOptions<double> opt;
    opt.loss = loss;
    opt.loss_scale_mm = loss == RobustLoss::tukey ? 1.0 : 0.1;
    const auto r = icp_point_to_plane<double>(src.points, target, Isometry3<double>::Identity(), opt);
    EXPECT_TRUE(r.converged) << int(loss);
    EXPECT_LT(max_point_error(src.points, r.X_TS, X_true), 1e-6) << int(loss) << " after " << r.iterations;
    EXPECT_LT(r.rms_mm, 1e-7);
  }
}

// A tenth of the source points displaced by 1 mm along their normals (gross outliers): Tukey and
// Huber still recover the motion far better than least squares.
TEST(Icp, RobustLossResistsOutliers) {
  const auto m = sim_test::blob(4);
  const auto X_true = known_motion(2.0, {1, 0.2, 0.1}, {0.1, 0.2, -0.1});
  const auto target = transformed(m, X_true);
  auto src = sample_surface<double>(m, SamplingOptions<double>{.samples = 3000, .seed = 5});
  for (Eigen::Index i = 0; i < src.points.rows(); i += 10) src.points.row(i) += 1.0 * src.normals.row(i);
  MatX3<double> inliers(src.points.rows() - (src.points.rows() + 9) / 10, 3);
  for (Eigen::Index i = 0, k = 0; i < src.points.rows(); ++i)
    if (i % 10) inliers.row(k++) = src.points.row(i);
  IcpOptions<double> tukey{.loss = RobustLoss::tukey, .loss_scale_mm = 0.3};
  IcpOptions<double> ls{.loss = RobustLoss::least_squares};
  const auto rt = icp_point_to_plane<double>(src.points, target, Isometry3<double>::Identity(), tukey);
  const auto rl = icp_point_to_plane<double>(src.points, target, Isometry3<double>::Identity(), ls);
  const double et = max_point_error(inliers, rt.X_TS, X_true), el = max_point_error(inliers, rl.X_TS, X_true);
  EXPECT_LT(et, 1e-6);
  EXPECT_GT(el, 10 * et);
}

// Same inputs, any thread count: bit-identical transforms.
TEST(Icp, DeterministicForAnyThreadCount) {
  const auto m = sim_test::blob(3);
  const auto target = transformed(m, known_motion(1.5, {0, 1, 1}, {0.05, 0, 0.1}));
  const auto src = sample_surface<double>(m, SamplingOptions<double>{.samples = 5000, .seed = 2});
  const auto a = icp_point_to_plane<double>(src.points, target, Isometry3<double>::Identity(), IcpOptions<double>{.threads = 1});
  const auto b = icp_point_to_plane<double>(src.points, target, Isometry3<double>::Identity(), IcpOptions<double>{.threads = 2});
  EXPECT_TRUE(a.X_TS.matrix() == b.X_TS.matrix());
  EXPECT_EQ(a.iterations, b.iterations);
}

// Table I on a synthetic case: the "prepared" tooth is the design offset by +0.05 mm and then
// displaced rigidly (a registration error). In situ sees both; best fit removes the displacement and
// leaves the offset.
TEST(Evaluation, InSituAndBestFit) {
  const auto design = sim_test::blob(4);
  TriMesh<double> prep = design;
  prep.V += 0.05 * sim_test::vertex_normals(design);
  const auto X_err = known_motion(1.0, {1, 1, 0}, {0.12, -0.08, 0.05});
  prep = transformed(prep, X_err);
  EvaluationOptions<double> opt;
  opt.sampling.samples = 5000;
  const auto rep = evaluate_deviation<double>(design, prep, Isometry3<double>::Identity(), opt);
  EXPECT_GT(rep.in_situ.stats.rmse_mm, 0.08);
  EXPECT_NEAR(rep.best_fit.stats.min_mm, 0.05, 6e-3);
  EXPECT_NEAR(rep.best_fit.stats.max_mm, 0.05, 6e-3);
  // The fit is a minimiser: no worse than the true displacement (the offset shell leaves the
  // ellipsoid-like blob's rotations weakly constrained, so the pose itself is only near X_err).
  const AabbTree<double> tree(prep);
  const auto at_truth = signed_deviation(sample_surface<double>(design, opt.sampling), tree, X_err);
  EXPECT_LE(rep.best_fit.stats.rmse_mm, at_truth.stats.rmse_mm + 1e-5);
  EXPECT_LT(max_point_error(rep.in_situ.points, rep.X_PD_best_fit, X_err), 0.03);
}

// Real-scan flow: a pre-op "scan" of the target blob and a neighbour; the post-op scan has the target
// reduced by 0.2 mm and everything moved rigidly. Registration on the neighbour alone recovers the
// motion, so in situ the design sees exactly the reduction (−0.2 here: the post-op surface lies
// inside the design, which was the unprepared shape).
TEST(Evaluation, ScanRegisteredOnNeighbours) {
  const auto tooth = sim_test::blob(3);
  TriMesh<double> nb = sim_test::blob(3);
  for (Eigen::Index i = 0; i < nb.V.rows(); ++i) nb.V.row(i) = Vec3<double>(-nb.V(i, 1) + 10.5, nb.V(i, 0), nb.V(i, 2)).transpose();
  const TriMesh<double> pre = concatenate(tooth, nb);
  std::vector<int> target(static_cast<std::size_t>(tooth.F.rows()));
  for (std::size_t f = 0; f < target.size(); ++f) target[f] = static_cast<int>(f);
  TriMesh<double> reduced = tooth;
  reduced.V -= 0.2 * sim_test::vertex_normals(tooth);
  const auto X_PS = known_motion(2.0, {0.2, 1, 0.3}, {0.4, 0.1, -0.3});
  const TriMesh<double> post = transformed(concatenate(reduced, nb), X_PS);
  EvaluationOptions<double> opt;
  opt.sampling.samples = 4000;
  opt.deviation.max_distance_mm = 1.0;   // ignore closest points on the neighbour
  ScanRegistrationOptions<double> reg;
  reg.sampling.samples = 4000;
  IcpResult<double> r;
  const auto rep = evaluate_scan<double>(tooth, pre, target, post, std::nullopt, opt, reg, &r);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(max_point_error(tooth.V, r.X_TS, X_PS), 1e-6);
  EXPECT_NEAR(rep.in_situ.stats.min_mm, -0.2, 5e-3);   // vertex-normal offset of a coarse mesh
  EXPECT_NEAR(rep.in_situ.stats.max_mm, -0.2, 5e-3);
  // Given transform: same result.
  const auto rep2 = evaluate_scan<double>(tooth, pre, target, post, X_PS, opt);
  EXPECT_NEAR(rep2.in_situ.stats.rmse_mm, rep.in_situ.stats.rmse_mm, 1e-6);
}
