#pragma once
/// \file
/// The paper's Table I: deviation of a prepared tooth from its design in the in-situ frame and after a
/// best-fit rigid alignment, for a simulated preparation or a real post-operative scan.
///
/// In situ: the design is placed on the prepared mesh by the registration alone — the toolpath's own
/// frame for a simulation; for a scan, the transform that aligns the unprepared parts of the pre-
/// and post-operative scans (ICP restricted to the faces outside the target tooth), or a given one.
/// Best fit: point-to-plane ICP of the design samples onto the prepared mesh, starting in situ, which
/// removes the rigid part of the error and leaves the geometric discrepancy.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/simulation/deviation.hpp"
#include "toothprep/simulation/icp.hpp"

namespace toothprep::simulation {

template <class S>
struct EvaluationOptions {
  SamplingOptions<S> sampling = {};   ///< design samples for the deviation
  DeviationOptions<S> deviation = {}; ///< statistics, exclusions
  IcpOptions<S> best_fit = {};        ///< ICP of the design onto the prepared tooth
  bool do_best_fit = true;
};

/// Table I for one preparation. Deviations are per design sample (design frame D).
template <class S>
struct DeviationReport {
  std::string convention = kDeviationConvention;
  Isometry3<S> X_PD_in_situ = Isometry3<S>::Identity();   ///< design → prepared frame, by registration
  Isometry3<S> X_PD_best_fit = Isometry3<S>::Identity();  ///< design → prepared frame, best fit
  DeviationResult<S> in_situ;
  DeviationResult<S> best_fit;
  IcpResult<S> best_fit_icp;
};

/// Evaluates `design` (frame D) against the prepared mesh `prepared` (frame P) placed by X_PD.
template <class S, TriangleMesh D, TriangleMesh P>
DeviationReport<S> evaluate_deviation(const D& design, const P& prepared, const Isometry3<S>& X_PD,
                                      const EvaluationOptions<S>& opt = {}) {
  DeviationReport<S> rep;
  const AabbTree<S> tree(prepared);
  const MatX3<S> N = face_geometry(prepared).N.template cast<S>();
  const SurfaceSamples<S> smp = sample_surface<S>(design, opt.sampling);
  rep.X_PD_in_situ = X_PD;
  rep.in_situ = signed_deviation(smp, tree, X_PD, opt.deviation);
  if (opt.do_best_fit) {
    // Fit on the samples that enter the statistics (exclusions apply to the fit too).
    std::vector<Eigen::Index> keep;
    for (std::size_t s = 0; s < rep.in_situ.used.size(); ++s)
      if (rep.in_situ.used[s]) keep.push_back(static_cast<Eigen::Index>(s));
    MatX3<S> src(static_cast<Eigen::Index>(keep.size()), 3);
    for (std::size_t m = 0; m < keep.size(); ++m) src.row(static_cast<Eigen::Index>(m)) = smp.points.row(keep[m]);
    rep.best_fit_icp = icp_point_to_plane(src, tree, N, X_PD, opt.best_fit);
    rep.X_PD_best_fit = rep.best_fit_icp.X_TS;
    rep.best_fit = signed_deviation(smp, tree, rep.X_PD_best_fit, opt.deviation);
  } else {
    rep.X_PD_best_fit = X_PD;
    rep.best_fit = rep.in_situ;
  }
  return rep;
}

template <class S>
struct ScanRegistrationOptions {
  /// Samples on the pre-operative scan outside the target tooth for the in-situ ICP.
  SamplingOptions<S> sampling{SampleMode::area_uniform, 20000, 7};
  IcpOptions<S> icp = {};
  Isometry3<S> X_PS_initial = Isometry3<S>::Identity();  ///< starting guess: pre-op scan → post-op scan
};

/// Registers a post-operative scan (frame P) to the pre-operative scan (frame S) on the unprepared
/// anatomy: ICP of samples from the pre-op faces *not* listed in `target_faces` onto the post-op scan.
/// Returns X_PS (pre-op scan frame → post-op frame) in `X_TS` of the ICP result.
template <class S, TriangleMesh Pre, TriangleMesh Post>
IcpResult<S> register_scans(const Pre& preop_S, const std::vector<int>& target_faces, const Post& postop_P,
                            const ScanRegistrationOptions<S>& opt = {}) {
  std::vector<char> is_target(num_faces(preop_S), 0);
  for (int f : target_faces)
    if (f >= 0 && std::size_t(f) < is_target.size()) is_target[std::size_t(f)] = 1;
  TriMesh<S> rest;
  rest.V = to_trimesh<S>(preop_S).V;
  std::vector<std::array<int, 3>> F;
  for (std::size_t f = 0; f < is_target.size(); ++f)
    if (!is_target[f]) F.push_back(face(preop_S, f));
  if (F.empty()) throw InputError("register_scans: no pre-operative faces outside the target tooth");
  rest.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) rest.F.row(static_cast<Eigen::Index>(f)) << F[f][0], F[f][1], F[f][2];
  const SurfaceSamples<S> smp = sample_surface<S>(rest, opt.sampling);
  return icp_point_to_plane<S>(smp.points, postop_P, opt.X_PS_initial, opt.icp);
}

/// Real-scan evaluation: `design_S` in the pre-op scan frame; in situ by `X_PS_given` when set, else by
/// `register_scans` on the unprepared anatomy; then best fit. The registration result is returned.
template <class S, TriangleMesh D, TriangleMesh Pre, TriangleMesh Post>
DeviationReport<S> evaluate_scan(const D& design_S, const Pre& preop_S, const std::vector<int>& target_faces,
                                 const Post& postop_P, const std::optional<Isometry3<S>>& X_PS_given = std::nullopt,
                                 const EvaluationOptions<S>& opt = {}, const ScanRegistrationOptions<S>& reg = {},
                                 IcpResult<S>* registration = nullptr) {
  Isometry3<S> X_PS;
  if (X_PS_given) {
    X_PS = *X_PS_given;
  } else {
    const IcpResult<S> r = register_scans<S>(preop_S, target_faces, postop_P, reg);
    if (registration) *registration = r;
    X_PS = r.X_TS;
  }
  return evaluate_deviation<S>(design_S, postop_P, X_PS, opt);
}

}  // namespace toothprep::simulation
