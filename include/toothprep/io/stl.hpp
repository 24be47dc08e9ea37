#pragma once
/// \file
/// STL reading and writing, binary and ASCII.
///
/// Reading returns the triangle soup as stored: 3 vertices per triangle, in file order
/// (face f uses vertices 3f, 3f+1, 3f+2); `weld` (or `read_mesh`, which welds STL by default) merges
/// the copies. Stored facet normals are ignored: the vertex order defines orientation.
///
/// Binary or ASCII is decided by size, not by the first bytes: a file of exactly 84 + 50·n bytes,
/// n being the little-endian count at byte 80, is binary even when its header begins with "solid"
/// (many exporters write that). Otherwise a file starting with "solid" whose first kilobyte is text is
/// parsed as ASCII; anything else is a binary STL whose size does not match its triangle count.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/io/detail/common.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

namespace io_detail {

inline TriMesh<double> soup_from(std::vector<double>&& xyz) {
  TriMesh<double> m;
  const auto nv = static_cast<Eigen::Index>(xyz.size() / 3);
  m.V = Eigen::Map<const MatX3<double>>(xyz.data(), nv, 3);
  m.F.resize(nv / 3, 3);
  for (Eigen::Index f = 0; f < nv / 3; ++f) m.F.row(f) << int(3 * f), int(3 * f + 1), int(3 * f + 2);
  return m;
}

inline TriMesh<double> parse_binary_stl(std::string_view data, std::string_view name, std::uint32_t n) {
  if (n > static_cast<std::uint32_t>(std::numeric_limits<int>::max() / 3))
    fail_byte(name, 80, "binary STL declares " + std::to_string(n) + " triangles, more than a mesh can index");
  TriMesh<double> m;
  m.V.resize(Eigen::Index(3) * n, 3);
  m.F.resize(n, 3);
  const char* p = data.data() + 84;
  for (std::uint32_t f = 0; f < n; ++f, p += 50) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Index row = Eigen::Index(3) * f + j;
      for (int k = 0; k < 3; ++k) {
        const float x = load<float>(p + 12 + 12 * j + 4 * k, false);
        if (!std::isfinite(x))
          fail_byte(name, 84 + 50 * std::uint64_t(f) + 12 + 12 * std::uint64_t(j) + 4 * std::uint64_t(k),
                    "triangle " + std::to_string(f) + " vertex " + std::to_string(j) + " has a non-finite coordinate (" +
                        non_finite_name(x) + ")");
        m.V(row, k) = x;
      }
    }
    const int b = static_cast<int>(3 * f);
    m.F.row(f) << b, b + 1, b + 2;
  }
  return m;
}

inline TriMesh<double> parse_ascii_stl(std::string_view data, std::string_view name) {
  TokenCursor c{data};
  std::vector<double> xyz;
  xyz.reserve(std::min<std::size_t>(data.size() / 20, std::size_t(1) << 28));  // ~250 bytes per facet
  std::size_t facet = 0;
  // Messages are built only on failure: the loop allocates nothing per facet.
  auto context = [&](bool three) {
    return " in facet " + std::to_string(facet) + (three ? " (a facet has exactly 3 vertices)" : "");
  };
  auto expect = [&](std::string_view word, bool three) {
    const std::string_view t = c.next();
    if (t.empty())
      fail_line(name, c.line, "file ends where '" + std::string(word) + "' was expected" + context(three) +
                                  " (truncated ASCII STL)");
    if (!iequals(t, word)) fail_line(name, c.line, "expected '" + std::string(word) + "', found " + quote(t) + context(three));
  };
  auto number = [&](int vertex_or_normal) {  // -1: the normal
    const std::string_view t = c.next();
    auto what = [&] {
      return vertex_or_normal < 0 ? "the normal of facet " + std::to_string(facet)
                                  : "vertex " + std::to_string(vertex_or_normal) + " of facet " + std::to_string(facet);
    };
    if (t.empty()) fail_line(name, c.line, "file ends inside " + what() + " (truncated ASCII STL)");
    double x = 0;
    if (parse_double(t, x) != NumberStatus::ok) fail_line(name, c.line, "bad number " + quote(t) + " in " + what());
    return x;
  };
  std::string_view t = c.next();
  if (!iequals(t, "solid")) fail_line(name, c.line, "expected 'solid' at the start of an ASCII STL, found " + quote(t));
  c.skip_line();  // the solid's name
  for (;;) {
    t = c.next();
    if (t.empty()) fail_line(name, c.line, "file ends before 'endsolid' (truncated ASCII STL)");
    if (iequals(t, "endsolid")) {
      c.skip_line();
      t = c.next();
      if (t.empty()) break;
      if (!iequals(t, "solid"))
        fail_line(name, c.line, "expected 'solid' or the end of the file after 'endsolid', found " + quote(t));
      c.skip_line();
      continue;
    }
    if (!iequals(t, "facet")) fail_line(name, c.line, "expected 'facet' or 'endsolid', found " + quote(t));
    expect("normal", false);
    for (int k = 0; k < 3; ++k) (void)number(-1);
    expect("outer", false);
    expect("loop", false);
    for (int j = 0; j < 3; ++j) {
      expect("vertex", j > 0);
      const std::uint64_t line = c.line;
      for (int k = 0; k < 3; ++k) {
        const double x = number(j);
        if (!std::isfinite(x))
          fail_line(name, line, "facet " + std::to_string(facet) + " vertex " + std::to_string(j) +
                                    " has a non-finite coordinate (" + non_finite_name(x) + ")");
        xyz.push_back(x);
      }
    }
    expect("endloop", true);
    expect("endfacet", false);
    ++facet;
    if (facet > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3))
      fail_line(name, c.line, "more triangles than a mesh can index");
  }
  return soup_from(std::move(xyz));
}

}  // namespace io_detail

/// Parses STL content held in memory; `name` (usually the path) starts every error message.
/// Throws IoError("<name>: byte N: ..." or "<name>: line N: ...") on malformed content:
/// truncated or over-long binary data, a missing keyword or bad number in ASCII, non-finite coordinates.
inline TriMesh<double> parse_stl(std::string_view data, std::string_view name) {
  using namespace io_detail;
  if (data.empty()) fail_byte(name, 0, "file is empty");
  std::size_t s = 0;
  while (s < data.size() && (is_space(data[s]) || data[s] == '\n')) ++s;
  const bool solid = data.size() - s >= 5 && iequals(data.substr(s, 5), "solid");
  if (data.size() >= 84) {
    const std::uint32_t n = load<std::uint32_t>(data.data() + 80, false);
    const std::uint64_t expected = 84 + 50 * std::uint64_t(n);
    if (expected == data.size()) return parse_binary_stl(data, name, n);
    if (!(solid && looks_textual(data))) {
      if (data.size() < expected) {
        const std::uint64_t whole = (data.size() - 84) / 50;
        fail_byte(name, 84 + 50 * whole,
                  "file ends after " + std::to_string(whole) + " of " + std::to_string(n) + " triangles (truncated binary STL)");
      }
      fail_byte(name, expected,
                std::to_string(data.size() - expected) + " bytes follow the " + std::to_string(n) +
                    " triangles the header declares (face-count mismatch: the file holds " +
                    std::to_string(data.size()) + " bytes, not 84 + 50 x " + std::to_string(n) + ")");
    }
  } else if (!(solid && looks_textual(data))) {
    fail_byte(name, 0,
              std::to_string(data.size()) +
                  " bytes is too short for a binary STL (84-byte header) and the file does not start with 'solid'");
  }
  return parse_ascii_stl(data, name);
}

/// Reads a binary or ASCII STL file (mm) as a triangle soup; see the file comment.
inline TriMesh<double> read_stl(const std::filesystem::path& path) {
  const io_detail::FileBytes data = io_detail::read_file(path);
  return parse_stl(data.view(), path.string());
}

/// Encodes a mesh as STL bytes. Binary: 80-byte header, float32 little-endian, facet normals by the
/// right-hand rule (zero for degenerate faces). ASCII: shortest round-trip decimal numbers (exact
/// for the mesh's scalar). Throws InputError when a face index is out of range, IoError when a
/// binary STL cannot hold the face count.
template <TriangleMesh M>
std::string encode_stl(const M& mesh, bool binary = true, std::string_view name = "<memory>") {
  using namespace io_detail;
  using S = mesh_scalar_t<M>;
  check_mesh_for_writing(mesh, name, binary);
  const std::size_t nf = num_faces(mesh);
  std::string out;
  auto normal = [&](const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c) {
    Vec3<S> n = (b - a).cross(c - a);
    const S len = n.norm();
    if (len > S(0) && std::isfinite(len)) n /= len; else n.setZero();
    return n;
  };
  if (binary) {
    if (nf > std::numeric_limits<std::uint32_t>::max())
      fail(name, "", std::to_string(nf) + " faces do not fit a binary STL's 32-bit count");
    out.reserve(84 + 50 * nf);
    std::string header = "binary STL written by toothprep (mm)";
    header.resize(80, ' ');
    out += header;
    store<std::uint32_t>(out, static_cast<std::uint32_t>(nf), false);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = face(mesh, f);
      const Vec3<S> a = vertex(mesh, std::size_t(t[0])), b = vertex(mesh, std::size_t(t[1])), c = vertex(mesh, std::size_t(t[2]));
      const Vec3<S> n = normal(a, b, c);
      for (const Vec3<S>* p : {&n, &a, &b, &c})
        for (int k = 0; k < 3; ++k) store<float>(out, static_cast<float>((*p)(k)), false);
      store<std::uint16_t>(out, 0, false);
    }
  } else {
    out.reserve(64 + 260 * nf);
    out += "solid toothprep\n";
    auto vec = [&](const Vec3<S>& p) {
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        append_number(out, static_cast<double>(p(k)));  // exact for float too
      }
      out += '\n';
    };
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = face(mesh, f);
      const Vec3<S> a = vertex(mesh, std::size_t(t[0])), b = vertex(mesh, std::size_t(t[1])), c = vertex(mesh, std::size_t(t[2]));
      out += "facet normal";
      vec(normal(a, b, c));
      out += "  outer loop\n";
      for (const Vec3<S>* p : {&a, &b, &c}) {
        out += "    vertex";
        vec(*p);
      }
      out += "  endloop\nendfacet\n";
    }
    out += "endsolid toothprep\n";
  }
  return out;
}

/// Writes a mesh (mm) as a binary (default) or ASCII STL file, replacing it; see `encode_stl`.
/// Throws IoError naming the file when it cannot be written.
template <TriangleMesh M>
void write_stl(const std::filesystem::path& path, const M& mesh, bool binary = true) {
  io_detail::write_file(path, encode_stl(mesh, binary, path.string()));
}

}  // namespace toothprep
