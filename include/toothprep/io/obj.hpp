#pragma once
/// \file
/// Wavefront OBJ reading and writing (geometry only).
///
/// Reading takes `v x y z [w]` (a trailing w or r g b colour is ignored) and `f` lines in every index
/// form (`a`, `a/b`, `a//c`, `a/b/c`), with 1-based absolute or negative relative indices (-1 is the
/// last vertex defined so far); polygons are fan-triangulated (v0, vi, vi+1). Texture coordinates,
/// normals, groups, materials, smoothing, lines and points are skipped. Line continuations ('\')
/// are not supported.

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

/// Parses OBJ content held in memory; `name` (usually the path) starts every error message, followed
/// by "line N". Throws IoError on malformed content: a bad number, a vertex with fewer than 3
/// coordinates or a non-finite one, a face with fewer than 3 vertices, an index that is 0, out of
/// range or points before the first vertex, or binary data.
inline TriMesh<double> parse_obj(std::string_view data, std::string_view name) {
  using namespace io_detail;
  if (data.empty()) fail_byte(name, 0, "file is empty");
  std::vector<double> xyz;
  std::vector<int> tri;
  xyz.reserve(data.size() / 16);
  tri.reserve(data.size() / 10);
  struct Pending { std::size_t tri_begin, tri_end; std::uint64_t line; };
  std::vector<Pending> forward;  // faces naming vertices defined later in the file
  std::vector<std::int64_t> poly;
  LineCursor lc{data};
  std::string_view line;
  while (lc.next(line)) {
    Tokens tk{line};
    const std::string_view kw = tk.next();
    if (kw.empty() || kw[0] == '#') continue;
    for (char c : kw) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f)
        fail_line(name, lc.line, "control byte in keyword " + quote(kw) + " (binary data, not a text OBJ file)");
    }
    if (kw == "v") {
      double p[3];
      int k = 0;
      for (std::string_view t = tk.next(); !t.empty(); t = tk.next(), ++k) {
        double x = 0;
        if (parse_double(t, x) != NumberStatus::ok) fail_line(name, lc.line, "bad number " + quote(t) + " in a vertex");
        if (k < 3) p[k] = x;
      }
      if (k < 3) fail_line(name, lc.line, "vertex has " + std::to_string(k) + " coordinates (needs x y z)");
      if (k > 7) fail_line(name, lc.line, "vertex has " + std::to_string(k) + " values (expected x y z [w] or x y z r g b)");
      const std::size_t index = xyz.size() / 3;
      for (double x : p)
        if (!std::isfinite(x))
          fail_line(name, lc.line, "vertex " + std::to_string(index + 1) + " has a non-finite coordinate (" + non_finite_name(x) + ")");
      if (index >= static_cast<std::size_t>(std::numeric_limits<int>::max()))
        fail_line(name, lc.line, "more vertices than a mesh can index");
      xyz.insert(xyz.end(), p, p + 3);
    } else if (kw == "f") {
      poly.clear();
      const auto nv = static_cast<std::int64_t>(xyz.size() / 3);
      bool ahead = false;
      for (std::string_view t = tk.next(); !t.empty(); t = tk.next()) {
        // a, a/b, a//c or a/b/c: the vertex index is before the first slash; the others must be integers.
        const std::size_t s1 = t.find('/');
        const std::string_view vi = t.substr(0, s1);
        std::int64_t i = 0;
        if (parse_int(vi, i) != NumberStatus::ok) fail_line(name, lc.line, "bad vertex index " + quote(t) + " in a face");
        if (s1 != std::string_view::npos) {
          const std::string_view rest = t.substr(s1 + 1);
          const std::size_t s2 = rest.find('/');
          const std::string_view a = rest.substr(0, s2);
          const std::string_view b = s2 == std::string_view::npos ? std::string_view{} : rest.substr(s2 + 1);
          std::int64_t dummy = 0;
          const bool bad = (!a.empty() && parse_int(a, dummy) != NumberStatus::ok) ||
                           (s2 != std::string_view::npos && (b.empty() || parse_int(b, dummy) != NumberStatus::ok)) ||
                           (s2 == std::string_view::npos && a.empty());
          if (bad) fail_line(name, lc.line, "bad face vertex " + quote(t) + " (expected a, a/b, a//c or a/b/c)");
        }
        if (i == 0) fail_line(name, lc.line, "vertex index 0 in a face (OBJ indices start at 1)");
        if (i < 0) {
          if (-i > nv)
            fail_line(name, lc.line, "relative vertex index " + std::to_string(i) + " points before the first vertex (" +
                                         std::to_string(nv) + " defined so far)");
          i = nv + i;
        } else {
          if (i > std::numeric_limits<int>::max())
            fail_line(name, lc.line, "vertex index " + std::to_string(i) + " out of range");
          i -= 1;
          if (i >= nv) ahead = true;
        }
        poly.push_back(i);
      }
      if (poly.size() < 3)
        fail_line(name, lc.line, "face has " + std::to_string(poly.size()) + " vertices (a face needs at least 3)");
      const std::size_t begin = tri.size();
      for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        tri.push_back(static_cast<int>(poly[0]));
        tri.push_back(static_cast<int>(poly[i]));
        tri.push_back(static_cast<int>(poly[i + 1]));
      }
      if (tri.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        fail_line(name, lc.line, "more triangles than a mesh can index");
      if (ahead) forward.push_back({begin, tri.size(), lc.line});
    }
    // vt, vn, vp, g, o, s, usemtl, mtllib, l, p and the free-form keywords are skipped.
  }
  const auto nv = static_cast<std::int64_t>(xyz.size() / 3);
  for (const Pending& p : forward)
    for (std::size_t i = p.tri_begin; i < p.tri_end; ++i)
      if (tri[i] >= nv)
        fail_line(name, p.line, "vertex index " + std::to_string(std::int64_t(tri[i]) + 1) + " out of range (the file has " +
                                    std::to_string(nv) + " vertices)");
  TriMesh<double> m;
  m.V = Eigen::Map<const MatX3<double>>(xyz.data(), static_cast<Eigen::Index>(nv), 3);
  m.F = Eigen::Map<const MatX3i>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
  return m;
}

/// Reads an OBJ file's mesh (mm); see the file comment.
inline TriMesh<double> read_obj(const std::filesystem::path& path) {
  const io_detail::FileBytes data = io_detail::read_file(path);
  return parse_obj(data.view(), path.string());
}

/// Encodes a mesh as OBJ text: `v x y z` with shortest round-trip numbers, `f a b c` 1-based.
/// Throws InputError when a face index is out of range.
template <TriangleMesh M>
std::string encode_obj(const M& mesh, std::string_view name = "<memory>") {
  using namespace io_detail;
  check_mesh_for_writing(mesh, name, false);
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  std::string out;
  out.reserve(40 + nv * 40 + nf * 24);
  out += "# written by toothprep (mm)\n";
  for (std::size_t i = 0; i < nv; ++i) {
    const auto p = vertex(mesh, i);
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_number(out, static_cast<double>(p(k)));  // exact for float too
    }
    out += '\n';
  }
  for (std::size_t f = 0; f < nf; ++f) {
    out += 'f';
    for (int v : face(mesh, f)) {
      out += ' ';
      append_number(out, static_cast<long long>(v) + 1);
    }
    out += '\n';
  }
  return out;
}

/// Writes a mesh (mm) as an OBJ file, replacing it. Throws IoError naming the file when it cannot be written.
template <TriangleMesh M>
void write_obj(const std::filesystem::path& path, const M& mesh) {
  io_detail::write_file(path, encode_obj(mesh, path.string()));
}

}  // namespace toothprep
