// Builds against the installed headers only: a foreign mesh type adapted through mesh_traits.
#include <toothprep/toothprep.hpp>

#include <array>
#include <cstdio>
#include <vector>

namespace cam {
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> tris;
};
}  // namespace cam

template <>
struct toothprep::mesh_traits<cam::Soup> {
  using Scalar = double;
  static std::size_t num_vertices(const cam::Soup& m) { return m.points.size(); }
  static std::size_t num_faces(const cam::Soup& m) { return m.tris.size(); }
  static Eigen::Vector3d vertex(const cam::Soup& m, std::size_t i) {
    return {m.points[i][0], m.points[i][1], m.points[i][2]};
  }
  static std::array<int, 3> face(const cam::Soup& m, std::size_t f) { return m.tris[f]; }
};

int main() {
  static_assert(toothprep::TriangleMesh<cam::Soup>);
  // An open square of two triangles: one boundary loop of four vertices.
  cam::Soup s{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
  const auto topo = toothprep::build_topology(s);
  if (topo.boundary_loops.size() != 1 || topo.boundary_loops[0].size() != 4) {
    std::puts("unexpected boundary");
    return 1;
  }
  std::puts("toothprep consumer ok");
  return 0;
}
