// The reader harnesses of tests/fuzz on their seed corpora, in every build (the libFuzzer runs need
// clang; this replay does not): every seed and every kept regression input goes through its harness,
// and so do the malformed files of tests/data/bad through the mesh harnesses. A harness aborts on a
// broken invariant, so a reader change that breaks one fails here. The checks the harnesses use are
// shown to fire on broken values.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/core/error.hpp"

namespace fs = std::filesystem;

namespace {

using Harness = int (*)(const std::uint8_t*, std::size_t);

struct Reader {
  const char* name;
  Harness harness;
  const char* bad_extension;  ///< files of tests/data/bad/ it also takes ("" for none)
};

const Reader kReaders[] = {
    {"stl", &toothprep_fuzz::stl, ".stl"},
    {"ply", &toothprep_fuzz::ply, ".ply"},
    {"obj", &toothprep_fuzz::obj, ".obj"},
    {"handpiece", &toothprep_fuzz::handpiece, ""},
    {"registration", &toothprep_fuzz::registration, ""},
    {"toolpath_json", &toothprep_fuzz::toolpath_json, ""},
    {"toolpath_csv", &toothprep_fuzz::toolpath_csv, ""},
};

const fs::path kData = fs::path(TOOTHPREP_TEST_DATA);
const fs::path kCorpus = kData / ".." / "fuzz" / "corpus";

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int run(const Reader& r, const fs::path& file) {
  const std::string b = bytes_of(file);
  return r.harness(reinterpret_cast<const std::uint8_t*>(b.data()), b.size());
}

}  // namespace

TEST(FuzzCorpus, EveryReaderHasSeedsAndTakesEachOfThem) {
  for (const Reader& r : kReaders) {
    const fs::path dir = kCorpus / r.name;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      SCOPED_TRACE(e.path().string());
      EXPECT_EQ(run(r, e.path()), 0);
      ++n;
    }
    EXPECT_GE(n, 2) << r.name << " has fewer than 2 seeds";
  }
}

TEST(FuzzCorpus, TheMalformedMeshFilesGoThroughTheMeshHarnesses) {
  std::map<std::string, int> count;
  for (const Reader& r : kReaders) {
    if (!*r.bad_extension) continue;
    for (const auto& e : fs::directory_iterator(kData / "bad")) {
      if (e.path().extension() != r.bad_extension) continue;
      SCOPED_TRACE(e.path().string());
      EXPECT_EQ(run(r, e.path()), 0);
      ++count[r.name];
    }
  }
  EXPECT_GE(count["stl"], 10);
  EXPECT_GE(count["ply"], 10);
  EXPECT_GE(count["obj"], 10);
}

TEST(FuzzChecks, MeshProblemNamesANonFiniteVertexAndAnIndexOutOfRange) {
  toothprep::TriMesh<double> m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  EXPECT_EQ(toothprep_fuzz::mesh_problem(m), "");
  m.F(0, 2) = 3;
  EXPECT_EQ(toothprep_fuzz::mesh_problem(m), "face 0 has index 3 outside [0, 3)");
  m.F(0, 2) = -1;
  EXPECT_EQ(toothprep_fuzz::mesh_problem(m), "face 0 has index -1 outside [0, 3)");
  m.F(0, 2) = 2;
  m.V(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(toothprep_fuzz::mesh_problem(m), "vertex 1 is not finite");
  auto n = m;
  n.V(1, 2) = 0;
  EXPECT_EQ(toothprep_fuzz::same_mesh_problem(n, n), "");
  auto moved = n;
  moved.V(2, 0) = std::nextafter(0.0, 1.0);
  EXPECT_EQ(toothprep_fuzz::same_mesh_problem(n, moved), "vertex 2 changed");
  moved = n;
  moved.V(2, 0) = -0.0;
  EXPECT_EQ(toothprep_fuzz::same_mesh_problem(n, moved), "") << "-0 and +0 are the same coordinate";
}

TEST(FuzzChecks, RigidProblemNamesABottomRowAShearAndAReflection) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.topRightCorner<3, 1>() << 1, 2, 3;
  EXPECT_EQ(toothprep_fuzz::rigid_problem(X, 1e-9), "");
  Eigen::Matrix4d B = X;
  B(3, 1) = 1e-300;
  EXPECT_EQ(toothprep_fuzz::rigid_problem(B, 1e-9), "the bottom row is not 0 0 0 1");
  Eigen::Matrix4d S = X;
  S(0, 1) = 1e-6;
  EXPECT_EQ(toothprep_fuzz::rigid_problem(S, 1e-9).rfind("the rotation is not orthonormal", 0), 0u);
  EXPECT_EQ(toothprep_fuzz::rigid_problem(S, 1e-5), "") << "within the tolerance";
  Eigen::Matrix4d M = X;
  M(2, 2) = -1;
  EXPECT_EQ(toothprep_fuzz::rigid_problem(M, 1e-9), "the rotation is a reflection");
  Eigen::Matrix4d N = X;
  N(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(toothprep_fuzz::rigid_problem(N, 1e-9), "the transform is not finite");
}

TEST(FuzzChecks, AcceptedTellsAReturnFromTheDocumentedRefusal) {
  EXPECT_TRUE(toothprep_fuzz::accepted<toothprep::IoError>("t", "a.stl: ", [] {}));
  std::string message;
  EXPECT_FALSE(toothprep_fuzz::accepted<toothprep::IoError>("t", "a.stl: ", [] { throw toothprep::IoError("a.stl: line 1: x"); },
                                                             &message));
  EXPECT_EQ(message, "a.stl: line 1: x");
}

TEST(FuzzChecksDeathTest, AnotherExceptionTypeOrAnUnnamedInputAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(toothprep_fuzz::accepted<toothprep::IoError>("t", "a.stl: ", [] { throw toothprep::InputError("a.stl: x"); }),
               "an exception other than the documented one escaped: a.stl: x");
  EXPECT_DEATH(toothprep_fuzz::accepted<toothprep::IoError>("t", "a.stl: ", [] { throw toothprep::IoError("line 1: x"); }),
               "the error message does not start with 'a.stl: '");
  EXPECT_DEATH(toothprep_fuzz::accepted<toothprep::IoError>("t", "a.stl: ", [] { throw 3; }), "a non-standard exception escaped");
}
