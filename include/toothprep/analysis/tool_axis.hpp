#pragma once
/// \file
/// The tool (bur) axis of a designed preparation (paper §IV-A, "Local frame determination").
///
/// The bur, held at a constant direction z, can shape a facet with outward normal n without cutting
/// into the design only if z·n ≥ 0. The paper's axis maximises the number of such facets,
///
///   z* = argmax_{z ∈ S²} Σᵢ 1(z·nᵢ ≥ 0),                                   (1)
///
/// through its smooth surrogate
///
///   z* = argmax_{z ∈ S²} Σᵢ wᵢ σ(k z·nᵢ),   σ(x) = 1 / (1 + e^{−x}),  k = 100,   (2)
///
/// with wᵢ = 1 (the paper) or wᵢ = area (option). With k = 100 σ falls from 0.95 to 0.05 while the
/// angle between z and n goes from 88.3° to 91.7°, so (2) is (1) with a 3.4° soft edge.
///
/// Method (global and deterministic; single-threaded, so the result does not depend on threads):
/// 1. Normals are binned on a cube map (each bin: total weight and weight-averaged direction).
/// 2. ≥ 1000 Fibonacci-sphere seeds are scored on coarse bins by (1) (ties broken by the weight of
///    normals within 0.1 rad of the seed's hemisphere edge, i.e. by depth inside the feasible region).
/// 3. The best seeds at least `start_separation_rad` apart are refined by Riemannian Newton steps on
///    S² (gradient steps where the Riemannian Hessian is not definite) inside a trust radius that
///    doubles on success and halves on failure; first on coarse bins, then the best few on fine bins
///    (or on the faces themselves for small meshes), then the best one on all faces.
/// Inside the region where every facet is reachable (2) is flat up to tails e^{−k z·n}; the
/// optimiser minimises the complement Σ wᵢ σ(−k z·nᵢ) so those tails keep full relative precision,
/// which makes the optimum the axis farthest, in this soft sense, from every facet's 90° limit.
/// All internal sums are in double, whatever S is.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "toothprep/analysis/detail/normals.hpp"
#include "toothprep/analysis/detail/sphere.hpp"
#include "toothprep/analysis/undercut_report.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

template <class S>
struct ToolAxisOptions {
  S k = S(100);                    ///< sigmoid steepness in (2); > 0
  bool area_weighted = false;      ///< wᵢ = face area instead of 1
  int num_seeds = 2000;            ///< Fibonacci seeds; ≥ 1 (the paper's method wants ≥ 1000)
  int num_starts = 8;              ///< seeds refined on coarse bins
  int num_fine_starts = 3;         ///< of those, refined on fine bins
  S start_separation_rad = S(10.0 * std::numbers::pi / 180.0);  ///< minimum angle between starts
  int coarse_bins = 16;            ///< cube-map cells per cube edge for seeding (6·R² bins)
  int fine_bins = 64;              ///< cube-map cells per cube edge for the fine stage
  int exact_below_faces = 20000;   ///< with fewer usable faces the fine stage uses the faces directly
  int max_iterations = 100;        ///< per start and stage
  S step_tolerance_rad = S(1e-10); ///< stop when the accepted step is shorter
  UndercutOptions<S> undercut = {};
};

/// The optimised axis, how well it covers the design, and where it does not.
template <class S>
struct ToolAxisResult {
  Vec3<S> axis;                 ///< unit, in the mesh frame, pointing out of the tooth (occlusally)
  S objective = S(0);           ///< (2) at `axis`: Σ wᵢ σ(k z·nᵢ)
  S objective_bound = S(0);     ///< Σ wᵢ over usable faces (the value if every face were covered)
  int covered_faces = 0;        ///< (1) at `axis`: usable faces with z·n ≥ 0
  int usable_faces = 0;         ///< faces with a valid normal
  S fraction_by_count = S(0);   ///< covered_faces / usable_faces
  S fraction_by_area = S(0);    ///< area of faces with z·n ≥ 0 / usable area
  UndercutReport<S> undercut;   ///< faces with z·n < −sin(tol) (see UndercutOptions)
  std::vector<int> skipped_faces;  ///< degenerate faces or NaN/zero normals: ignored, never a crash
  int iterations = 0;           ///< Newton/gradient iterations over all starts and stages
  bool converged = false;       ///< the final stage met the step tolerance within max_iterations
};

namespace analysis::detail {

/// Weighted unit normals in structure-of-arrays form.
struct NormalSet {
  std::vector<double> x, y, z, w;
  std::size_t size() const { return w.size(); }
  void push(const Eigen::Vector3d& n, double weight) {
    x.push_back(n.x()); y.push_back(n.y()); z.push_back(n.z()); w.push_back(weight);
  }
};

/// Bins a normal set on a cube map with R cells per edge (weights summed, directions weight-averaged).
inline NormalSet bin_normals(const NormalSet& in, int R) {
  std::vector<Eigen::Vector3d> sum(static_cast<std::size_t>(6 * R * R), Eigen::Vector3d::Zero());
  std::vector<double> wsum(sum.size(), 0.0);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d n(in.x[i], in.y[i], in.z[i]);
    const auto c = static_cast<std::size_t>(cube_cell(n, R));
    sum[c] += in.w[i] * n;
    wsum[c] += in.w[i];
  }
  NormalSet out;
  for (std::size_t c = 0; c < sum.size(); ++c)
    if (wsum[c] > 0 && sum[c].norm() > 0) out.push(sum[c].normalized(), wsum[c]);
  return out;
}

/// σ(−x) and σ'(x) = σ(x)σ(−x), without cancellation.
inline void sigmoid_parts(double x, double& comp, double& d1, double& one_minus_2s) {
  const double e = std::exp(-std::abs(x));
  const double inv = 1.0 / (1.0 + e);
  comp = x >= 0 ? e * inv : inv;     // σ(−x)
  d1 = e * inv * inv;                // σ'(x)
  one_minus_2s = x >= 0 ? -(1.0 - e) * inv : (1.0 - e) * inv;  // 1 − 2σ(x)
}

/// L(z) = Σ wᵢ σ(−k z·nᵢ), the weight of facets (softly) not covered.
inline double loss(const NormalSet& s, const Eigen::Vector3d& z, double k) {
  double L = 0;
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double x = k * (z.x() * s.x[i] + z.y() * s.y[i] + z.z() * s.z[i]);
    const double e = std::exp(-std::abs(x));
    L += s.w[i] * (x >= 0 ? e : 1.0) / (1.0 + e);
  }
  return L;
}

/// L, its Euclidean gradient and Hessian at z.
inline double loss_derivatives(const NormalSet& s, const Eigen::Vector3d& z, double k, Eigen::Vector3d& grad,
                               Eigen::Matrix3d& hess) {
  double L = 0;
  double g[3] = {0, 0, 0}, h[6] = {0, 0, 0, 0, 0, 0};
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double nx = s.x[i], ny = s.y[i], nz = s.z[i];
    const double x = k * (z.x() * nx + z.y() * ny + z.z() * nz);
    double comp, d1, m2s;
    sigmoid_parts(x, comp, d1, m2s);
    L += s.w[i] * comp;
    const double a = -s.w[i] * k * d1;        // dL/d(z·n)
    const double b = -s.w[i] * k * k * d1 * m2s;  // d²L/d(z·n)²
    g[0] += a * nx; g[1] += a * ny; g[2] += a * nz;
    h[0] += b * nx * nx; h[1] += b * nx * ny; h[2] += b * nx * nz;
    h[3] += b * ny * ny; h[4] += b * ny * nz; h[5] += b * nz * nz;
  }
  grad = Eigen::Vector3d(g[0], g[1], g[2]);
  hess << h[0], h[1], h[2], h[1], h[3], h[4], h[2], h[4], h[5];
  return L;
}

struct Refined {
  Eigen::Vector3d z;
  double loss;
  int iterations;
  bool converged;
};

/// Riemannian Newton / gradient descent of L on S² with a trust radius.
inline Refined refine_on_sphere(const NormalSet& s, Eigen::Vector3d z, double k, int max_it, double step_tol) {
  double radius = 0.1;
  const double max_radius = 0.5;
  Refined r{z, 0, 0, false};
  Eigen::Vector3d grad;
  Eigen::Matrix3d hess;
  double L = loss_derivatives(s, z, k, grad, hess);
  for (int it = 0; it < max_it; ++it) {
    ++r.iterations;
    Eigen::Vector3d e1, e2;
    tangent_basis(z, e1, e2);
    Eigen::Matrix<double, 3, 2> B;
    B << e1, e2;
    const Eigen::Vector2d G = B.transpose() * grad;
    if (!(G.norm() > 0)) { r.converged = true; break; }
    Eigen::Matrix2d H = B.transpose() * hess * B - z.dot(grad) * Eigen::Matrix2d::Identity();
    Eigen::Vector2d d;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(H);
    const bool newton = es.eigenvalues()(0) > 0;
    if (newton) d = -es.eigenvectors() * (es.eigenvectors().transpose() * G).cwiseQuotient(es.eigenvalues());
    else d = -radius * G / G.norm();
    bool clamped = false;
    if (d.norm() > radius) { d *= radius / d.norm(); clamped = true; }
    bool accepted = false;
    double step = d.norm();
    while (step >= step_tol) {
      const Eigen::Vector3d zt = (z + B * d).normalized();
      Eigen::Vector3d gt;
      Eigen::Matrix3d ht;
      const double Lt = loss_derivatives(s, zt, k, gt, ht);
      if (Lt < L) {
        z = zt; L = Lt; grad = gt; hess = ht;
        accepted = true;
        if (clamped) radius = std::min(2 * radius, max_radius);
        break;
      }
      d *= 0.5;
      step = d.norm();
      radius = std::max(step, step_tol);
      clamped = true;
    }
    if (!accepted || step < step_tol) { r.converged = true; break; }
  }
  r.z = z;
  r.loss = L;
  return r;
}

}  // namespace analysis::detail

/// Optimal tool axis of a prepared tooth (see the file comment for the method).
///
/// \param mesh  the prepared tooth, faces oriented outward (right-hand normal out of the material)
/// \param g     `face_geometry(mesh)`; rows with NaN, infinite or zero normals or non-positive area
///              are skipped and listed in `skipped_faces` (never a crash)
/// \throws InputError if k ≤ 0 or num_seeds < 1, or if no face has a usable normal.
/// A single triangle or a flat disc gives its normal. Ties between equal local optima go to the
/// seed with the smaller Fibonacci index, so the result is reproducible bit for bit.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
ToolAxisResult<S> tool_axis(const M& mesh, const FaceGeometry<S>& g, const ToolAxisOptions<S>& opt = {}) {
  namespace d = analysis::detail;
  if (!(opt.k > S(0)) || !std::isfinite(static_cast<double>(opt.k))) throw InputError("tool_axis: k must be a positive number");
  if (opt.num_seeds < 1) throw InputError("tool_axis: num_seeds must be >= 1");
  const double k = static_cast<double>(opt.k);
  ToolAxisResult<S> res;
  d::NormalSet all;
  double total_area = 0;
  const auto nf = static_cast<Eigen::Index>(num_faces(mesh));
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3d n;
    if (!d::usable_normal(g, f, n)) { res.skipped_faces.push_back(static_cast<int>(f)); continue; }
    const double a = static_cast<double>(g.A(f));
    total_area += a;
    all.push(n, opt.area_weighted ? a : 1.0);
  }
  if (all.size() == 0)
    throw InputError("tool_axis: no face of the mesh has a usable normal (" + std::to_string(nf) +
                     " faces, all degenerate or NaN)");
  res.usable_faces = static_cast<int>(all.size());

  // Seeds scored by (1) on coarse bins, ties by depth inside the feasible region.
  const d::NormalSet coarse = d::bin_normals(all, std::max(1, opt.coarse_bins));
  const auto seeds = d::fibonacci_sphere(opt.num_seeds);
  struct Scored { int index; double count, depth; };
  std::vector<Scored> scored(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Eigen::Vector3d& z = seeds[i];
    double c = 0, dep = 0;
    for (std::size_t j = 0; j < coarse.size(); ++j) {
      const double t = z.x() * coarse.x[j] + z.y() * coarse.y[j] + z.z() * coarse.z[j];
      c += t >= 0 ? coarse.w[j] : 0.0;
      dep += coarse.w[j] * std::clamp(t, 0.0, 0.1);
    }
    scored[i] = {static_cast<int>(i), c, dep};
  }
  std::stable_sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) {
    return a.count != b.count ? a.count > b.count : a.depth > b.depth;
  });
  const double cos_sep = std::cos(static_cast<double>(opt.start_separation_rad));
  std::vector<Eigen::Vector3d> starts;
  for (const Scored& s : scored) {
    if (static_cast<int>(starts.size()) >= std::max(1, opt.num_starts)) break;
    const Eigen::Vector3d& z = seeds[static_cast<std::size_t>(s.index)];
    bool far = true;
    for (const auto& q : starts) far = far && q.dot(z) < cos_sep;
    if (far) starts.push_back(z);
  }

  auto refine_all = [&](const d::NormalSet& set, const std::vector<Eigen::Vector3d>& from) {
    std::vector<d::Refined> out;
    for (const auto& z : from) {
      out.push_back(d::refine_on_sphere(set, z, k, opt.max_iterations, static_cast<double>(opt.step_tolerance_rad)));
      res.iterations += out.back().iterations;
    }
    std::stable_sort(out.begin(), out.end(), [](const d::Refined& a, const d::Refined& b) { return a.loss < b.loss; });
    return out;
  };
  // Keeps the best `n` results that are mutually distinct (more than 0.5° apart).
  auto best_distinct = [](const std::vector<d::Refined>& r, int n) {
    std::vector<Eigen::Vector3d> out;
    const double c = std::cos(0.5 * std::numbers::pi / 180.0);
    for (const auto& x : r) {
      if (static_cast<int>(out.size()) >= n) break;
      bool far = true;
      for (const auto& q : out) far = far && q.dot(x.z) < c;
      if (far) out.push_back(x.z);
    }
    return out;
  };

  const auto stage1 = refine_all(coarse, starts);
  const bool exact = static_cast<int>(all.size()) < opt.exact_below_faces;
  const auto fine_starts = best_distinct(stage1, std::max(1, opt.num_fine_starts));
  const d::NormalSet fine = exact ? d::NormalSet{} : d::bin_normals(all, std::max(1, opt.fine_bins));
  const auto stage2 = refine_all(exact ? all : fine, fine_starts);
  d::Refined final_r = stage2.front();
  if (!exact) final_r = refine_all(all, {stage2.front().z}).front();
  res.converged = final_r.converged;

  const Eigen::Vector3d z = final_r.z;
  double W = 0, covered_area = 0;
  Eigen::Index j = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3d n;
    if (!d::usable_normal(g, f, n)) continue;
    W += all.w[static_cast<std::size_t>(j++)];
    if (z.dot(n) >= 0) {
      ++res.covered_faces;
      covered_area += static_cast<double>(g.A(f));
    }
  }
  res.axis = z.cast<S>();
  res.objective = static_cast<S>(W - d::loss(all, z, k));
  res.objective_bound = static_cast<S>(W);
  res.fraction_by_count = static_cast<S>(static_cast<double>(res.covered_faces) / static_cast<double>(res.usable_faces));
  res.fraction_by_area = static_cast<S>(total_area > 0 ? covered_area / total_area : 0.0);
  res.undercut = undercut_report(mesh, g, Vec3<S>(res.axis), opt.undercut);
  return res;
}

}  // namespace toothprep
