// Tests of planning/prefinishing.hpp and its private clearance helper planning/detail/polar_envelope.hpp:
// the penetrations of pre-finishing points equal an overlap query at every point (the push and the
// envelope only spare queries, they never change a result), and the envelope's "clear" is a proof
// (brute-force oracle).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <string>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/contact/push_cutter.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning/detail/polar_envelope.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/planning/prefinishing.hpp"

namespace {

using namespace toothprep;

struct Case {
  phantom::PhantomCase pc;
  Isometry3<double> X_TS;
  double stock_top = 0;
};

Case make_case(ToothKind kind, double resolution_mm, bool tilted_tight) {
  phantom::PhantomOptions po;
  po.kind = kind;
  po.resolution_mm = resolution_mm;
  if (tilted_tight) {
    po.tilt_deg = 8;
    po.interproximal_gap_mm = 0.1;
  }
  Case c{phantom::make_phantom(po), Isometry3<double>::Identity(), 0};
  c.X_TS = c.pc.X_ST.inverse();
  c.stock_top = -1e300;
  for (Eigen::Index i = 0; i < c.pc.unprepared.V.rows(); ++i)
    c.stock_top = std::max(c.stock_top, (c.X_TS * Eigen::Vector3d(c.pc.unprepared.V.row(i).transpose())).z());
  return c;
}

std::string name(ToothKind k, bool envelope) {
  return std::string(to_string(k)) + (envelope ? " with the envelope" : " without the envelope");
}

// Oracle: the overlap depth at every planned pre-finishing point must be ≤ the tolerance where no
// penetration is recorded and equal the recorded one where it is; the overlap queries are far fewer
// than the points, and with the envelope most points need no query at all.
TEST(Prefinishing, PenetrationsMatchTheOverlapAtEveryPoint) {
  for (const ToothKind kind : {ToothKind::molar, ToothKind::incisor}) {
    const Case c = make_case(kind, 0.3, true);
    const ContactMesh<double> cm(c.pc.prepared, c.X_TS);
    const FlatEndCutter<double> cutter(0.5, 4.0);
    RaySetOptions<double> ro;
    ro.num_directions = 180;
    const auto rs = make_ray_set(planning::detail::to_frame(c.pc.finishing_line_S, c.X_TS), 0.5, ro);
    ASSERT_TRUE(rs.ok) << rs.reason;
    double rxy = 0;
    for (const auto& f : cm.faces())
      for (const auto* v : {&f.a, &f.b, &f.c}) rxy = std::max(rxy, v->head<2>().norm());
    const double r_out = rxy + 1.5;
    const planning::detail::PolarEnvelope<double> env(c.pc.prepared, c.X_TS, rs.centre, 4.0);
    for (const bool use_envelope : {false, true}) {
      std::atomic<int> n_push{0}, n_overlap{0}, n_clear{0};
      auto push = [&](const Vec2<double>& from, const Vec2<double>& to, double z) -> std::optional<double> {
        ++n_push;
        const auto k = push_cutter(cutter, cm, from, to, z);
        return k ? std::optional<double>(k->lambda) : std::nullopt;
      };
      auto overlap = [&](const Vec3<double>& cl) {
        ++n_overlap;
        return cutter_overlap_depth(cutter, cm, cl);
      };
      auto clear = [&](const Vec3<double>& cl) {
        const bool y = use_envelope && env.disc_clear(Vec2<double>(cl.head<2>()), cl.z(), 0.5);
        n_clear += y;
        return y;
      };
      PrefinishingOptions<double> pro;
      pro.threads = 2;
      const auto pre = plan_prefinishing(kind, rs, c.stock_top, r_out, push, overlap, clear, pro);
      ASSERT_TRUE(pre.ok) << pre.reason;
      std::size_t n = 0, bad = 0;
      for (const auto& run : pre.runs)
        for (const auto& q : run) {
          ++n;
          const double ov = cutter_overlap_depth(cutter, cm, q.p);
          const bool ok = q.penetration_mm > 0 ? ov == q.penetration_mm : ov <= pro.protection_tolerance_mm;
          if (!ok && bad++ < 5)
            ADD_FAILURE() << name(kind, use_envelope) << ": pre-finishing point at " << q.p.transpose() << " overlap " << ov
                          << ", recorded " << q.penetration_mm;
        }
      EXPECT_GT(n, 500u) << name(kind, use_envelope);
      EXPECT_EQ(bad, 0u) << name(kind, use_envelope);
      EXPECT_LT(std::size_t(n_overlap.load()), n / 2) << name(kind, use_envelope);
      if (use_envelope) {
        EXPECT_GT(std::size_t(n_clear.load()), n / 2) << name(kind, use_envelope);
      }
      // The same plan with and without the envelope.
      const auto plain = plan_prefinishing(kind, rs, c.stock_top, r_out, push, overlap, pro);
      ASSERT_EQ(plain.runs.size(), pre.runs.size());
      for (std::size_t i = 0; i < pre.runs.size(); ++i) {
        ASSERT_EQ(plain.runs[i].size(), pre.runs[i].size());
        for (std::size_t k = 0; k < pre.runs[i].size(); ++k) {
          EXPECT_EQ(plain.runs[i][k].p, pre.runs[i][k].p);
          EXPECT_EQ(plain.runs[i][k].penetration_mm, pre.runs[i][k].penetration_mm);
        }
      }
    }
  }
}

// The envelope's "clear" is a proof: wherever it says a disc of radius r at (p, z) holds no design
// over [z, z + window], a flat cylinder of that radius and length placed there overlaps nothing
// (brute force over all faces, via the overlap query). And it is useful: it clears most discs well
// outside the tooth and none that hold part of it.
TEST(Prefinishing, PolarEnvelopeClearIsAProof) {
  const Case c = make_case(ToothKind::molar, 0.25, false);
  const ContactMesh<double> cm(c.pc.prepared, c.X_TS);
  const double window = 4.0;
  for (const Vec2<double>& pole : {Vec2<double>(0, 0), Vec2<double>(0.4, -0.3)}) {
    const planning::detail::PolarEnvelope<double> env(c.pc.prepared, c.X_TS, pole, window, 512, 0.1);
    ASSERT_TRUE(env.built());
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    int cleared = 0, wrong = 0, far_total = 0, far_cleared = 0;
    for (int i = 0; i < 3000; ++i) {
      const double r = 0.2 + 0.6 * U(rng), th = 2 * M_PI * U(rng), rho = 8.0 * U(rng), z = -1.0 + 8.0 * U(rng);
      const Vec2<double> p = pole + rho * Vec2<double>(std::cos(th), std::sin(th));
      const bool clear = env.disc_clear(p, z, r);
      const FlatEndCutter<double> cyl(r, window);
      // Material at the tip's height itself is not counted by the overlap (h > tol): lower the probe.
      const double ov = cutter_overlap_depth(cyl, cm, Vec3<double>(p.x(), p.y(), z - 1e-6));
      if (clear) {
        ++cleared;
        if (ov > 0 && wrong++ < 5) ADD_FAILURE() << "clear disc overlaps by " << ov << " at " << p.transpose() << ", z " << z << ", r " << r;
      }
      if (rho - r > 6.5) {   // beyond the design's bounding circle (radius < 6 mm about either pole)
        ++far_total;
        far_cleared += clear;
      }
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(cleared, 300);
    EXPECT_GT(far_total, 50);
    EXPECT_EQ(far_cleared, far_total);
  }
  // Degenerate: a default envelope proves nothing; a disc reaching the pole is never clear.
  const planning::detail::PolarEnvelope<double> none;
  EXPECT_FALSE(none.built());
  EXPECT_FALSE(none.disc_clear(Vec2<double>(50, 0), 0.0, 0.5));
  const planning::detail::PolarEnvelope<double> env(c.pc.prepared, c.X_TS, Vec2<double>::Zero(), window);
  EXPECT_FALSE(env.disc_clear(Vec2<double>(0.3, 0), 1.0, 0.5));    // the disc holds the pole
  EXPECT_TRUE(env.disc_clear(Vec2<double>(0.3, 0), 100.0, 0.5));   // above the whole mesh
  EXPECT_TRUE(env.disc_clear(Vec2<double>(0.3, 0), -100.0, 0.5));  // the window ends below it
}

}  // namespace
