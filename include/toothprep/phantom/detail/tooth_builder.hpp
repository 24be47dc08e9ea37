#pragma once
/// \file
/// The crown generator behind `make_phantom`: one tooth (prepared, unprepared, gingiva band) of a given
/// kind, built on a structured grid in its own tooth frame T. See docs/phantom.md for the geometry.
///
/// Construction in brief. The finishing line lies on a convex *margin curve* M given by its support
/// function h(φ) (φ = direction of the outward normal in the XY plane): M(φ) = h·n + h'·t, with
/// n = (cos φ, sin φ), t = (−sin φ, cos φ). The grid's columns are margin normals: the point at inward
/// offset d of column φ is P(φ, d) = (h − d)·n + h'·t, regular while d < h + h'' (the radius of
/// curvature), which every profile here respects. Columns are spaced by equal arc length of M, rows
/// follow a per-column profile (shoulder, wall, ...), and polar caps close the top and the bottom.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/phantom/detail/grid.hpp"
#include "toothprep/phantom/detail/random.hpp"
#include "toothprep/phantom/detail/roots.hpp"

namespace toothprep::phantom::detail {

inline constexpr double kPi = 3.14159265358979323846;

/// Support function ρ + sx·√(cos²φ+ε²) + sy·√(sin²φ+ε²) + ex·√(cos²(φ−a)+ε²) + cx·cos φ + cy·sin φ:
/// the Minkowski sum of a disk (radius ρ), three thin ellipses and a translation — always convex, with
/// radius of curvature ≥ ρ.
struct SupportCurve {
  double rho = 1, sx = 0, sy = 0, eps = 0.3, ex = 0, ex_angle = 0, cx = 0, cy = 0;

  static double f(double c, double e) { return std::sqrt(c * c + e * e); }
  static double k(double c, double e) { return (1 + e * e) * e * e / std::pow(c * c + e * e, 1.5); }

  double h(double p) const {
    return rho + sx * f(std::cos(p), eps) + sy * f(std::sin(p), eps) + ex * f(std::cos(p - ex_angle), eps) +
           cx * std::cos(p) + cy * std::sin(p);
  }
  double dh(double p) const {
    const double c = std::cos(p), s = std::sin(p), ce = std::cos(p - ex_angle), se = std::sin(p - ex_angle);
    return -sx * c * s / f(c, eps) + sy * s * c / f(s, eps) - ex * ce * se / f(ce, eps) - cx * s + cy * c;
  }
  /// Radius of curvature h + h''.
  double radius(double p) const {
    return rho + sx * k(std::cos(p), eps) + sy * k(std::sin(p), eps) + ex * k(std::cos(p - ex_angle), eps);
  }
  /// Point at inward offset d along the normal of direction p.
  Vec2<double> point(double p, double d = 0) const {
    const Vec2<double> n(std::cos(p), std::sin(p)), t(-std::sin(p), std::cos(p));
    return (h(p) - d) * n + dh(p) * t;
  }
};

/// A signed Gaussian bump of the occlusal anatomy, in T's XY (before the origin shift).
struct Bump {
  Vec2<double> q = Vec2<double>::Zero();
  double height = 0, sx = 1, sy = 1;
};

/// Every shape parameter of one tooth, after the seeded draws.
struct ToothParams {
  ToothKind kind = ToothKind::molar;
  SupportCurve margin;
  double scallop_distal = 1, scallop_mesial = 1, scallop_bl = 0;  // finishing line heights (mm)
  double shoulder = 1, alpha = 0, undercut = 0;                   // mm, rad, rad
  // Posterior.
  double r_la = 0.8, zr0 = 4, rim_kappa = 4;
  std::vector<std::array<double, 2>> rim_bumps;  // (azimuth, height) of the rim's cusp ridges
  double z0_rel = 0;                             // cap centre height relative to zr0
  std::vector<Bump> bumps;
  // Anterior.
  double wall_fraction = 0.45, r_ridge = 0.55, t_half = 0.15, t_eps = 0.02, t_y = 0;
  double edge_peak = 7, edge_curv = 0.08, edge_cone = 0;  // E(x) = peak − curv·x² − cone·(√(x²+¼)−½)
  double edge_bevel = 0.1;  // the incisal edge falls lingually by this much per mm (unique apex)
  // Unprepared.
  double red_ax = 1.3, red_occ = 1.8, red_h_top = 1.3;
  double bulge_buccal = 0.5, bulge_lingual = 0.4, bulge_prox = 0.35;
  double root_length = 3, root_inset = 0.8;
};

struct KindNominal {
  double width_x, width_y, rho, eps, scallop;
};

inline KindNominal kind_nominal(ToothKind k) {
  switch (k) {
    case ToothKind::molar: return {10.0, 10.0, 3.0, 0.35, 1.0};
    case ToothKind::premolar: return {7.0, 8.0, 2.5, 0.35, 1.3};
    case ToothKind::canine: return {7.0, 8.0, 2.6, 0.35, 2.0};
    case ToothKind::incisor: return {8.5, 7.0, 2.6, 0.35, 2.5};
  }
  return {10.0, 10.0, 3.0, 0.35, 1.0};
}

/// Draws the seeded parameters. The order of the draws is part of the format: do not reorder.
inline ToothParams draw_params(ToothKind kind, std::uint64_t seed, double shoulder, double alpha, double undercut) {
  Rng rng(mix_seed(seed ^ (0x51ull * (static_cast<std::uint64_t>(kind) + 1))));
  ToothParams p;
  p.kind = kind;
  p.shoulder = shoulder;
  p.alpha = alpha;
  p.undercut = undercut;
  const KindNominal nom = kind_nominal(kind);
  const double wx = rng.around(nom.width_x, 0.04) / 2, wy = rng.around(nom.width_y, 0.04) / 2;
  SupportCurve& m = p.margin;
  m.rho = nom.rho;
  m.eps = nom.eps;
  m.ex = rng.uniform(0.0, 0.25);
  m.ex_angle = rng.uniform(0.0, kPi);
  // Solve sx, sy so that h(0) = wx, h(π/2) = wy.
  const double a = std::sqrt(1 + m.eps * m.eps), e = m.eps;
  const double ex0 = m.ex * SupportCurve::f(std::cos(-m.ex_angle), e);
  const double ex1 = m.ex * SupportCurve::f(std::cos(kPi / 2 - m.ex_angle), e);
  const double bx = wx - m.rho - ex0, by = wy - m.rho - ex1, det = a * a - e * e;
  m.sx = std::max(0.0, (bx * a - by * e) / det);
  m.sy = std::max(0.0, (by * a - bx * e) / det);
  p.scallop_distal = rng.around(nom.scallop, 0.15);
  p.scallop_mesial = rng.around(nom.scallop, 0.15);
  p.scallop_bl = rng.uniform(-0.15, 0.15);

  switch (kind) {
    case ToothKind::molar: {
      p.r_la = rng.uniform(0.7, 0.9);
      p.zr0 = rng.uniform(3.9, 4.2);
      const double az[4] = {kPi / 4, 3 * kPi / 4, -3 * kPi / 4, -kPi / 4};  // DB, MB, ML, DL
      const double hz[4] = {0.35, 0.4, 0.45, 0.3};
      for (int i = 0; i < 4; ++i) p.rim_bumps.push_back({az[i] + rng.uniform(-0.08, 0.08), hz[i] + rng.uniform(-0.06, 0.06)});
      p.rim_kappa = 3.5;
      p.z0_rel = -0.1;
      const double ch[4] = {0.4, 0.45, 0.5, 0.35};
      for (int i = 0; i < 4; ++i) {
        Bump b;
        const double rr = rng.uniform(1.9, 2.2), th = az[i] + rng.uniform(-0.1, 0.1);
        b.q = Vec2<double>(rr * std::cos(th), rr * std::sin(th));
        b.height = ch[i] + rng.uniform(-0.08, 0.08);
        b.sx = b.sy = rng.uniform(1.2, 1.35);
        p.bumps.push_back(b);
      }
      Bump fossa;
      fossa.q = Vec2<double>(rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25));
      fossa.height = -rng.uniform(0.5, 0.6);
      fossa.sx = fossa.sy = rng.uniform(1.3, 1.45);
      p.bumps.push_back(fossa);
      break;
    }
    case ToothKind::premolar: {
      p.r_la = rng.uniform(0.6, 0.8);
      p.zr0 = rng.uniform(4.0, 4.4);
      p.rim_bumps.push_back({kPi / 2 + rng.uniform(-0.08, 0.08), 0.3 + rng.uniform(-0.05, 0.05)});
      p.rim_bumps.push_back({-kPi / 2 + rng.uniform(-0.08, 0.08), 0.2 + rng.uniform(-0.04, 0.04)});
      p.rim_kappa = 2.0;
      p.z0_rel = -0.1;
      Bump bc, lc, groove;
      bc.q = Vec2<double>(rng.uniform(-0.2, 0.2), rng.uniform(1.3, 1.6));
      bc.height = rng.uniform(0.4, 0.5);
      bc.sx = 1.6; bc.sy = 1.2;
      lc.q = Vec2<double>(rng.uniform(-0.2, 0.2), -rng.uniform(1.2, 1.5));
      lc.height = rng.uniform(0.25, 0.32);
      lc.sx = 1.5; lc.sy = 1.2;
      groove.q = Vec2<double>(rng.uniform(-0.2, 0.2), rng.uniform(-0.15, 0.15));
      groove.height = -rng.uniform(0.35, 0.42);
      groove.sx = 2.2; groove.sy = 1.35;
      p.bumps = {bc, lc, groove};
      break;
    }
    case ToothKind::canine: {
      p.wall_fraction = 0.4;
      p.r_ridge = rng.uniform(0.6, 0.75);
      p.t_half = 0.15;
      p.t_y = rng.uniform(-0.15, 0.15);
      p.edge_peak = rng.uniform(7.6, 8.0);
      p.edge_curv = 0.0;
      p.edge_cone = rng.uniform(0.45, 0.6);
      p.red_h_top = 0.9;
      p.red_occ = 2.0;
      p.red_ax = 1.2;
      p.bulge_buccal = 0.45; p.bulge_lingual = 0.35; p.bulge_prox = 0.3;
      break;
    }
    case ToothKind::incisor: {
      p.wall_fraction = 0.45;
      p.r_ridge = rng.uniform(0.5, 0.6);
      p.t_half = 0.12;
      p.t_y = rng.uniform(-0.3, 0.0);
      p.edge_peak = rng.uniform(7.0, 7.4);
      p.edge_curv = rng.uniform(0.05, 0.08);
      p.edge_cone = 0.0;
      p.red_h_top = 0.8;
      p.red_occ = 2.0;
      p.red_ax = 1.2;
      p.bulge_buccal = 0.4; p.bulge_lingual = 0.3; p.bulge_prox = 0.3;
      break;
    }
  }
  p.root_length = rng.uniform(2.8, 3.2);
  return p;
}

/// One generated tooth in its tooth frame T (origin already at the paper's rule).
struct ToothMeshes {
  TriMesh<double> prepared, unprepared, gingiva;
  std::vector<std::uint8_t> prepared_labels;
  std::vector<int> margin_vertices;  ///< prepared vertex ids of the finishing line, CCW from +z
  std::vector<int> edge_vertices;    ///< posterior: prepared vertex ids of the 45° line-angle row
  Vec3<double> origin_C = Vec3<double>::Zero();  ///< origin of T in the construction frame
  std::vector<Vec3<double>> root_apex;           ///< with roots: each root's apex in T (sector order)
};

/// Anterior teeth: the incisal plane at the proximal ends leans this much more than the wall (rad), and
/// the rim correspondence may twist by up to these angles (degrees) at the ends and at the labial/lingual sides.
inline constexpr double kProximalIncline = 12.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kTwistEnds = 25.0, kTwistSides = 30.0;

inline double smoothstep3(double s) { return s * s * (3 - 2 * s); }

/// Window of the occlusal anatomy over the cap parameter s (1 at the rim, 0 at the centre).
inline double cap_window(double s) {
  constexpr double s0 = 0.45;
  if (s <= s0) return 1;
  return 1 - smoothstep3((s - s0) / (1 - s0));
}

/// Builds one tooth. `h` = target edge length (mm). `want_gingiva` adds the band. With `roots` (count
/// > 0) the unprepared tooth gets those roots below its finishing-line ring instead of the root stump;
/// everything above that ring, and the prepared tooth and gingiva, are the same bit for bit.
inline ToothMeshes build_tooth(const ToothParams& P, double h, bool want_gingiva, const RootParams* roots = nullptr) {
  const bool posterior = is_posterior(P.kind);
  const SupportCurve& M = P.margin;

  // --- Columns by equal arc length of the margin curve, starting at φ = −π/2 (lingual). ---
  const int table = 4096;
  std::vector<double> cum(table + 1, 0.0);
  const double phi0 = -kPi / 2;
  for (int i = 0; i < table; ++i) {
    const double pa = phi0 + 2 * kPi * i / table, pb = phi0 + 2 * kPi * (i + 1) / table;
    cum[static_cast<std::size_t>(i) + 1] =
        cum[static_cast<std::size_t>(i)] + (M.radius(pa) + 4 * M.radius((pa + pb) / 2) + M.radius(pb)) / 6 * (pb - pa);
  }
  const double perimeter = cum.back();
  const int base = std::max(16, static_cast<int>(std::ceil(perimeter / h)));
  int J = 0;
  while ((base >> (J + 1)) >= 8) ++J;
  const int N = ((base + (1 << J) - 1) >> J) << J;
  std::vector<double> phi(static_cast<std::size_t>(N));
  {
    std::size_t i = 0;
    for (int j = 0; j < N; ++j) {
      const double target = perimeter * j / N;
      while (i + 1 < cum.size() - 1 && cum[i + 1] < target) ++i;
      const double f = (target - cum[i]) / (cum[i + 1] - cum[i]);
      phi[static_cast<std::size_t>(j)] = phi0 + 2 * kPi * (static_cast<double>(i) + f) / table;
    }
  }
  auto ring_count = [&](double perim) {
    int m = 0;
    while (m < J && static_cast<double>(N >> (m + 1)) * h >= perim) ++m;
    return N >> m;
  };

  // --- Per-column quantities. ---
  struct Col {
    double phi, h, R, z_fl, lean, d_wt, z_wt;
    Vec2<double> n;
    // posterior arc centre in (d, z), rim (d_c, Zr)
    double r, d_c, z_c, zr;
    // anterior
    Vec2<double> T, A, W, nT;  // nT: outward normal of the top rim curve at T
    double lambda, z_A;
  };
  auto wrap = [](double a) { return std::atan2(std::sin(a), std::cos(a)); };
  auto z_fl_of = [&](double p) {
    const double c = std::cos(p);
    const double cp = std::max(c, 0.0), cm = std::max(-c, 0.0);
    return P.scallop_distal * cp * cp + P.scallop_mesial * cm * cm + P.scallop_bl * (std::sin(p) + 1) / 2;
  };
  auto lean_of = [&](double p) {
    if (P.undercut <= 0) return P.alpha;
    constexpr double half = 50.0 * kPi / 180.0;
    const double d = wrap(p);  // distal wall faces +x (φ = 0)
    if (std::abs(d) >= half) return P.alpha;
    const double c = std::cos(kPi * d / (2 * half));
    return P.alpha - (P.alpha + P.undercut) * c * c;
  };
  auto rim_height = [&](double p) {
    double z = P.zr0;
    for (const auto& b : P.rim_bumps) z += b[1] * std::exp(P.rim_kappa * (std::cos(p - b[0]) - 1));
    return z;
  };
  auto anatomy = [&](const Vec2<double>& q) {
    double a = 0;
    for (const auto& b : P.bumps) {
      const double dx = (q.x() - b.q.x()) / b.sx, dy = (q.y() - b.q.y()) / b.sy;
      a += b.height * std::exp(-0.5 * (dx * dx + dy * dy));
    }
    return a;
  };

  // Anterior: the top rim curve T (a thin stadium) and the incisal edge heights E(x).
  SupportCurve Tc;
  auto edge = [&](double x) {
    const double u = x - Tc.cx;
    return P.edge_peak - P.edge_curv * u * u - P.edge_cone * (std::sqrt(u * u + 0.25) - 0.5);
  };
  const auto wall_top = [&](double p, double zr, double lean, double& z_wt, double& d_wt) {
    const double zf = z_fl_of(p);
    z_wt = zf + P.wall_fraction * (zr - zf);
    d_wt = P.shoulder + (z_wt - zf) * std::tan(lean);
  };
  if (!posterior) {
    Tc.rho = P.t_half;
    Tc.eps = P.t_eps;
    Tc.cy = P.t_y;
    // Proximal ends of T so that the incline continues the wall at the convergence lean (λ = α).
    double hT[2] = {0, 0};
    for (int it = 0; it < 20; ++it) {
      for (int side = 0; side < 2; ++side) {
        const double p = side == 0 ? 0.0 : kPi;
        const double xs = side == 0 ? 1.0 : -1.0;
        const double zr = edge(xs * hT[side]);
        double z_wt, d_wt;
        wall_top(p, zr, P.alpha, z_wt, d_wt);  // nominal lean: an undercut must not move the incisal edge
        const double dz = zr - P.r_ridge - z_wt;
        const double lam = P.alpha + kProximalIncline;
        hT[side] = M.h(p) - d_wt - (P.r_ridge + dz * std::sin(lam)) / std::cos(lam);
      }
      Tc.cx = (hT[0] - hT[1]) / 2;
      Tc.sx = std::max(0.1, ((hT[0] + hT[1]) / 2 - Tc.rho) / std::sqrt(1 + Tc.eps * Tc.eps));
      hT[0] = Tc.h(0);
      hT[1] = Tc.h(kPi);
    }
  }

  // Anterior: rim points T_j at the same arc-length fraction of T as column j has on the margin (so the
  // thin rim is sampled evenly, not bunched at its ends as a normal-angle correspondence would).
  std::vector<double> t_phi(static_cast<std::size_t>(N), 0.0);
  if (!posterior) {
    std::vector<double> tc(table + 1, 0.0);
    for (int i = 0; i < table; ++i) {
      const double pa = phi0 + 2 * kPi * i / table, pb = phi0 + 2 * kPi * (i + 1) / table;
      tc[static_cast<std::size_t>(i) + 1] =
          tc[static_cast<std::size_t>(i)] + (Tc.radius(pa) + 4 * Tc.radius((pa + pb) / 2) + Tc.radius(pb)) / 6 * (pb - pa);
    }
    std::size_t i = 0;
    for (int j = 0; j < N; ++j) {
      const double target = tc.back() * j / N;
      while (i + 1 < tc.size() - 1 && tc[i + 1] < target) ++i;
      const double f = (target - tc[i]) / (tc[i + 1] - tc[i]);
      // Arc-length correspondence, but never more than kMaxTwist away from the normal-angle one: the
      // incisal plane is ruled between the wall top and the ridge, and its rulings must not twist so much
      // that a face turns downwards.
      const double ta = phi0 + 2 * kPi * (static_cast<double>(i) + f) / table;
      const double pj = phi[static_cast<std::size_t>(j)];
      // Near the proximal ends (φ ≈ 0, π) the incisal plane is nearly as steep as the wall, so no twist.
      const double sp = std::sin(pj);
      const double max_twist = (kTwistEnds + (kTwistSides - kTwistEnds) * sp * sp) * kPi / 180.0;
      t_phi[static_cast<std::size_t>(j)] = pj + std::clamp(ta - pj, -max_twist, max_twist);
    }
  }

  std::vector<Col> cols(static_cast<std::size_t>(N));
  double lean_min = 1e9, lambda_min = 1e9, wall_len_max = 0, incline_max = 0, z_fl_min = 1e9, z_fl_max = -1e9;
  for (int j = 0; j < N; ++j) {
    Col& c = cols[static_cast<std::size_t>(j)];
    c.phi = phi[static_cast<std::size_t>(j)];
    c.h = M.h(c.phi);
    c.R = M.radius(c.phi);
    c.n = Vec2<double>(std::cos(c.phi), std::sin(c.phi));
    c.z_fl = z_fl_of(c.phi);
    c.lean = lean_of(c.phi);
    lean_min = std::min(lean_min, c.lean);
    z_fl_min = std::min(z_fl_min, c.z_fl);
    z_fl_max = std::max(z_fl_max, c.z_fl);
    if (posterior) {
      c.r = P.r_la;
      c.zr = rim_height(c.phi);
      c.z_wt = c.zr - c.r * (1 - std::sin(c.lean));
      c.d_wt = P.shoulder + (c.z_wt - c.z_fl) * std::tan(c.lean);
      c.d_c = c.d_wt + c.r * std::cos(c.lean);
      c.z_c = c.z_wt - c.r * std::sin(c.lean);
      if (c.z_wt < c.z_fl + 0.5) throw InputError("phantom: axial wall too short for this kind and options");
      if (c.d_c > 0.9 * c.R || c.d_c < 0)
        throw InputError("phantom: shoulder width and convergence too large for this kind (the axial walls would fold)");
      wall_len_max = std::max(wall_len_max, (c.z_wt - c.z_fl) / std::cos(c.lean));
    } else {
      c.r = P.r_ridge;
      const double tp = t_phi[static_cast<std::size_t>(j)];
      c.T = Tc.point(tp);
      c.nT = Vec2<double>(std::cos(tp), std::sin(tp));
      c.zr = edge(c.T.x()) + P.edge_bevel * (c.T.y() - Tc.cy);
      wall_top(c.phi, c.zr, c.lean, c.z_wt, c.d_wt);
      if (c.d_wt > 0.9 * c.R || c.d_wt < 0)
        throw InputError("phantom: shoulder width and convergence too large for this kind (the axial walls would fold)");
      c.W = M.point(c.phi, c.d_wt);
      const double dd = (c.W - c.T).dot(c.nT), dz = (c.zr - c.r) - c.z_wt;
      const double D = std::hypot(dd, dz);
      if (!(D > c.r * 1.05)) throw InputError("phantom: incisal geometry degenerate for these options");
      c.lambda = std::acos(c.r / D) - std::atan2(dz, dd);
      c.A = c.T + c.r * std::cos(c.lambda) * c.nT;
      c.z_A = c.zr - c.r + c.r * std::sin(c.lambda);
      lambda_min = std::min(lambda_min, c.lambda);
      wall_len_max = std::max(wall_len_max, (c.z_wt - c.z_fl) / std::cos(c.lean));
      const Vec3<double> Wd(c.W.x(), c.W.y(), c.z_wt), Ad(c.A.x(), c.A.y(), c.z_A);
      incline_max = std::max(incline_max, (Ad - Wd).norm());
    }
  }

  auto at = [](const Vec2<double>& q, double z) { return Vec3<double>(q.x(), q.y(), z); };
  auto ring_of = [&](auto&& fn) {
    std::vector<Vec3<double>> r(static_cast<std::size_t>(N));
    for (int j = 0; j < N; ++j) r[static_cast<std::size_t>(j)] = fn(cols[static_cast<std::size_t>(j)]);
    return r;
  };

  // Row counts shared by prepared and unprepared.
  const int n_sh = P.shoulder > 0 ? std::max(1, static_cast<int>(std::ceil(P.shoulder / h))) : 0;
  const int n_w = std::max(2, static_cast<int>(std::ceil(wall_len_max / h)));

  // Profile rows of the prepared tooth (full rings) with the region label of the strip below each.
  std::vector<std::vector<Vec3<double>>> prows;
  std::vector<std::uint8_t> plabel;  // label of the strip from row k-1 to row k
  std::vector<std::vector<Vec3<double>>> urows_mid;  // unprepared rows above the margin, up to the rim
  int edge_row = -1;
  prows.push_back(ring_of([&](const Col& c) { return at(M.point(c.phi, 0), c.z_fl); }));
  plabel.push_back(0);
  for (int i = 1; i <= n_sh; ++i) {
    const double d = P.shoulder * i / n_sh;
    prows.push_back(ring_of([&](const Col& c) { return at(M.point(c.phi, d), c.z_fl); }));
    plabel.push_back(static_cast<std::uint8_t>(0));
  }
  // Unprepared crown over the wall rows: bulge to a height of contour, then the axial reduction at the top.
  const double bnorm = [] {
    double mx = 0;
    for (int i = 0; i <= 1000; ++i) {
      const double t = i / 1000.0;
      mx = std::max(mx, std::sin(kPi * t) * std::exp(-0.8 * t));
    }
    return mx;
  }();
  auto bulge = [&](const Col& c) {
    const double s = std::sin(c.phi);
    const double sp = std::max(s, 0.0), sm = std::max(-s, 0.0);
    return P.bulge_prox + (P.bulge_buccal - P.bulge_prox) * sp * sp + (P.bulge_lingual - P.bulge_prox) * sm * sm;
  };
  for (int i = 1; i <= n_w; ++i) {
    const double t = static_cast<double>(i) / n_w;
    prows.push_back(ring_of([&](const Col& c) {
      const double z = c.z_fl + t * (c.z_wt - c.z_fl);
      return at(M.point(c.phi, P.shoulder + (z - c.z_fl) * std::tan(c.lean)), z);
    }));
    plabel.push_back(static_cast<std::uint8_t>(1));
    urows_mid.push_back(ring_of([&](const Col& c) {
      const double z = c.z_fl + t * (c.z_wt - c.z_fl);
      const double kap = c.d_wt - P.red_ax;
      const double B = std::sin(kPi * t) * std::exp(-0.8 * t) / bnorm;
      return at(M.point(c.phi, -bulge(c) * B + kap * t * t), z);
    }));
  }

  // Rim curve (XY) and heights, for the cap.
  std::vector<Vec2<double>> rim(static_cast<std::size_t>(N));
  std::vector<double> rim_z(static_cast<std::size_t>(N));
  Vec2<double> centre = Vec2<double>::Zero();
  double Z0 = 0;
  if (posterior) {
    const int n_a1 = std::max(1, static_cast<int>(std::ceil(P.r_la * (kPi / 4 - lean_min) / h)));
    const int n_a2 = std::max(1, static_cast<int>(std::ceil(P.r_la * (kPi / 4) / h)));
    for (int part = 0; part < 2; ++part) {
      const int n = part == 0 ? n_a1 : n_a2;
      for (int i = 1; i <= n; ++i) {
        auto psi_of = [&](const Col& c) {
          return part == 0 ? c.lean + (kPi / 4 - c.lean) * i / n : kPi / 4 + (kPi / 4) * i / n;
        };
        prows.push_back(ring_of([&](const Col& c) {
          const double psi = psi_of(c);
          return at(M.point(c.phi, c.d_c - c.r * std::cos(psi)), c.z_c + c.r * std::sin(psi));
        }));
        plabel.push_back(static_cast<std::uint8_t>(3));
        if (part == 0 && i == n) edge_row = static_cast<int>(prows.size()) - 1;
        urows_mid.push_back(ring_of([&](const Col& c) {
          const double psi = psi_of(c);
          const double del = P.red_ax + (P.red_occ - P.red_ax) * (psi - c.lean) / (kPi / 2 - c.lean);
          const double d = c.d_c - c.r * std::cos(psi) - del * std::cos(psi);
          const double z = c.z_c + c.r * std::sin(psi) + del * std::sin(psi);
          return at(M.point(c.phi, d), z);
        }));
      }
    }
    for (int j = 0; j < N; ++j) {
      const Col& c = cols[static_cast<std::size_t>(j)];
      rim[static_cast<std::size_t>(j)] = M.point(c.phi, c.d_c);
      rim_z[static_cast<std::size_t>(j)] = c.zr;
    }
    Z0 = P.zr0 + P.z0_rel;
  } else {
    const int n_inc = std::max(2, static_cast<int>(std::ceil(incline_max / h)));
    for (int i = 1; i <= n_inc; ++i) {
      const double tau = static_cast<double>(i) / n_inc;
      prows.push_back(ring_of([&](const Col& c) {
        return at((1 - tau) * c.W + tau * c.A, (1 - tau) * c.z_wt + tau * c.z_A);
      }));
      plabel.push_back(static_cast<std::uint8_t>(2));
      urows_mid.push_back(ring_of([&](const Col& c) {
        const Vec2<double> q = (1 - tau) * c.W + tau * c.A;
        const double z = (1 - tau) * c.z_wt + tau * c.z_A;
        const Vec2<double> nn = ((1 - tau) * c.n + tau * c.nT).normalized();
        return at(q + P.red_ax * std::cos(c.lambda) * nn, z + P.red_ax * std::sin(c.lambda));
      }));
    }
    const int n_arc = std::max(2, static_cast<int>(std::ceil(P.r_ridge * (kPi / 2 - lambda_min) / h)));
    for (int i = 1; i <= n_arc; ++i) {
      auto psi_of = [&](const Col& c) { return c.lambda + (kPi / 2 - c.lambda) * i / n_arc; };
      prows.push_back(ring_of([&](const Col& c) {
        const double psi = psi_of(c);
        return at(c.T + c.r * std::cos(psi) * c.nT, c.zr - c.r + c.r * std::sin(psi));
      }));
      plabel.push_back(static_cast<std::uint8_t>(3));
      urows_mid.push_back(ring_of([&](const Col& c) {
        const double psi = psi_of(c);
        const double f = (psi - c.lambda) / (kPi / 2 - c.lambda);
        const double dh = P.red_ax + (P.red_h_top - P.red_ax) * f;
        const double dv = P.red_ax + (P.red_occ - P.red_ax) * f;
        return at(c.T + (c.r + dh) * std::cos(psi) * c.nT, c.zr - c.r + (c.r + dv) * std::sin(psi));
      }));
    }
    for (int j = 0; j < N; ++j) {
      const Col& c = cols[static_cast<std::size_t>(j)];
      rim[static_cast<std::size_t>(j)] = c.T;
      rim_z[static_cast<std::size_t>(j)] = c.zr;
    }
    centre = Vec2<double>(Tc.cx, Tc.cy);
    Z0 = edge(Tc.cx);
  }

  // --- Cap rings (s from 1 at the rim to 0 at the pole), decimated by powers of two. Posterior only: the
  // thin incisal edge of anterior teeth is closed by a zigzag across the rim (no slivers). ---
  double rim_perim = 0, rim_radius = 0;
  for (int j = 0; j < N; ++j) {
    rim_perim += (rim[static_cast<std::size_t>((j + 1) % N)] - rim[static_cast<std::size_t>(j)]).norm();
    rim_radius = std::max(rim_radius, (rim[static_cast<std::size_t>(j)] - centre).norm());
  }
  const int n_c = posterior ? std::max(2, static_cast<int>(std::ceil(rim_radius / h))) : 0;
  auto cap_z = [&](std::size_t j, double s, const Vec2<double>& q) {
    const double V = smoothstep3(s);
    return (1 - V) * Z0 + V * rim_z[j] + cap_window(s) * anatomy(q);
  };
  struct CapRing { std::vector<Vec3<double>> pts; };
  std::vector<CapRing> cap;
  for (int k = 1; k < n_c; ++k) {
    const double s = 1.0 - static_cast<double>(k) / n_c;
    const int cnt = ring_count(s * rim_perim);
    const int stride = N / cnt;
    CapRing r;
    for (int j = 0; j < N; j += stride) {
      const Vec2<double> q = centre + s * (rim[static_cast<std::size_t>(j)] - centre);
      r.pts.push_back(at(q, cap_z(static_cast<std::size_t>(j), s, q)));
    }
    cap.push_back(std::move(r));
  }
  const Vec3<double> pole = at(centre, cap_z(0, 0.0, centre));
  std::size_t rim_hi = 0;  // anterior: the rim vertex at the +x end, where the zigzag starts
  for (int j = 0; j < N; ++j)
    if (rim[static_cast<std::size_t>(j)].x() > rim[rim_hi].x()) rim_hi = static_cast<std::size_t>(j);

  // --- Origin of T (paper's rule) in the construction frame. ---
  const auto& mring = prows.front();
  double zmin = 1e300;
  for (const auto& p : mring) zmin = std::min(zmin, p.z());
  Vec2<double> o = Vec2<double>::Zero();
  if (posterior) {
    double A2 = 0, cx = 0, cy = 0;
    for (int j = 0; j < N; ++j) {
      const auto& a = mring[static_cast<std::size_t>(j)];
      const auto& b = mring[static_cast<std::size_t>((j + 1) % N)];
      const double cr = a.x() * b.y() - b.x() * a.y();
      A2 += cr;
      cx += (a.x() + b.x()) * cr;
      cy += (a.y() + b.y()) * cr;
    }
    o = Vec2<double>(cx / (3 * A2), cy / (3 * A2));
  } else {
    // The highest vertex of the prepared tooth (on the incisal rim: everything else is below the rim).
    double zt = -1e300;
    for (const auto& p : prows.back())
      if (p.z() > zt) { zt = p.z(); o = p.head<2>(); }
  }
  const Vec3<double> origin(o.x(), o.y(), zmin);

  ToothMeshes out;
  out.origin_C = origin;
  auto shift = [&](std::vector<Vec3<double>> r) {
    for (auto& p : r) p -= origin;
    return r;
  };

  // --- Prepared mesh. ---
  {
    GridBuilder g;
    std::vector<int> prev = g.add_ring(shift(prows[0]));
    out.margin_vertices = prev;
    for (std::size_t k = 1; k < prows.size(); ++k) {
      const std::vector<int> cur = g.add_ring(shift(prows[k]));
      g.strip(prev, cur, plabel[k]);
      if (static_cast<int>(k) == edge_row) out.edge_vertices = cur;
      prev = cur;
    }
    for (const auto& r : cap) {
      const std::vector<int> cur = g.add_ring(shift(r.pts));
      g.strip(prev, cur, 4);
      prev = cur;
    }
    if (posterior) g.strip(prev, g.add_ring({pole - origin}), 4);
    else g.zipper(prev, rim_hi, 4);
    out.prepared = g.mesh();
    out.prepared_labels = g.labels();
  }

  // --- Unprepared mesh: bottom cap, root, margin (shared with prepared), crown, occlusal cap. ---
  {
    GridBuilder g;
    std::vector<int> prev;
    if (roots && roots->count > 0) {
      prev = g.add_ring(shift(prows[0]));  // the finishing line, bit-identical
      std::vector<double> phis, zfl;
      for (const Col& c : cols) phis.push_back(c.phi), zfl.push_back(c.z_fl);
      const auto margin_point = [&](int j, double d) { return M.point(cols[static_cast<std::size_t>(j)].phi, d); };
      const RootsBuilt rb = build_roots(g, prev, phis, margin_point, zfl, z_fl_min, origin, h, *roots);
      for (const auto& a : rb.apex) out.root_apex.push_back(a - origin);
    } else {
      const double z_bot = z_fl_min - P.root_length;
      const auto bottom_ring = ring_of([&](const Col& c) { return at(M.point(c.phi, P.root_inset), z_bot); });
      Vec2<double> bc = Vec2<double>::Zero();
      double bperim = 0, brad = 0;
      for (int j = 0; j < N; ++j) {
        bperim += (bottom_ring[static_cast<std::size_t>((j + 1) % N)] - bottom_ring[static_cast<std::size_t>(j)]).norm();
        brad = std::max(brad, bottom_ring[static_cast<std::size_t>(j)].head<2>().norm());
      }
      const int n_b = std::max(2, static_cast<int>(std::ceil(brad / h)));
      prev = g.add_ring({shift({at(bc, z_bot)})});
      for (int k = 1; k < n_b; ++k) {
        const double s = static_cast<double>(k) / n_b;
        const int stride = N / ring_count(s * bperim);
        std::vector<Vec3<double>> r;
        for (int j = 0; j < N; j += stride) r.push_back(at(s * bottom_ring[static_cast<std::size_t>(j)].head<2>(), z_bot));
        const std::vector<int> cur = g.add_ring(shift(r));
        g.strip(prev, cur, 0);
        prev = cur;
      }
      {
        const std::vector<int> cur = g.add_ring(shift(bottom_ring));
        g.strip(prev, cur, 0);
        prev = cur;
      }
      const int n_r = std::max(2, static_cast<int>(std::ceil((z_fl_max - z_bot) / h)));
      for (int i = 1; i < n_r; ++i) {
        const double t = static_cast<double>(i) / n_r;
        const std::vector<int> cur = g.add_ring(shift(ring_of([&](const Col& c) {
          return at(M.point(c.phi, P.root_inset * (1 - t)), z_bot + t * (c.z_fl - z_bot));
        })));
        g.strip(prev, cur, 0);
        prev = cur;
      }
      {
        const std::vector<int> cur = g.add_ring(shift(prows[0]));  // the finishing line, bit-identical
        g.strip(prev, cur, 0);
        prev = cur;
      }
    }
    for (const auto& row : urows_mid) {
      const std::vector<int> cur = g.add_ring(shift(row));
      g.strip(prev, cur, 0);
      prev = cur;
    }
    const Vec3<double> up(0, 0, P.red_occ);
    {
      // The rim row itself is the last of urows_mid; the cap rings follow, lifted by the occlusal reduction.
      for (const auto& r : cap) {
        std::vector<Vec3<double>> pts = r.pts;
        for (auto& p : pts) p += up;
        const std::vector<int> cur = g.add_ring(shift(pts));
        g.strip(prev, cur, 0);
        prev = cur;
      }
      if (posterior) g.strip(prev, g.add_ring({pole + up - origin}), 0);
      else g.zipper(prev, rim_hi, 0);
    }
    out.unprepared = g.mesh();
  }

  // --- Gingiva band: below the finishing line, outside the root, narrower interproximally. ---
  if (want_gingiva) {
    GridBuilder g;
    const int n_g = std::max(2, static_cast<int>(std::ceil(2.0 / h)));
    std::vector<int> prev;
    for (int i = 0; i <= n_g; ++i) {
      const double t = 1.0 - static_cast<double>(i) / n_g;  // 1 at the bottom edge, 0 at the top edge
      const std::vector<int> cur = g.add_ring(shift(ring_of([&](const Col& c) {
        const double cphi = std::cos(c.phi);
        const double k = 1 - 0.8 * cphi * cphi;
        return at(M.point(c.phi, -(0.6 + 1.0 * t) * k), c.z_fl - 0.3 - 2.0 * t);
      })));
      if (i > 0) g.strip(prev, cur, 0);
      prev = cur;
    }
    out.gingiva = g.mesh();
  }
  return out;
}

}  // namespace toothprep::phantom::detail
