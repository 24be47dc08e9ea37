// Tests of phantom::make_phantom: topology, truth, gaps, tapers, undercuts, determinism, cheek.
#include "toothprep/phantom/make_phantom.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>

#include "phantom/phantom_test_util.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/phantom.hpp"

namespace {

using namespace toothprep;
using namespace toothprep::phantom;
using phantom_test::V3;

constexpr double kDeg = M_PI / 180;
const ToothKind kKinds[] = {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor};

struct CaseParam {
  ToothKind kind;
  double tilt_deg;
  std::uint64_t seed;
};

std::string name_of(const testing::TestParamInfo<CaseParam>& i) {
  return std::string(to_string(i.param.kind)) + "_tilt" + std::to_string(int(i.param.tilt_deg)) + "_seed" +
         std::to_string(i.param.seed);
}

// One case per parameter, generated once (coarse resolution keeps the suite fast).
const PhantomCase& cached(const CaseParam& p) {
  static std::map<std::tuple<int, int, std::uint64_t>, PhantomCase> cache;
  const auto key = std::make_tuple(int(p.kind), int(p.tilt_deg * 10), p.seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    std::mt19937_64 g(p.seed * 7919 + std::uint64_t(p.kind));
    PhantomOptions o;
    o.kind = p.kind;
    o.seed = p.seed;
    o.tilt_deg = p.tilt_deg;
    o.tilt_axis_deg = 90 - 30 * double(p.seed % 3);
    o.resolution_mm = 0.3;
    o.cheek = true;
    o.X_ST = phantom_test::random_placement(g);
    it = cache.emplace(key, make_phantom(o)).first;
  }
  return it->second;
}

class PhantomCaseTest : public testing::TestWithParam<CaseParam> {};

std::vector<CaseParam> all_params() {
  std::vector<CaseParam> v;
  for (ToothKind k : kKinds)
    for (double tilt : {0.0, 12.0}) v.push_back({k, tilt, tilt == 0 ? 3u : 11u});
  return v;
}

INSTANTIATE_TEST_SUITE_P(Kinds, PhantomCaseTest, testing::ValuesIn(all_params()), name_of);

// The prepared tooth is one open, manifold, consistently oriented sheet whose only boundary is the
// finishing line, traversed counter-clockwise seen from +z of T; its normals point outwards.
TEST_P(PhantomCaseTest, PreparedIsOpenManifoldWithTheFinishingLineAsOnlyBoundary) {
  const PhantomCase& pc = cached(GetParam());
  const Topology t = build_topology(pc.prepared);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_TRUE(t.open_boundary_edges.empty());
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.non_manifold_vertices.empty());
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_EQ(t.num_components, 1);
  ASSERT_EQ(pc.prepared_face_region.size(), std::size_t(pc.prepared.F.rows()));

  // Same vertices, same cyclic order, bit-identical coordinates.
  const auto& loop = t.boundary_loops[0];
  const Eigen::Index n = pc.finishing_line_S.rows();
  ASSERT_EQ(Eigen::Index(loop.size()), n);
  Eigen::Index start = -1;
  for (Eigen::Index i = 0; i < n; ++i)
    if (pc.finishing_line_S.row(i) == pc.prepared.V.row(loop[0])) start = i;
  ASSERT_GE(start, 0);
  for (Eigen::Index i = 0; i < n; ++i)
    ASSERT_TRUE(pc.finishing_line_S.row((start + i) % n) == pc.prepared.V.row(loop[std::size_t(i)])) << "at " << i;

  // CCW seen from +z of T: positive signed area of the XY projection in T.
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  double area2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const V3 a = X_TS * V3(pc.finishing_line_S.row(i).transpose()), b = X_TS * V3(pc.finishing_line_S.row((i + 1) % n).transpose());
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_GT(area2, 2 * 20.0);  // at least 20 mm² enclosed

  // Outward normals: prepared closed by a fan over the finishing line has positive volume.
  TriMesh<double> closed = pc.prepared;
  const Eigen::Index nv = closed.V.rows(), nf = closed.F.rows();
  closed.V.conservativeResize(nv + 1, 3);
  closed.V.row(nv) = pc.finishing_line_S.colwise().mean();
  closed.F.conservativeResize(nf + n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    closed.F.row(nf + i) << int(nv), loop[std::size_t((i + 1) % n)], loop[std::size_t(i)];
  EXPECT_TRUE(build_topology(closed).closed());
  EXPECT_TRUE(build_topology(closed).orientation_consistent);
  EXPECT_GT(phantom_test::signed_volume(closed), 50.0);
}

// The unprepared tooth is closed, manifold, consistent, outward; it shares the finishing line's vertices
// exactly and contains the preparation (winding number 1 at points just inside the prepared surface).
TEST_P(PhantomCaseTest, UnpreparedIsClosedAndContainsThePreparation) {
  const PhantomCase& pc = cached(GetParam());
  const Topology t = build_topology(pc.unprepared);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.non_manifold_vertices.empty());
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_GT(phantom_test::signed_volume(pc.unprepared), 200.0);

  // Every finishing-line vertex is (bit-identically) a vertex of the unprepared mesh.
  std::set<std::array<double, 3>> uv;
  for (Eigen::Index i = 0; i < pc.unprepared.V.rows(); ++i)
    uv.insert({pc.unprepared.V(i, 0), pc.unprepared.V(i, 1), pc.unprepared.V(i, 2)});
  for (Eigen::Index i = 0; i < pc.finishing_line_S.rows(); ++i)
    EXPECT_TRUE(uv.count({pc.finishing_line_S(i, 0), pc.finishing_line_S(i, 1), pc.finishing_line_S(i, 2)})) << i;

  // Points on the prepared surface (face centroids, away from the finishing line) are inside.
  const auto fg = face_geometry(pc.prepared);
  int tested = 0;
  for (Eigen::Index f = 0; f < pc.prepared.F.rows(); f += 37) {
    if (pc.prepared_face_region[std::size_t(f)] == PreparedRegion::shoulder) continue;
    const V3 c = (phantom_test::vtx(pc.prepared, int(f), 0) + phantom_test::vtx(pc.prepared, int(f), 1) +
                  phantom_test::vtx(pc.prepared, int(f), 2)) / 3;
    const double w = phantom_test::winding_number(c, pc.unprepared);
    EXPECT_NEAR(w, 1.0, 1e-6) << "prepared face " << f;
    ++tested;
  }
  EXPECT_GT(tested, 80);
}

// Origin rule, axes, and the truth directions.
TEST_P(PhantomCaseTest, ToothFrameFollowsThePapersOriginRule) {
  const PhantomCase& pc = cached(GetParam());
  EXPECT_TRUE(pc.X_ST.isApprox(pc.options.X_ST, 1e-15));
  EXPECT_NEAR((pc.insertion_axis_S - pc.X_ST.linear().col(2)).norm(), 0, 1e-15);
  EXPECT_NEAR((pc.outward_S - pc.X_ST.linear().col(1)).norm(), 0, 1e-15);
  EXPECT_NEAR(pc.insertion_axis_S.dot(pc.outward_S), 0, 1e-12);
  // The tilt is the angle between the tooth's insertion axis and the arch frame's z (the neighbours' axis),
  // about an axis in T's XY plane at tilt_axis_deg.
  const double tilt = std::acos(std::clamp(pc.insertion_axis_S.dot(pc.X_SA.linear().col(2)), -1.0, 1.0)) / kDeg;
  EXPECT_NEAR(tilt, pc.options.tilt_deg, 1e-5);  // acos is ill-conditioned near 0
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(pc.X_SA.linear().transpose() * pc.X_ST.linear()));
  if (pc.options.tilt_deg > 0) {
    const V3 axis_T = pc.X_ST.linear().transpose() * (pc.X_SA.linear() * aa.axis());
    EXPECT_NEAR(axis_T.z(), 0, 1e-9);
    EXPECT_NEAR(std::atan2(axis_T.y(), axis_T.x()) / kDeg, pc.options.tilt_axis_deg, 1e-6);
  }
  const TriMesh<double> prep_T = phantom_test::to_frame(pc.prepared, pc.X_ST);
  const MatX3<double> fl_T = (pc.X_ST.inverse() * pc.finishing_line_S.transpose()).transpose();
  EXPECT_NEAR(fl_T.col(2).minCoeff(), 0, 1e-9);
  if (is_posterior(pc.options.kind)) {
    double A2 = 0, cx = 0, cy = 0;
    const Eigen::Index n = fl_T.rows();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index j = (i + 1) % n;
      const double cr = fl_T(i, 0) * fl_T(j, 1) - fl_T(j, 0) * fl_T(i, 1);
      A2 += cr;
      cx += (fl_T(i, 0) + fl_T(j, 0)) * cr;
      cy += (fl_T(i, 1) + fl_T(j, 1)) * cr;
    }
    EXPECT_NEAR(cx / (3 * A2), 0, 1e-9);
    EXPECT_NEAR(cy / (3 * A2), 0, 1e-9);
  } else {
    Eigen::Index top = 0;
    prep_T.V.col(2).maxCoeff(&top);
    EXPECT_NEAR(prep_T.V(top, 0), 0, 1e-9);
    EXPECT_NEAR(prep_T.V(top, 1), 0, 1e-9);
    int ties = 0;
    for (Eigen::Index i = 0; i < prep_T.V.rows(); ++i) ties += prep_T.V(i, 2) >= prep_T.V(top, 2) - 1e-9;
    EXPECT_EQ(ties, 1) << "the highest vertex must be unique";
  }
  // Tooth-sized in millimetres.
  const V3 ext = prep_T.V.colwise().maxCoeff() - prep_T.V.colwise().minCoeff();
  EXPECT_GT(ext.x(), 6.0);
  EXPECT_LT(ext.x(), 12.0);
  EXPECT_GT(ext.z(), 4.0);
  EXPECT_LT(ext.z(), 10.0);
}

// Axial walls lean inwards by convergence/2 (measured from face normals in T); no face faces downwards.
TEST_P(PhantomCaseTest, AxialWallsHaveTheRequestedConvergenceAndNoUndercut) {
  const PhantomCase& pc = cached(GetParam());
  const TriMesh<double> prep_T = phantom_test::to_frame(pc.prepared, pc.X_ST);
  const auto fg = face_geometry(prep_T);
  const double half = pc.options.convergence_deg / 2;
  double sum = 0, wsum = 0, lo = 90, hi = -90;
  for (Eigen::Index f = 0; f < fg.N.rows(); ++f) {
    EXPECT_GT(fg.N(f, 2), 0.0) << "face " << f << " faces downwards";
    if (pc.prepared_face_region[std::size_t(f)] != PreparedRegion::axial_wall) continue;
    const double lean = std::atan2(fg.N(f, 2), fg.N.row(f).head<2>().norm()) / kDeg;
    sum += lean * fg.A(f);
    wsum += fg.A(f);
    lo = std::min(lo, lean);
    hi = std::max(hi, lean);
  }
  EXPECT_GT(wsum, 40.0);  // mm² of axial wall
  EXPECT_NEAR(sum / wsum, half, 0.05);
  EXPECT_GT(lo, half - 0.5);
  EXPECT_LT(hi, half + 0.1);
  EXPECT_EQ(pc.undercut_area_mm2, 0.0);
}

// Neighbours sit at the requested gap (independent brute-force distance) on both sides along x of A.
TEST_P(PhantomCaseTest, NeighboursAtTheRequestedGap) {
  const PhantomCase& pc = cached(GetParam());
  ASSERT_EQ(pc.neighbours.size(), 2u);
  for (int s = 0; s < 2; ++s) {
    const auto& nb = pc.neighbours[std::size_t(s)];
    const Topology t = build_topology(nb);
    EXPECT_TRUE(t.closed());
    EXPECT_TRUE(t.orientation_consistent);
    EXPECT_GT(phantom_test::signed_volume(nb), 100.0);
    EXPECT_NEAR(pc.neighbour_gap_mm[std::size_t(s)], pc.options.interproximal_gap_mm, 1e-6);
    const double gap = phantom_test::mesh_gap(pc.unprepared, nb);
    EXPECT_NEAR(gap, pc.options.interproximal_gap_mm, 1e-3) << (s == 0 ? "mesial" : "distal");
    // Mesial at −x of A, distal at +x; and not interpenetrating (a neighbour vertex is outside).
    const V3 c_A = pc.X_SA.inverse() * V3(nb.V.colwise().mean().transpose());
    EXPECT_GT((s == 0 ? -1 : 1) * c_A.x(), 5.0);
    EXPECT_NEAR(phantom_test::winding_number(nb.V.row(0).transpose(), pc.unprepared), 0, 1e-6);
  }
}

// Gingiva is an open band below the finishing line that touches neither tooth nor neighbours.
TEST_P(PhantomCaseTest, GingivaBandAndScanComposition) {
  const PhantomCase& pc = cached(GetParam());
  ASSERT_TRUE(pc.gingiva.has_value());
  const Topology t = build_topology(*pc.gingiva);
  EXPECT_EQ(t.boundary_loops.size(), 2u);
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_GT(phantom_test::mesh_gap(*pc.gingiva, pc.unprepared), 0.1);
  for (const auto& nb : pc.neighbours) EXPECT_GT(phantom_test::mesh_gap(*pc.gingiva, nb), 0.05);
  // Below the finishing line in T.
  const TriMesh<double> g_T = phantom_test::to_frame(*pc.gingiva, pc.X_ST);
  const MatX3<double> fl_T = (pc.X_ST.inverse() * pc.finishing_line_S.transpose()).transpose();
  EXPECT_LT(g_T.V.col(2).maxCoeff(), fl_T.col(2).maxCoeff() - 0.29);

  // Scan = unprepared + neighbours + gingiva + cheek; target faces are the unprepared tooth.
  Eigen::Index nf = pc.unprepared.F.rows() + pc.gingiva->F.rows() + (pc.cheek ? pc.cheek->F.rows() : 0);
  for (const auto& nb : pc.neighbours) nf += nb.F.rows();
  EXPECT_EQ(pc.scan.F.rows(), nf);
  ASSERT_EQ(pc.scan_target_faces.size(), std::size_t(pc.unprepared.F.rows()));
  for (std::size_t i = 0; i < pc.scan_target_faces.size(); i += 97) {
    const int f = pc.scan_target_faces[i];
    for (int k = 0; k < 3; ++k)
      EXPECT_TRUE(pc.scan.V.row(pc.scan.F(f, k)) == pc.unprepared.V.row(pc.unprepared.F(Eigen::Index(i), k)));
  }
}

// Posterior: the occluso-axial edge is a closed row of prepared vertices where the surface normal is
// inclined about 45° to the insertion axis. Anterior: empty.
TEST_P(PhantomCaseTest, OcclusalAxialEdge) {
  const PhantomCase& pc = cached(GetParam());
  if (!is_posterior(pc.options.kind)) {
    EXPECT_EQ(pc.occlusal_axial_edge_S.rows(), 0);
    return;
  }
  ASSERT_EQ(pc.occlusal_axial_edge_S.rows(), Eigen::Index(pc.occlusal_axial_edge_vertices.size()));
  ASSERT_EQ(pc.occlusal_axial_edge_S.rows(), pc.finishing_line_S.rows());
  const Topology t = build_topology(pc.prepared);
  const auto fg = face_geometry(pc.prepared);
  for (std::size_t i = 0; i < pc.occlusal_axial_edge_vertices.size(); ++i) {
    const int v = pc.occlusal_axial_edge_vertices[i];
    EXPECT_TRUE(pc.prepared.V.row(v) == pc.occlusal_axial_edge_S.row(Eigen::Index(i)));
    V3 n = V3::Zero();
    for (int k = t.vertex_face_offsets[std::size_t(v)]; k < t.vertex_face_offsets[std::size_t(v) + 1]; ++k)
      n += fg.A(t.vertex_faces[std::size_t(k)]) * fg.N.row(t.vertex_faces[std::size_t(k)]).transpose();
    const double ang = std::acos(n.normalized().dot(pc.insertion_axis_S)) / kDeg;
    EXPECT_NEAR(ang, 45.0, 4.0) << "edge vertex " << i;
  }
  // The occlusal table is shallower than the line angle: every occlusal face within 40° of the axis.
  for (Eigen::Index f = 0; f < fg.N.rows(); ++f) {
    if (pc.prepared_face_region[std::size_t(f)] != PreparedRegion::occlusal) continue;
    EXPECT_LT(std::acos(std::clamp(V3(fg.N.row(f).transpose()).dot(pc.insertion_axis_S), -1.0, 1.0)) / kDeg, 40.0);
  }
}

// Cheek: a handpiece body (capsule of radius 5 mm from the head centre 11.5 mm above the bur tip along the
// yaw direction, 40 mm long) clears the cheek when it points outward (+y of T) and hits it when it points
// along −y or ±x, for bur tips anywhere on the prepared surface.
TEST_P(PhantomCaseTest, CheekBlocksSidewaysYawsButNotTheOutwardOne) {
  const PhantomCase& pc = cached(GetParam());
  ASSERT_TRUE(pc.cheek.has_value());
  ASSERT_TRUE(pc.cheek_geometry.has_value());
  const Topology t = build_topology(*pc.cheek);
  EXPECT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_TRUE(t.orientation_consistent);
  auto clearance = [&](const V3& tip, const V3& yaw) {
    const V3 head = tip + 11.5 * pc.insertion_axis_S;
    const V3 end = head + 40.0 * yaw;
    double d = 1e9;
    for (Eigen::Index i = 0; i < pc.cheek->V.rows(); ++i)
      d = std::min(d, phantom_test::point_to_segment(pc.cheek->V.row(i).transpose(), head, end));
    return d;
  };
  const V3 x = pc.X_ST.linear().col(0), y = pc.X_ST.linear().col(1);
  for (Eigen::Index v = 0; v < pc.prepared.V.rows(); v += pc.prepared.V.rows() / 7) {
    const V3 tip = pc.prepared.V.row(v).transpose();
    EXPECT_GT(clearance(tip, y), 5.0 + 0.5) << "outward yaw must clear";
    EXPECT_LT(clearance(tip, -y), 5.0 - 0.5) << "inward yaw must collide";
    EXPECT_LT(clearance(tip, x), 5.0 - 0.5) << "distal yaw must collide";
    EXPECT_LT(clearance(tip, -x), 5.0 - 0.5) << "mesial yaw must collide";
  }
  // The cheek stays clear of every tooth.
  EXPECT_GT(phantom_test::mesh_gap(*pc.cheek, pc.unprepared), 0.9);
  for (const auto& nb : pc.neighbours) EXPECT_GT(phantom_test::mesh_gap(*pc.cheek, nb), 0.9);
}

// An undercut on the distal wall: faces with z·n < 0 appear and their area is reported exactly.
TEST(Phantom, UndercutAreaIsExactAndOnTheDistalWall) {
  for (ToothKind k : kKinds) {
    PhantomOptions o;
    o.kind = k;
    o.undercut_deg = 8;
    o.resolution_mm = 0.3;
    o.neighbours = false;
    std::mt19937_64 g(42);
    o.X_ST = phantom_test::random_placement(g);
    const PhantomCase pc = make_phantom(o);
    const TriMesh<double> prep_T = phantom_test::to_frame(pc.prepared, pc.X_ST);
    double area = 0;
    for (Eigen::Index f = 0; f < prep_T.F.rows(); ++f) {
      const V3 a = phantom_test::vtx(prep_T, int(f), 0), b = phantom_test::vtx(prep_T, int(f), 1), c = phantom_test::vtx(prep_T, int(f), 2);
      const V3 cr = (b - a).cross(c - a);
      if (cr.z() < 0) {
        area += cr.norm() / 2;
        EXPECT_GT((a + b + c).x() / 3, 0.5) << "undercut faces are on the distal (+x) side";
      }
    }
    EXPECT_GT(area, 3.0) << to_string(k);
    EXPECT_LT(area, 40.0) << to_string(k);
    EXPECT_NEAR(pc.undercut_area_mm2, area, 1e-9 * area) << to_string(k);
    // The prepared tooth is still a valid open sheet inside the unprepared one.
    const Topology t = build_topology(pc.prepared);
    EXPECT_EQ(t.boundary_loops.size(), 1u);
    EXPECT_TRUE(t.orientation_consistent);
    for (Eigen::Index f = 0; f < pc.prepared.F.rows(); f += 41) {
      if (pc.prepared_face_region[std::size_t(f)] == PreparedRegion::shoulder) continue;
      const V3 c = (phantom_test::vtx(pc.prepared, int(f), 0) + phantom_test::vtx(pc.prepared, int(f), 1) +
                    phantom_test::vtx(pc.prepared, int(f), 2)) / 3;
      EXPECT_NEAR(phantom_test::winding_number(c, pc.unprepared), 1.0, 1e-6);
    }
  }
}

// Convergence angles other than the default are honoured.
TEST(Phantom, ConvergenceAngleIsHonoured) {
  for (double conv : {4.0, 16.0}) {
    for (ToothKind k : {ToothKind::molar, ToothKind::incisor}) {
      PhantomOptions o;
      o.kind = k;
      o.convergence_deg = conv;
      o.resolution_mm = 0.3;
      o.neighbours = false;
      o.gingiva = false;
      const PhantomCase pc = make_phantom(o);
      const auto fg = face_geometry(pc.prepared);
      double sum = 0, wsum = 0;
      for (Eigen::Index f = 0; f < fg.N.rows(); ++f) {
        EXPECT_GT(fg.N(f, 2), 0.0);
        if (pc.prepared_face_region[std::size_t(f)] != PreparedRegion::axial_wall) continue;
        sum += fg.A(f) * std::atan2(fg.N(f, 2), fg.N.row(f).head<2>().norm()) / kDeg;
        wsum += fg.A(f);
      }
      EXPECT_NEAR(sum / wsum, conv / 2, 0.05) << to_string(k) << " " << conv;
    }
  }
}

// Same options -> bit-identical arrays; another seed -> different micro-geometry, same topology class.
TEST(Phantom, DeterministicAndSeeded) {
  for (ToothKind k : kKinds) {
    PhantomOptions o;
    o.kind = k;
    o.resolution_mm = 0.4;
    o.cheek = true;
    const PhantomCase a = make_phantom(o), b = make_phantom(o);
    EXPECT_TRUE(a.prepared.V == b.prepared.V);
    EXPECT_TRUE(a.prepared.F == b.prepared.F);
    EXPECT_TRUE(a.unprepared.V == b.unprepared.V);
    EXPECT_TRUE(a.scan.V == b.scan.V);
    EXPECT_TRUE(a.scan.F == b.scan.F);
    o.seed = 2;
    const PhantomCase c = make_phantom(o);
    const bool same = c.prepared.V.rows() == a.prepared.V.rows() && c.prepared.V == a.prepared.V;
    EXPECT_FALSE(same) << to_string(k);
    EXPECT_EQ(build_topology(c.prepared).boundary_loops.size(), 1u);
  }
}

// Triangle counts scale with 1/resolution².
TEST(Phantom, TriangleCountScalesWithResolution) {
  PhantomOptions o;
  o.neighbours = false;
  o.gingiva = false;
  o.resolution_mm = 0.3;
  const auto coarse = make_phantom(o).prepared.F.rows();
  o.resolution_mm = 0.15;
  const auto fine = make_phantom(o).prepared.F.rows();
  const double ratio = double(fine) / double(coarse);
  EXPECT_GT(ratio, 3.2);
  EXPECT_LT(ratio, 4.8);
  // Good triangles: no sliver much longer than the resolution on the prepared tooth.
  const PhantomCase pc = make_phantom(o);
  double longest = 0;
  for (Eigen::Index f = 0; f < pc.prepared.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (phantom_test::vtx(pc.prepared, int(f), k) - phantom_test::vtx(pc.prepared, int(f), (k + 1) % 3)).norm());
  EXPECT_LT(longest, 3 * o.resolution_mm);
}

TEST(Phantom, OptionsOutOfRangeThrowInputError) {
  auto bad = [](auto edit) {
    PhantomOptions o;
    o.resolution_mm = 0.5;
    edit(o);
    return o;
  };
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.resolution_mm = 0; })), InputError);
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.shoulder_width_mm = -0.1; })), InputError);
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.convergence_deg = 45; })), InputError);
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.undercut_deg = 30; })), InputError);
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.tilt_deg = std::nan(""); })), InputError);
  EXPECT_THROW(make_phantom(bad([](PhantomOptions& o) { o.interproximal_gap_mm = -1; })), InputError);
  try {
    make_phantom(bad([](PhantomOptions& o) { o.convergence_deg = 90; }));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("convergence_deg"), std::string::npos);
  }
}

// Knife-edge (no shoulder) and a tight contact still give valid cases.
TEST(Phantom, KnifeEdgeAndTightContact) {
  for (ToothKind k : kKinds) {
    PhantomOptions o;
    o.kind = k;
    o.shoulder_width_mm = 0;
    o.interproximal_gap_mm = 0.02;
    o.resolution_mm = 0.4;
    const PhantomCase pc = make_phantom(o);
    EXPECT_EQ(build_topology(pc.prepared).boundary_loops.size(), 1u);
    EXPECT_TRUE(build_topology(pc.unprepared).closed());
    for (const auto& nb : pc.neighbours) EXPECT_NEAR(phantom_test::mesh_gap(pc.unprepared, nb), 0.02, 1e-3);
    for (auto r : pc.prepared_face_region) EXPECT_NE(r, PreparedRegion::shoulder);
  }
}

}  // namespace
