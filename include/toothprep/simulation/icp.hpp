#pragma once
/// \file
/// Rigid point-to-plane ICP with a robust loss: aligns source points onto a target mesh (its AABB tree
/// and face normals). Each iteration pairs every moved source point with its closest point on the
/// target, linearises the plane residual r = n·(X s − c) about the current pose (rotation about the
/// moved points' centroid), weights it by the loss (iteratively reweighted least squares) and solves
/// the 6×6 normal equations. Deterministic: correspondences may be found on several threads, but all
/// sums run in sample order.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/simulation/deviation.hpp"

namespace toothprep::simulation {

enum class RobustLoss {
  least_squares,
  huber,   ///< weight 1 for |r| ≤ δ, δ/|r| beyond
  tukey,   ///< biweight (1 − (r/δ)²)² for |r| ≤ δ, 0 beyond
};

template <class S>
struct IcpOptions {
  RobustLoss loss = RobustLoss::huber;
  S loss_scale_mm = S(0.1);              ///< δ of the loss
  int max_iterations = 100;
  /// Stop when the pose update moves no source point by more than this, mm.
  S convergence_mm = S(1e-10);
  /// Pairs farther apart than this are ignored (+inf: all used).
  S max_correspondence_mm = std::numeric_limits<S>::infinity();
  int threads = 0;
};

template <class S>
struct IcpResult {
  Isometry3<S> X_TS = Isometry3<S>::Identity();   ///< maps the source frame onto the target frame
  int iterations = 0;
  bool converged = false;
  S rms_mm = 0;              ///< RMS point-to-plane residual of the used pairs at the final pose
  std::size_t pairs = 0;     ///< pairs used in the last iteration
};

/// Aligns `source` (#N×3, source frame) onto the target mesh (tree and its face normals, target frame),
/// starting from X_init. Throws InputError when the target is empty or fewer than 6 pairs are usable.
/// Geometric outcomes (no convergence within max_iterations, a degenerate shape that leaves a direction
/// unconstrained — solved in the least-norm sense) are reported, not thrown.
template <class S>
IcpResult<S> icp_point_to_plane(const MatX3<S>& source, const AabbTree<S>& target, const MatX3<S>& target_normals,
                                const Isometry3<S>& X_init = Isometry3<S>::Identity(), const IcpOptions<S>& opt = {}) {
  if (target.empty()) throw InputError("icp_point_to_plane: empty target mesh");
  const auto n = source.rows();
  IcpResult<S> res;
  Isometry3<S> X = X_init;
  std::vector<Vec3<S>> moved(static_cast<std::size_t>(n)), cps(static_cast<std::size_t>(n)), nrm(static_cast<std::size_t>(n));
  std::vector<char> ok(static_cast<std::size_t>(n));
  const S max2 = opt.max_correspondence_mm * opt.max_correspondence_mm;
  for (int it = 0; it < opt.max_iterations; ++it) {
    res.iterations = it + 1;
    detail::parallel_chunks(static_cast<std::size_t>(n), opt.threads, [&](std::size_t a, std::size_t b) {
      for (std::size_t s = a; s < b; ++s) {
        moved[s] = X * Vec3<S>(source.row(static_cast<Eigen::Index>(s)).transpose());
        const auto cp = target.closest_point(moved[s]);
        ok[s] = cp.face >= 0 && cp.sq_distance <= max2;
        if (ok[s]) {
          cps[s] = cp.point;
          nrm[s] = target_normals.row(cp.face).transpose();
          if (!(nrm[s].squaredNorm() > 0)) ok[s] = 0;
        }
      }
    });
    Vec3<S> c = Vec3<S>::Zero();
    std::size_t m = 0;
    for (std::size_t s = 0; s < moved.size(); ++s)
      if (ok[s]) { c += moved[s]; ++m; }
    if (m < 6) throw InputError("icp_point_to_plane: fewer than 6 usable correspondences");
    c /= S(m);
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double sr2 = 0, sw = 0;
    S extent = 0;
    for (std::size_t s = 0; s < moved.size(); ++s) {
      if (!ok[s]) continue;
      const Vec3<S> q = moved[s] - c;
      extent = std::max(extent, q.norm());
      const S r = nrm[s].dot(moved[s] - cps[s]);
      const S ar = std::abs(r), d = opt.loss_scale_mm;
      S w = 1;
      if (opt.loss == RobustLoss::huber && ar > d) w = d / ar;
      else if (opt.loss == RobustLoss::tukey) {
        const S u = ar / d;
        w = u < 1 ? (1 - u * u) * (1 - u * u) : S(0);
      }
      sr2 += double(w) * double(r) * double(r);
      sw += double(w);
      if (w == 0) continue;
      Eigen::Matrix<double, 6, 1> J;
      J.template head<3>() = q.cross(nrm[s]).template cast<double>();
      J.template tail<3>() = nrm[s].template cast<double>();
      H.noalias() += double(w) * J * J.transpose();
      g.noalias() += double(w) * double(r) * J;
    }
    res.pairs = m;
    res.rms_mm = sw > 0 ? S(std::sqrt(sr2 / sw)) : S(0);
    // Least-norm solve (unconstrained directions, e.g. rotation about a symmetry axis, stay put).
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(H);
    const auto& ev = es.eigenvalues();
    const double tol = std::max(ev.maxCoeff(), 1e-300) * 1e-12;
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 6; ++k)
      if (ev(k) > tol) x += es.eigenvectors().col(k) * (es.eigenvectors().col(k).dot(-g) / ev(k));
    const Vec3<double> w = x.template head<3>(), t = x.template tail<3>();
    const double angle = w.norm();
    Mat3<S> R = Mat3<S>::Identity();
    if (angle > 0) R = Eigen::AngleAxis<double>(angle, w / angle).toRotationMatrix().template cast<S>();
    Isometry3<S> step = Isometry3<S>::Identity();
    step.linear() = R;
    step.translation() = c - R * c + t.cast<S>();
    X = step * X;
    // Re-orthonormalise against drift.
    Eigen::JacobiSVD<Mat3<S>> svd(X.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    X.linear() = svd.matrixU() * svd.matrixV().transpose();
    const double moved_by = angle * double(extent) + t.norm();
    if (moved_by <= double(opt.convergence_mm)) {
      res.converged = true;
      break;
    }
  }
  res.X_TS = X;
  return res;
}

/// Convenience: builds the target tree and normals from a mesh.
template <class S, TriangleMesh M>
IcpResult<S> icp_point_to_plane(const MatX3<S>& source, const M& target_mesh,
                                const Isometry3<S>& X_init = Isometry3<S>::Identity(), const IcpOptions<S>& opt = {}) {
  const AabbTree<S> tree(target_mesh);
  const MatX3<S> N = face_geometry(target_mesh).N.template cast<S>();
  return icp_point_to_plane(source, tree, N, X_init, opt);
}

}  // namespace toothprep::simulation
