// The real crowns in tests/data/real/sjtu-case0-lower-molar36/ (MIT, see SOURCE.md and LICENSE):
// each loads, welds, validates as one closed consistently oriented component and is tooth-sized
// in millimetres (5-15 mm along every axis). Triangle and vertex counts are those of SOURCE.md.
// FDI 36 has one edge of 1.2e-5 mm, shorter than the automatic weld tolerance (1e-6 × its
// 18.3 mm diagonal): welding collapses it, and the two faces on it are dropped when asked.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/io_test_util.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/mesh/weld.hpp"

using namespace toothprep;

namespace {
struct RealTooth {
  const char* file;
  int faces, vertices;
  int collapsed_edges;  // edges shorter than the automatic weld tolerance
};
const RealTooth kTeeth[] = {
    {"Ref_Mesh_Tag=0_FDI=35.obj", 6624, 3314, 0},
    {"Ref_Mesh_Tag=0_FDI=36.obj", 5588, 2796, 1},
    {"Ref_Mesh_Tag=0_FDI=37.obj", 5614, 2809, 0},
};
const std::filesystem::path kDir = std::filesystem::path(TOOTHPREP_TEST_DATA) / "real" / "sjtu-case0-lower-molar36";

void expect_tooth(const TriMesh<double>& m, const RealTooth& t, bool welded) {
  const int collapsed = welded ? t.collapsed_edges : 0;
  EXPECT_EQ(m.F.rows(), t.faces - 2 * collapsed) << t.file;
  EXPECT_EQ(m.V.rows(), t.vertices - collapsed) << t.file;
  const ValidationReport r = validate(m);
  EXPECT_TRUE(r.watertight()) << t.file << ": " << r.summary();
  EXPECT_EQ(r.num_components, 1) << t.file;
  EXPECT_TRUE(r.orientation_consistent()) << t.file;
  EXPECT_EQ(r.num_unreferenced_vertices, 0u) << t.file;
  const Eigen::RowVector3d extent = m.V.colwise().maxCoeff() - m.V.colwise().minCoeff();
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(extent(k), 5.0) << t.file << " axis " << k;
    EXPECT_LE(extent(k), 15.0) << t.file << " axis " << k;
  }
}
}  // namespace

TEST(RealData, LicenceAndSourceNotesAreBesideTheFiles) {
  EXPECT_TRUE(std::filesystem::exists(kDir / "SOURCE.md"));
  const std::string licence = io_test::read_bytes(kDir / "LICENSE");
  EXPECT_NE(licence.find("Copyright (c) 2023 CHEN Yizhou"), std::string::npos);
}

TEST(RealData, EachCrownLoadsWeldsAndValidatesAsAClosedToothSizedShell) {
  for (const RealTooth& t : kTeeth) {
    const TriMesh<double> m = read_mesh(kDir / t.file);
    expect_tooth(m, t, false);
    // The OBJ is indexed already: welding merges only the ends of too-short edges.
    const auto w = weld_with_map(m, {.drop_degenerate_faces = true});
    EXPECT_EQ(w.num_dropped_faces, 2 * t.collapsed_edges) << t.file;
    expect_tooth(w.mesh, t, true);
    // Without dropping, the collapsed faces are kept and reported.
    EXPECT_EQ(validate(weld(m)).repeated_index_faces.size(), std::size_t(2 * t.collapsed_edges)) << t.file;
    // An exact weld (tolerance 0) changes nothing.
    expect_tooth(weld(m, 0.0), t, false);
  }
}

TEST(RealData, BinaryStlSoupOfEachCrownWeldsBackToTheSameShell) {
  for (const RealTooth& t : kTeeth) {
    const TriMesh<double> m = read_mesh(kDir / t.file);
    const auto stl = io_test::scratch() / "crown.stl";
    write_stl(stl, m);
    EXPECT_EQ(read_stl(stl).V.rows(), 3 * t.faces);
    expect_tooth(read_mesh(stl, {.drop_degenerate_faces = true}), t, true);  // float32 coordinates, welded
  }
}
