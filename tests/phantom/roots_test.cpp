// Phantom whole teeth (PhantomOptions::root_count > 0): the unprepared tooth with roots is one closed,
// manifold, consistently oriented surface without self-intersections; above its finishing line it is
// the default crown face for face; below it, cut just under the furcation, it falls into as many
// roots as asked, each reaching the requested length below the cervical line; and nothing else of the
// case (prepared tooth, gingiva; untilted, the neighbours) moves.
#include <gtest/gtest.h>

#include <map>
#include <queue>
#include <random>
#include <set>
#include <string>

#include "phantom/phantom_test_util.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/phantom.hpp"

namespace {

using namespace toothprep;
using namespace toothprep::phantom;
using phantom_test::V3;

struct RootParam {
  ToothKind kind;
  int roots;
  double tilt_deg;
  std::uint64_t seed;
};

std::string root_case_name(const testing::TestParamInfo<RootParam>& i) {
  return std::string(to_string(i.param.kind)) + "_" + std::to_string(i.param.roots) + "roots_tilt" +
         std::to_string(int(i.param.tilt_deg)) + "_seed" + std::to_string(i.param.seed);
}

PhantomOptions options_of(const RootParam& p, int roots) {
  std::mt19937_64 g(p.seed * 104729 + std::uint64_t(p.kind) * 31 + std::uint64_t(p.roots));
  PhantomOptions o;
  o.kind = p.kind;
  o.seed = p.seed;
  o.tilt_deg = p.tilt_deg;
  o.resolution_mm = 0.3;
  o.cheek = true;
  o.X_ST = phantom_test::random_placement(g);
  o.root_count = roots;
  return o;
}

struct Pair {
  PhantomCase plain, rooted;
};

const Pair& cached(const RootParam& p) {
  static std::map<std::tuple<int, int, int, std::uint64_t>, Pair> cache;
  const auto key = std::make_tuple(int(p.kind), p.roots, int(p.tilt_deg), p.seed);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, Pair{make_phantom(options_of(p, 0)), make_phantom(options_of(p, p.roots))}).first;
  return it->second;
}

class RootedPhantomTest : public testing::TestWithParam<RootParam> {};

std::vector<RootParam> all_root_params() {
  return {{ToothKind::molar, 2, 0, 1},   {ToothKind::molar, 3, 12, 2},   {ToothKind::molar, 2, 25, 5},
          {ToothKind::premolar, 1, 0, 1}, {ToothKind::premolar, 2, 12, 3}, {ToothKind::canine, 1, 0, 1},
          {ToothKind::canine, 1, 25, 4},  {ToothKind::incisor, 1, 12, 1}};
}
INSTANTIATE_TEST_SUITE_P(Kinds, RootedPhantomTest, testing::ValuesIn(all_root_params()), root_case_name);

using Tri = std::array<std::array<double, 3>, 3>;

/// A face as its three corner coordinates, rotated to start at the lexicographically smallest corner
/// (orientation kept), so equal faces of two meshes compare equal whatever their vertex numbering.
Tri face_key(const TriMesh<double>& m, Eigen::Index f) {
  Tri t;
  for (int k = 0; k < 3; ++k) t[std::size_t(k)] = {m.V(m.F(f, k), 0), m.V(m.F(f, k), 1), m.V(m.F(f, k), 2)};
  std::size_t s = 0;
  for (std::size_t k = 1; k < 3; ++k)
    if (t[k] < t[s]) s = k;
  return {t[s], t[(s + 1) % 3], t[(s + 2) % 3]};
}

/// The faces of the unprepared tooth on the crown side of the finishing line: cut the mesh along the
/// finishing line's edges and flood-fill from the face at the highest vertex (in T). Also returns the
/// other faces (the root side).
std::pair<std::multiset<Tri>, std::vector<Eigen::Index>> crown_side(const PhantomCase& pc) {
  const TriMesh<double>& m = pc.unprepared;
  std::map<std::array<double, 3>, int> id_of;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) id_of[{m.V(i, 0), m.V(i, 1), m.V(i, 2)}] = int(i);
  std::set<std::pair<int, int>> cut;
  const Eigen::Index n = pc.finishing_line_S.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const int a = id_of.at({pc.finishing_line_S(i, 0), pc.finishing_line_S(i, 1), pc.finishing_line_S(i, 2)});
    const Eigen::Index j = (i + 1) % n;
    const int b = id_of.at({pc.finishing_line_S(j, 0), pc.finishing_line_S(j, 1), pc.finishing_line_S(j, 2)});
    cut.insert({std::min(a, b), std::max(a, b)});
  }
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  Eigen::Index top = 0;
  double zt = -1e300;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const double z = (X_TS * V3(m.V.row(i).transpose())).z();
    if (z > zt) zt = z, top = i;
  }
  std::map<std::pair<int, int>, std::vector<Eigen::Index>> edge_faces;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<char> in(std::size_t(m.F.rows()), 0);
  std::queue<Eigen::Index> q;
  for (Eigen::Index f = 0; f < m.F.rows() && q.empty(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == top) {
        q.push(f);
        in[std::size_t(f)] = 1;
        break;
      }
  while (!q.empty()) {
    const Eigen::Index f = q.front();
    q.pop();
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      const std::pair<int, int> e{std::min(a, b), std::max(a, b)};
      if (cut.count(e)) continue;
      for (Eigen::Index g : edge_faces[e])
        if (!in[std::size_t(g)]) in[std::size_t(g)] = 1, q.push(g);
    }
  }
  std::multiset<Tri> crown;
  std::vector<Eigen::Index> rest;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    if (in[std::size_t(f)]) crown.insert(face_key(m, f));
    else rest.push_back(f);
  return {crown, rest};
}

// One closed, oriented 2-manifold, no degenerate faces, no self-intersection, a plausible volume.
TEST_P(RootedPhantomTest, WholeToothIsOneClosedManifoldWithoutSelfIntersections) {
  const PhantomCase& pc = cached(GetParam()).rooted;
  const PhantomCase& plain = cached(GetParam()).plain;
  const Topology t = build_topology(pc.unprepared);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.non_manifold_vertices.empty());
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_EQ(t.num_components, 1);
  const ValidationReport v = validate(pc.unprepared);
  EXPECT_TRUE(v.zero_area_faces.empty()) << v.zero_area_faces.size() << " zero-area faces";
  EXPECT_TRUE(v.duplicated_faces.empty());
  const auto hits = phantom_test::self_intersections(pc.unprepared, 0.6);
  EXPECT_TRUE(hits.empty()) << hits.size() << " intersecting face pairs, e.g. " << (hits.empty() ? 0 : hits[0].first) << " and "
                            << (hits.empty() ? 0 : hits[0].second);
  // Roots add volume below the stump: each root is several tens of mm³.
  const double added = phantom_test::signed_volume(pc.unprepared) - phantom_test::signed_volume(plain.unprepared);
  EXPECT_GT(added, 30.0 * GetParam().roots) << "volume added by the roots";
  // The roots' edges stay near the resolution (≤ 3×).
  double longest = 0;
  for (Eigen::Index f : crown_side(pc).second)
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (phantom_test::vtx(pc.unprepared, int(f), k) - phantom_test::vtx(pc.unprepared, int(f), (k + 1) % 3)).norm());
  EXPECT_LT(longest, 3 * pc.options.resolution_mm);
}

// Above the finishing line (the cervical line of the phantom) the whole tooth is the default crown,
// face for face and bit for bit; below it lies nothing higher than the finishing line.
TEST_P(RootedPhantomTest, CrownUnchangedAboveTheCervicalLine) {
  const Pair& p = cached(GetParam());
  const auto [crown_r, rest_r] = crown_side(p.rooted);
  const auto [crown_p, rest_p] = crown_side(p.plain);
  EXPECT_GT(crown_p.size(), 1000u);
  EXPECT_TRUE(crown_r == crown_p) << crown_r.size() << " crown faces with roots, " << crown_p.size() << " without";
  EXPECT_FALSE(rest_r.empty());
  const Isometry3<double> X_TS = p.rooted.X_ST.inverse();
  double fl_top = -1e300;
  for (Eigen::Index i = 0; i < p.rooted.finishing_line_S.rows(); ++i)
    fl_top = std::max(fl_top, (X_TS * V3(p.rooted.finishing_line_S.row(i).transpose())).z());
  for (Eigen::Index f : rest_r)
    for (int k = 0; k < 3; ++k)
      ASSERT_LE((X_TS * phantom_test::vtx(p.rooted.unprepared, int(f), k)).z(), fl_top + 1e-9) << "root face " << f;
  // The prepared tooth, the gingiva and the truth are the default case's. The neighbours are placed
  // against the whole tooth: untilted, the crowns' contact governs and they do not move either.
  EXPECT_TRUE(p.rooted.prepared.V == p.plain.prepared.V && p.rooted.prepared.F == p.plain.prepared.F);
  ASSERT_EQ(p.rooted.neighbours.size(), p.plain.neighbours.size());
  if (GetParam().tilt_deg == 0) {
    for (std::size_t i = 0; i < p.plain.neighbours.size(); ++i) EXPECT_TRUE(p.rooted.neighbours[i].V == p.plain.neighbours[i].V);
  }
  ASSERT_TRUE(p.rooted.gingiva && p.plain.gingiva);
  EXPECT_TRUE(p.rooted.gingiva->V == p.plain.gingiva->V);
  EXPECT_TRUE(p.rooted.finishing_line_S == p.plain.finishing_line_S);
  EXPECT_EQ(p.rooted.scan_target_faces.size(), std::size_t(p.rooted.unprepared.F.rows()));
}

// Cut just below the furcation (or 1 mm below the cervical line for one root), the tooth falls into
// the asked number of roots; the lowest point of each is its apex, at the recorded length below the
// cervical line (the lowest finishing-line point, z = 0 of T), and the lengths are realistic.
TEST_P(RootedPhantomTest, RootCountAndLengths) {
  const PhantomCase& pc = cached(GetParam()).rooted;
  const int K = GetParam().roots;
  ASSERT_EQ(int(pc.root_names.size()), K);
  ASSERT_EQ(int(pc.root_apex_S.size()), K);
  ASSERT_EQ(int(pc.root_length_mm.size()), K);
  if (K >= 2) {
    EXPECT_GT(pc.root_trunk_mm, 2.5);
    EXPECT_LT(pc.root_trunk_mm, 8.0);
  } else {
    EXPECT_EQ(pc.root_trunk_mm, 0.0);
  }
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  const TriMesh<double>& m = pc.unprepared;
  const double z_cut = K >= 2 ? -pc.root_trunk_mm - 0.5 : -1.0;
  std::vector<double> zT(std::size_t(m.V.rows()));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) zT[std::size_t(i)] = (X_TS * V3(m.V.row(i).transpose())).z();
  // Union-find over vertices of faces wholly below the cut.
  std::vector<int> parent(std::size_t(m.V.rows()));
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  std::vector<char> used(std::size_t(m.V.rows()), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    if (!(zT[std::size_t(m.F(f, 0))] < z_cut && zT[std::size_t(m.F(f, 1))] < z_cut && zT[std::size_t(m.F(f, 2))] < z_cut)) continue;
    for (int k = 0; k < 3; ++k) {
      used[std::size_t(m.F(f, k))] = 1;
      parent[std::size_t(find(m.F(f, k)))] = find(m.F(f, (k + 1) % 3));
    }
  }
  std::map<int, double> lowest;   // component root -> lowest z
  std::map<int, V3> lowest_p;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    if (!used[std::size_t(i)]) continue;
    const int r = find(int(i));
    if (!lowest.count(r) || zT[std::size_t(i)] < lowest[r]) lowest[r] = zT[std::size_t(i)], lowest_p[r] = V3(m.V.row(i).transpose());
  }
  ASSERT_EQ(int(lowest.size()), K) << "separate roots below z = " << z_cut << " mm";
  // Each component's lowest point is one of the recorded apexes, at its recorded length.
  std::set<int> matched;
  for (const auto& [r, z] : lowest) {
    int best = -1;
    for (int k = 0; k < K; ++k)
      if ((lowest_p[r] - pc.root_apex_S[std::size_t(k)]).norm() < 1e-9) best = k;
    ASSERT_GE(best, 0) << "a root's lowest point is not a recorded apex";
    matched.insert(best);
    EXPECT_NEAR(-z, pc.root_length_mm[std::size_t(best)], 1e-9) << pc.root_names[std::size_t(best)];
  }
  EXPECT_EQ(int(matched.size()), K);
  const double longest = *std::max_element(pc.root_length_mm.begin(), pc.root_length_mm.end());
  EXPECT_GE(longest, 11.8);
  EXPECT_LE(longest, 15.8);
  for (double L : pc.root_length_mm) EXPECT_GE(L, 0.85 * longest);
  // Roots diverge: apexes of different roots lie apart.
  for (int a = 0; a < K; ++a)
    for (int b = a + 1; b < K; ++b) EXPECT_GT((pc.root_apex_S[std::size_t(a)] - pc.root_apex_S[std::size_t(b)]).norm(), 3.0);
}

// The whole tooth still contains the preparation, and the gingiva band stays clear of it.
TEST_P(RootedPhantomTest, ContainsThePreparationAndClearsTheGingiva) {
  const PhantomCase& pc = cached(GetParam()).rooted;
  int tested = 0;
  for (Eigen::Index f = 0; f < pc.prepared.F.rows(); f += 61) {
    if (pc.prepared_face_region[std::size_t(f)] == PreparedRegion::shoulder) continue;
    const V3 c = (phantom_test::vtx(pc.prepared, int(f), 0) + phantom_test::vtx(pc.prepared, int(f), 1) +
                  phantom_test::vtx(pc.prepared, int(f), 2)) / 3;
    EXPECT_NEAR(phantom_test::winding_number(c, pc.unprepared), 1.0, 1e-6) << "prepared face " << f;
    ++tested;
  }
  EXPECT_GT(tested, 40);
  ASSERT_TRUE(pc.gingiva);
  EXPECT_GT(phantom_test::mesh_gap(*pc.gingiva, pc.unprepared), 0.05);
  for (std::size_t s = 0; s < pc.neighbours.size(); ++s)
    EXPECT_NEAR(phantom_test::mesh_gap(pc.unprepared, pc.neighbours[s]), pc.options.interproximal_gap_mm, 1e-6);
}

// The self-intersection oracle finds what it must: the whole tooth and a copy of it shifted by 1 mm
// cross each other; shifted by 30 mm they do not.
TEST(RootedPhantom, SelfIntersectionOracleDetectsCrossings) {
  PhantomOptions o;
  o.kind = ToothKind::molar;
  o.resolution_mm = 0.5;
  o.root_count = 2;
  const PhantomCase pc = make_phantom(o);
  TriMesh<double> moved = pc.unprepared;
  moved.V.col(0).array() += 1.0;
  EXPECT_FALSE(phantom_test::self_intersections(concatenate(pc.unprepared, moved), 1.0).empty());
  moved.V.col(0).array() += 29.0;
  EXPECT_TRUE(phantom_test::self_intersections(concatenate(pc.unprepared, moved), 1.0).empty());
}

// A given length is met exactly by the longest root; given trunk exactly; bad counts and ranges throw.
TEST(RootedPhantom, GivenLengthsAndBadOptions) {
  PhantomOptions o;
  o.kind = ToothKind::molar;
  o.resolution_mm = 0.4;
  o.root_count = 3;
  o.root_length_mm = 14.5;
  o.root_trunk_mm = 3.0;
  const PhantomCase pc = make_phantom(o);
  EXPECT_DOUBLE_EQ(*std::max_element(pc.root_length_mm.begin(), pc.root_length_mm.end()), 14.5);
  EXPECT_DOUBLE_EQ(pc.root_trunk_mm, 3.0);
  EXPECT_EQ(pc.root_names, (std::vector<std::string>{"distobuccal", "mesiobuccal", "palatal"}));
  // The palatal root (the longest) leans lingually (−y of T), the buccal ones buccally.
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  EXPECT_LT((X_TS * pc.root_apex_S[2]).y(), -1.0);
  EXPECT_GT((X_TS * pc.root_apex_S[0]).y(), 0.0);
  EXPECT_GT((X_TS * pc.root_apex_S[1]).y(), 0.0);

  auto with = [](ToothKind k, int n, double len = 0, double trunk = 0) {
    PhantomOptions p;
    p.kind = k;
    p.resolution_mm = 0.5;
    p.root_count = n;
    p.root_length_mm = len;
    p.root_trunk_mm = trunk;
    return p;
  };
  EXPECT_THROW(make_phantom(with(ToothKind::molar, 1)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::premolar, 3)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::incisor, 2)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::canine, -1)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::canine, 1, 30)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::molar, 2, 0, 12)), InputError);
  EXPECT_THROW(make_phantom(with(ToothKind::molar, 2, 8, 6)), InputError);   // roots not 3 mm longer than the trunk
  try {
    make_phantom(with(ToothKind::premolar, 3));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("root_count"), std::string::npos) << e.what();
  }
  // Defaults: no roots, and the same case as before the option existed (no draw from the root stream).
  PhantomOptions d;
  d.resolution_mm = 0.5;
  EXPECT_TRUE(make_phantom(d).root_apex_S.empty());
}

}  // namespace
