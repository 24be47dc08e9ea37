// The bad-file corpus (tests/data/bad/, written by scripts/make_bad_corpus.py): every file fails
// through read_mesh with an IoError whose message starts with the file's path and names the
// place (byte offset or line) and the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"
#include "toothprep/io.hpp"

namespace {

struct BadFile {
  const char* file;
  const char* fragment;  // expected right after "<path>: "
};

const std::vector<BadFile> kBadFiles = {
    // STL, binary
    {"stl_empty.stl", "byte 0: file is empty"},
    {"stl_truncated.stl", "byte 684: file ends after 12 of 1000 triangles (truncated binary STL)"},
    {"stl_claims_2pow31.stl", "byte 984: file ends after 18 of 2147483648 triangles (truncated binary STL)"},
    {"stl_count_mismatch.stl", "byte 184: 50 bytes follow the 2 triangles the header declares (face-count mismatch"},
    {"stl_solid_header_truncated.stl", "byte 134: file ends after 1 of 4 triangles (truncated binary STL)"},
    {"stl_nan.stl", "byte 174: triangle 1 vertex 2 has a non-finite coordinate (nan)"},
    {"stl_inf.stl", "byte 246: triangle 3 vertex 0 has a non-finite coordinate (inf)"},
    {"stl_binary_junk.stl", "byte 984: file ends after 18 of 891564973 triangles (truncated binary STL)"},
    {"stl_short_junk.stl", "byte 0: 40 bytes is too short for a binary STL (84-byte header) and the file does not start with 'solid'"},
    // STL, ASCII
    {"stl_ascii_nan.stl", "line 5: facet 0 vertex 1 has a non-finite coordinate (nan)"},
    {"stl_ascii_inf.stl", "line 6: facet 0 vertex 2 has a non-finite coordinate (-inf)"},
    {"stl_ascii_missing_endloop.stl", "line 7: expected 'endloop', found 'endfacet' in facet 0"},
    {"stl_ascii_missing_endfacet.stl", "line 8: expected 'endfacet', found 'facet' in facet 0"},
    {"stl_ascii_bad_number.stl", "line 4: bad number '1.0.0' in vertex 0 of facet 0"},
    {"stl_ascii_four_vertices.stl", "line 7: expected 'endloop', found 'vertex' in facet 0 (a facet has exactly 3 vertices)"},
    {"stl_ascii_truncated.stl", "line 26: file ends inside vertex 1 of facet 3 (truncated ASCII STL)"},
    {"stl_ascii_no_endsolid.stl", "line 30: file ends before 'endsolid' (truncated ASCII STL)"},
    {"stl_ascii_garbage_keyword.stl", "line 9: expected 'facet' or 'endsolid', found 'hello'"},
    // PLY
    {"ply_empty.ply", "byte 0: file is empty"},
    {"ply_not_ply.ply", "line 1: not a PLY file (the first line must be 'ply', found 'plx')"},
    {"ply_binary_junk.ply", "line 1: not a PLY file"},
    {"ply_no_end_header.ply", "line 6: header ends without 'end_header'"},
    {"ply_unknown_format.ply", "line 2: unknown PLY format 'binary_middle_endian'"},
    {"ply_bad_version.ply", "line 2: unsupported PLY version '2.0' (expected 1.0)"},
    {"ply_wrong_endianness.ply", "byte 251: face 0 has vertex index 33554432 out of range (the file declares 4 vertices)"},
    {"ply_missing_property.ply", "line 4: element 'vertex' has no property 'z'"},
    {"ply_missing_face_list.ply", "line 8: element 'face' has no property 'vertex_indices'"},
    {"ply_unknown_type.ply", "line 5: unknown property type 'float128'"},
    {"ply_float_indices.ply", "line 8: face property 'vertex_indices' has a non-integer index type"},
    {"ply_truncated_binary.ply", "byte 265: file ends inside element 'face' entry 1 of 4 (truncated PLY)"},
    {"ply_huge_count.ply",
     "byte 212: element 'vertex' declares 1000000000 entries of at least 12 bytes but only 100 bytes remain"},
    {"ply_ascii_truncated.ply", "line 16: file ends before element 'face' entry 2 of 4 (truncated PLY)"},
    {"ply_nan.ply", "line 13: vertex 2 has a non-finite coordinate (nan)"},
    {"ply_inf_binary.ply", "byte 212: vertex 1 has a non-finite coordinate (-inf)"},
    {"ply_index_out_of_range.ply", "line 16: face 1 has vertex index 7 out of range (the file declares 4 vertices)"},
    {"ply_negative_index.ply", "line 15: face 0 has a negative vertex index -1"},
    {"ply_face_two_vertices.ply", "line 15: face 0 has 2 vertices (a face needs at least 3)"},
    {"ply_bad_number.ply", "line 12: bad number 'abc' for property 'y' of element 'vertex'"},
    {"ply_extra_values.ply", "line 14: element 'vertex' entry 3 has extra values '5.0' after its last property"},
    // OBJ
    {"obj_empty.obj", "byte 0: file is empty"},
    {"obj_face_two_vertices.obj", "line 7: face has 2 vertices (a face needs at least 3)"},
    {"obj_garbage_number.obj", "line 3: bad number 'abc' in a vertex"},
    {"obj_nan.obj", "line 4: vertex 3 has a non-finite coordinate (nan)"},
    {"obj_inf.obj", "line 5: vertex 4 has a non-finite coordinate (inf)"},
    {"obj_index_out_of_range.obj", "line 7: vertex index 9 out of range (the file has 4 vertices)"},
    {"obj_negative_before_first.obj", "line 6: relative vertex index -9 points before the first vertex (4 defined so far)"},
    {"obj_index_zero.obj", "line 6: vertex index 0 in a face (OBJ indices start at 1)"},
    {"obj_vertex_two_coords.obj", "line 2: vertex has 2 coordinates (needs x y z)"},
    {"obj_bad_face_token.obj", "line 6: bad face vertex '1/1/1/1' (expected a, a/b, a//c or a/b/c)"},
    {"obj_binary_junk.obj", "line 1: control byte in keyword '\\x01\\x02binary\\x00junk"},
    // dispatch
    {"unknown_extension.xyz", "unknown mesh file extension '.xyz' (expected .stl, .ply or .obj)"},
};

const std::filesystem::path kBadDir = std::filesystem::path(TOOTHPREP_TEST_DATA) / "bad";

}  // namespace

TEST(BadCorpus, HasAtLeast25FilesAndEveryFileIsInTheTable) {
  EXPECT_GE(kBadFiles.size(), 25u);
  std::set<std::string> listed;
  for (const auto& b : kBadFiles) {
    EXPECT_TRUE(listed.insert(b.file).second) << "listed twice: " << b.file;
    EXPECT_TRUE(std::filesystem::exists(kBadDir / b.file)) << "missing corpus file " << b.file;
  }
  for (const auto& entry : std::filesystem::directory_iterator(kBadDir)) {
    const std::string name = entry.path().filename().string();
    if (name == "README.md") continue;
    EXPECT_TRUE(listed.count(name)) << name << " is in tests/data/bad/ but its expected message is not in the table";
  }
}

TEST(BadCorpus, EachFileFailsWithItsSpecificMessage) {
  for (const auto& b : kBadFiles) {
    const auto path = kBadDir / b.file;
    const std::string msg = io_test::io_error_of([&] { (void)toothprep::read_mesh(path); });
    const std::string expected_start = path.string() + ": " + b.fragment;
    EXPECT_EQ(msg.rfind(expected_start, 0), 0u) << "file " << b.file << "\n  message:  " << msg << "\n  expected: " << expected_start;
  }
}

TEST(BadCorpus, FormatReadersGiveTheSameMessagesAsReadMesh) {
  for (const auto& b : kBadFiles) {
    const auto path = kBadDir / b.file;
    const std::string ext = path.extension().string();
    std::string msg;
    if (ext == ".stl") msg = io_test::io_error_of([&] { (void)toothprep::read_stl(path); });
    else if (ext == ".ply") msg = io_test::io_error_of([&] { (void)toothprep::read_ply(path); });
    else if (ext == ".obj") msg = io_test::io_error_of([&] { (void)toothprep::read_obj(path); });
    else continue;
    EXPECT_EQ(msg.rfind(path.string() + ": " + b.fragment, 0), 0u) << b.file << ": " << msg;
  }
}
