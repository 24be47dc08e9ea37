#pragma once
/// \file
/// PLY reading and writing: ASCII, binary little-endian and binary big-endian.
///
/// Reading takes the `vertex` element's x, y, z (any numeric type) and, when present, its red,
/// green, blue colours; and the `face` element's `vertex_indices` (or `vertex_index`) list with any
/// integer count and index types, fan-triangulating polygons. Every other element and property is
/// skipped, lists included. Element counts are checked against the bytes that follow the header
/// before anything is allocated from them.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/io/detail/common.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Per-vertex 8-bit RGB colours, #V×3 (e.g. a deviation map).
using VertexColours = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// What a PLY file holds: the mesh and, if the file has red/green/blue vertex properties, the colours
/// (#V×3; zero rows otherwise). Float colours in [0, 1] are scaled to 0..255.
struct PlyMesh {
  TriMesh<double> mesh;
  VertexColours colours;
  bool has_colours() const { return colours.rows() > 0; }
};

/// How `write_ply` encodes. Coordinates are written as float for TriMesh<float>, double otherwise;
/// faces as `list uchar int vertex_indices`.
struct PlyWriteOptions {
  bool binary = true;      ///< binary (default) or ASCII
  bool big_endian = false; ///< binary byte order
  /// Optional #V×3 colours written as uchar red, green, blue; must outlive the call.
  const VertexColours* vertex_colours = nullptr;
};

namespace io_detail {

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

inline std::optional<PlyType> ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::int8;
  if (s == "uchar" || s == "uint8") return PlyType::uint8;
  if (s == "short" || s == "int16") return PlyType::int16;
  if (s == "ushort" || s == "uint16") return PlyType::uint16;
  if (s == "int" || s == "int32") return PlyType::int32;
  if (s == "uint" || s == "uint32") return PlyType::uint32;
  if (s == "float" || s == "float32") return PlyType::float32;
  if (s == "double" || s == "float64") return PlyType::float64;
  return std::nullopt;
}
inline std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::int8: case PlyType::uint8: return 1;
    case PlyType::int16: case PlyType::uint16: return 2;
    case PlyType::int32: case PlyType::uint32: case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 0;
}
inline bool ply_integral(PlyType t) { return t != PlyType::float32 && t != PlyType::float64; }

inline double ply_load_double(PlyType t, const char* p, bool big) {
  switch (t) {
    case PlyType::int8: return load<std::int8_t>(p, big);
    case PlyType::uint8: return load<std::uint8_t>(p, big);
    case PlyType::int16: return load<std::int16_t>(p, big);
    case PlyType::uint16: return load<std::uint16_t>(p, big);
    case PlyType::int32: return load<std::int32_t>(p, big);
    case PlyType::uint32: return load<std::uint32_t>(p, big);
    case PlyType::float32: return load<float>(p, big);
    case PlyType::float64: return load<double>(p, big);
  }
  return 0;
}
/// Integer types only.
inline std::int64_t ply_load_int(PlyType t, const char* p, bool big) {
  switch (t) {
    case PlyType::int8: return load<std::int8_t>(p, big);
    case PlyType::uint8: return load<std::uint8_t>(p, big);
    case PlyType::int16: return load<std::int16_t>(p, big);
    case PlyType::uint16: return load<std::uint16_t>(p, big);
    case PlyType::int32: return load<std::int32_t>(p, big);
    case PlyType::uint32: return load<std::uint32_t>(p, big);
    default: return 0;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type{};        ///< the value type (list items for a list)
  bool is_list = false;
  PlyType count_type{};  ///< lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t header_line = 0;
  std::vector<PlyProperty> props;
  int find(std::string_view prop) const {
    for (std::size_t i = 0; i < props.size(); ++i)
      if (props[i].name == prop) return static_cast<int>(i);
    return -1;
  }
};

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  ///< first byte after end_header's newline
  std::uint64_t body_line = 0;  ///< line number of the first body line (ASCII)
};

inline PlyHeader parse_ply_header(std::string_view data, std::string_view name) {
  if (data.empty()) fail_byte(name, 0, "file is empty");
  LineCursor lc{data};
  std::string_view line;
  lc.next(line);
  {
    Tokens tk{line};
    if (tk.next() != "ply" || !tk.at_end())
      fail_line(name, 1, "not a PLY file (the first line must be 'ply', found " + quote(line) + ")");
  }
  PlyHeader h;
  bool have_format = false;
  while (true) {
    if (!lc.next(line)) fail_line(name, lc.line, "header ends without 'end_header' (truncated or not a PLY header)");
    Tokens tk{line};
    const std::string_view kw = tk.next();
    if (kw.empty() || kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      const std::string_view f = tk.next(), version = tk.next();
      if (f == "ascii") h.format = PlyFormat::ascii;
      else if (f == "binary_little_endian") h.format = PlyFormat::binary_little_endian;
      else if (f == "binary_big_endian") h.format = PlyFormat::binary_big_endian;
      else
        fail_line(name, lc.line,
                  "unknown PLY format " + quote(f) + " (expected ascii, binary_little_endian or binary_big_endian)");
      if (version != "1.0") fail_line(name, lc.line, "unsupported PLY version " + quote(version) + " (expected 1.0)");
      if (!tk.at_end()) fail_line(name, lc.line, "unexpected text after the format line's version");
      have_format = true;
    } else if (kw == "element") {
      PlyElement e;
      e.name = std::string(tk.next());
      const std::string_view cnt = tk.next();
      std::int64_t n = 0;
      if (e.name.empty() || parse_int(cnt, n) != NumberStatus::ok || n < 0 || !tk.at_end())
        fail_line(name, lc.line, "bad element line " + quote(line) + " (expected 'element <name> <count>')");
      e.count = static_cast<std::uint64_t>(n);
      e.header_line = lc.line;
      h.elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (h.elements.empty()) fail_line(name, lc.line, "property before any element");
      PlyProperty p;
      std::string_view t = tk.next();
      if (t == "list") {
        p.is_list = true;
        const std::string_view ct = tk.next(), it = tk.next();
        const auto c = ply_type(ct), i = ply_type(it);
        if (!c) fail_line(name, lc.line, "unknown list count type " + quote(ct));
        if (!i) fail_line(name, lc.line, "unknown list item type " + quote(it));
        if (!ply_integral(*c)) fail_line(name, lc.line, "list count type " + quote(ct) + " is not an integer type");
        p.count_type = *c;
        p.type = *i;
      } else {
        const auto ty = ply_type(t);
        if (!ty) fail_line(name, lc.line, "unknown property type " + quote(t));
        p.type = *ty;
      }
      p.name = std::string(tk.next());
      if (p.name.empty() || !tk.at_end()) fail_line(name, lc.line, "bad property line " + quote(line));
      h.elements.back().props.push_back(std::move(p));
    } else if (kw == "end_header") {
      if (!tk.at_end()) fail_line(name, lc.line, "unexpected text after 'end_header'");
      if (!have_format) fail_line(name, lc.line, "header has no 'format' line");
      h.body_offset = lc.pos;
      h.body_line = lc.line + 1;
      return h;
    } else {
      fail_line(name, lc.line, "unknown header keyword " + quote(kw));
    }
  }
}

/// Where the reader finds the mesh in the elements.
struct PlyLayout {
  int vertex = -1, face = -1;               // element ids
  int x = -1, y = -1, z = -1;               // property ids in the vertex element
  int red = -1, green = -1, blue = -1;
  int indices = -1;                          // property id in the face element
};

inline PlyLayout ply_layout(const PlyHeader& h, std::string_view name) {
  PlyLayout L;
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    if (h.elements[i].name == "vertex" && L.vertex < 0) L.vertex = static_cast<int>(i);
    if (h.elements[i].name == "face" && L.face < 0) L.face = static_cast<int>(i);
  }
  if (L.vertex < 0) fail_line(name, h.body_line - 1, "header declares no 'vertex' element");
  const PlyElement& v = h.elements[static_cast<std::size_t>(L.vertex)];
  if (v.count > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    fail_line(name, v.header_line, "element 'vertex' declares " + std::to_string(v.count) + " vertices, more than a mesh can index");
  auto scalar = [&](const char* p, bool required) {
    const int i = v.find(p);
    if (i < 0) {
      if (required) fail_line(name, v.header_line, std::string("element 'vertex' has no property '") + p + "'");
      return -1;
    }
    if (v.props[static_cast<std::size_t>(i)].is_list)
      fail_line(name, v.header_line, std::string("vertex property '") + p + "' is a list, expected a number");
    return i;
  };
  L.x = scalar("x", true);
  L.y = scalar("y", true);
  L.z = scalar("z", true);
  L.red = scalar("red", false);
  L.green = scalar("green", false);
  L.blue = scalar("blue", false);
  if (L.red < 0 || L.green < 0 || L.blue < 0) L.red = L.green = L.blue = -1;
  if (L.face >= 0) {
    const PlyElement& f = h.elements[static_cast<std::size_t>(L.face)];
    L.indices = f.find("vertex_indices");
    if (L.indices < 0) L.indices = f.find("vertex_index");
    if (L.indices < 0) fail_line(name, f.header_line, "element 'face' has no property 'vertex_indices'");
    const PlyProperty& p = f.props[static_cast<std::size_t>(L.indices)];
    if (!p.is_list) fail_line(name, f.header_line, "face property '" + p.name + "' is not a list");
    if (!ply_integral(p.type)) fail_line(name, f.header_line, "face property '" + p.name + "' has a non-integer index type");
  }
  return L;
}

inline std::uint8_t colour_byte(double c, PlyType t) {
  if (!std::isfinite(c)) return 0;
  if (!ply_integral(t)) c *= 255.0;
  return static_cast<std::uint8_t>(std::clamp(std::round(c), 0.0, 255.0));
}

/// Collects the mesh while the body is parsed; checks indices and coordinates.
struct PlyBuilder {
  PlyBuilder(std::string_view n, const PlyLayout& l, std::int64_t vertices) : name(n), L(l), nv(vertices) {}
  std::string_view name;
  const PlyLayout& L;
  std::int64_t nv = 0;  ///< declared vertex count
  std::vector<double> xyz;
  std::vector<int> tri;
  std::vector<std::uint8_t> rgb;
  std::vector<std::int64_t> poly;  ///< scratch

  bool binary = false;  ///< places are "byte N" (binary) or "line N" (ASCII)
  std::string place(std::uint64_t where) const { return binary ? at_byte(where) : at_line(where); }

  void vertex(std::uint64_t index, const double* values, const PlyType* types, std::uint64_t where) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(values[k]))
        fail(name, place(where), "vertex " + std::to_string(index) + " has a non-finite coordinate (" + non_finite_name(values[k]) + ")");
    xyz.insert(xyz.end(), values, values + 3);
    if (L.red >= 0)
      for (int k = 3; k < 6; ++k) rgb.push_back(colour_byte(values[k], types[k]));
  }
  void face(std::uint64_t index, std::uint64_t where) {
    if (poly.size() < 3)
      fail(name, place(where), "face " + std::to_string(index) + " has " + std::to_string(poly.size()) + " vertices (a face needs at least 3)");
    for (std::int64_t v : poly) {
      if (v < 0) fail(name, place(where), "face " + std::to_string(index) + " has a negative vertex index " + std::to_string(v));
      if (v >= nv)
        fail(name, place(where), "face " + std::to_string(index) + " has vertex index " + std::to_string(v) +
                              " out of range (the file declares " + std::to_string(nv) + " vertices)");
    }
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
      tri.push_back(static_cast<int>(poly[0]));
      tri.push_back(static_cast<int>(poly[i]));
      tri.push_back(static_cast<int>(poly[i + 1]));
    }
    if (tri.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      fail(name, place(where), "more triangles than a mesh can index");
  }
  PlyMesh finish() {
    PlyMesh out;
    const auto n = static_cast<Eigen::Index>(xyz.size() / 3);
    out.mesh.V = Eigen::Map<const MatX3<double>>(xyz.data(), n, 3);
    out.mesh.F = Eigen::Map<const MatX3i>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
    if (!rgb.empty()) out.colours = Eigen::Map<const VertexColours>(rgb.data(), n, 3);
    return out;
  }
};

inline PlyMesh parse_ply_binary(std::string_view data, std::string_view name, const PlyHeader& h, const PlyLayout& L) {
  const bool big = h.format == PlyFormat::binary_big_endian;
  PlyBuilder b(name, L, static_cast<std::int64_t>(h.elements[static_cast<std::size_t>(L.vertex)].count));
  b.binary = true;
  std::size_t pos = h.body_offset;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.props.empty() || e.count == 0) continue;
    std::size_t min_size = 0;
    for (const PlyProperty& p : e.props) min_size += p.is_list ? ply_size(p.count_type) : ply_size(p.type);
    const std::size_t remaining = data.size() - pos;
    if (e.count > remaining / min_size)
      fail_byte(name, pos,
                "element '" + e.name + "' declares " + std::to_string(e.count) + " entries of at least " +
                    std::to_string(min_size) + " bytes but only " + std::to_string(remaining) +
                    " bytes remain (truncated PLY or wrong count)");
    const bool is_vertex = static_cast<int>(ei) == L.vertex, is_face = static_cast<int>(ei) == L.face;
    if (is_vertex) {
      b.xyz.reserve(3 * e.count);
      if (L.red >= 0) b.rgb.reserve(3 * e.count);
    }
    if (is_face) b.tri.reserve(3 * e.count);
    const int slot[6] = {L.x, L.y, L.z, L.red, L.green, L.blue};
    double values[6] = {0, 0, 0, 0, 0, 0};
    PlyType types[6] = {};
    for (std::uint64_t k = 0; k < e.count; ++k) {
      const std::size_t entry_start = pos;
      auto need = [&](std::size_t n) {
        if (data.size() - pos < n)
          fail_byte(name, pos,
                    "file ends inside element '" + e.name + "' entry " + std::to_string(k) + " of " +
                        std::to_string(e.count) + " (truncated PLY)");
      };
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        if (!p.is_list) {
          const std::size_t sz = ply_size(p.type);
          need(sz);
          if (is_vertex)
            for (int s = 0; s < 6; ++s)
              if (slot[s] == static_cast<int>(pi)) {
                values[s] = ply_load_double(p.type, data.data() + pos, big);
                types[s] = p.type;
              }
          pos += sz;
          continue;
        }
        const std::size_t csz = ply_size(p.count_type);
        need(csz);
        const std::int64_t n = ply_load_int(p.count_type, data.data() + pos, big);
        if (n < 0) fail_byte(name, pos, "element '" + e.name + "' entry " + std::to_string(k) + " has a negative list length");
        pos += csz;
        const std::size_t isz = ply_size(p.type);
        if (static_cast<std::uint64_t>(n) > (data.size() - pos) / isz) need(data.size() - pos + 1);
        if (is_face && static_cast<int>(pi) == L.indices) {
          b.poly.clear();
          for (std::int64_t i = 0; i < n; ++i) b.poly.push_back(ply_load_int(p.type, data.data() + pos + std::size_t(i) * isz, big));
          pos += std::size_t(n) * isz;
          b.face(k, entry_start);
        } else {
          pos += std::size_t(n) * isz;
        }
      }
      if (is_vertex) b.vertex(k, values, types, entry_start);
    }
  }
  return b.finish();
}

inline PlyMesh parse_ply_ascii(std::string_view data, std::string_view name, const PlyHeader& h, const PlyLayout& L) {
  PlyBuilder b(name, L, static_cast<std::int64_t>(h.elements[static_cast<std::size_t>(L.vertex)].count));
  LineCursor lc{data, h.body_offset, h.body_line - 1};
  std::string_view line;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.count == 0 || e.props.empty()) continue;
    // Every entry takes a line of at least one character and a newline (the last may lack it).
    const std::size_t remaining = data.size() - lc.pos;
    if (e.count > remaining / 2 + 1)
      fail_line(name, e.header_line,
                "element '" + e.name + "' declares " + std::to_string(e.count) + " entries but only " +
                    std::to_string(remaining) + " bytes remain (truncated PLY or wrong count)");
    const bool is_vertex = static_cast<int>(ei) == L.vertex, is_face = static_cast<int>(ei) == L.face;
    if (is_vertex) {
      b.xyz.reserve(3 * e.count);
      if (L.red >= 0) b.rgb.reserve(3 * e.count);
    }
    if (is_face) b.tri.reserve(3 * e.count);
    const int slot[6] = {L.x, L.y, L.z, L.red, L.green, L.blue};
    double values[6] = {0, 0, 0, 0, 0, 0};
    PlyType types[6] = {};
    for (std::uint64_t k = 0; k < e.count; ++k) {
      Tokens tk{};
      do {
        if (!lc.next(line))
          fail_line(name, lc.line,
                    "file ends before element '" + e.name + "' entry " + std::to_string(k) + " of " +
                        std::to_string(e.count) + " (truncated PLY)");
        tk = Tokens{line};
      } while (tk.at_end());  // blank lines are skipped
      // Messages are built only on failure.
      auto token = [&](const PlyProperty& p, const char* part) {
        const std::string_view t = tk.next();
        if (t.empty())
          fail_line(name, lc.line,
                    "element '" + e.name + "' entry " + std::to_string(k) + " ends before the " + part + "property '" +
                        p.name + "' (too few values)");
        return t;
      };
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        if (!p.is_list) {
          const std::string_view t = token(p, "");
          double x = 0;
          std::int64_t i = 0;
          const bool okay = ply_integral(p.type) ? parse_int(t, i) == NumberStatus::ok : parse_double(t, x) == NumberStatus::ok;
          if (!okay) fail_line(name, lc.line, "bad number " + quote(t) + " for property '" + p.name + "' of element '" + e.name + "'");
          if (ply_integral(p.type)) x = static_cast<double>(i);
          else if (p.type == PlyType::float32 && std::abs(x) <= double(std::numeric_limits<float>::max()))
            x = static_cast<double>(static_cast<float>(x));  // the value the file's float denotes
          if (is_vertex)
            for (int s = 0; s < 6; ++s)
              if (slot[s] == static_cast<int>(pi)) {
                values[s] = x;
                types[s] = p.type;
              }
          continue;
        }
        const std::string_view ct = token(p, "list length of ");
        std::int64_t n = 0;
        if (parse_int(ct, n) != NumberStatus::ok || n < 0)
          fail_line(name, lc.line, "bad list length " + quote(ct) + " for property '" + p.name + "'");
        if (static_cast<std::uint64_t>(n) > line.size())
          fail_line(name, lc.line, "list length " + std::to_string(n) + " of '" + p.name + "' exceeds the values on the line");
        const bool keep = is_face && static_cast<int>(pi) == L.indices;
        if (keep) b.poly.clear();
        for (std::int64_t i = 0; i < n; ++i) {
          const std::string_view t = token(p, "list items of ");
          std::int64_t iv = 0;
          double dv = 0;
          const bool okay = ply_integral(p.type) ? parse_int(t, iv) == NumberStatus::ok : parse_double(t, dv) == NumberStatus::ok;
          if (!okay) fail_line(name, lc.line, "bad number " + quote(t) + " in list '" + p.name + "'");
          if (keep) b.poly.push_back(iv);
        }
        if (keep) b.face(k, lc.line);
      }
      if (!tk.at_end())
        fail_line(name, lc.line,
                  "element '" + e.name + "' entry " + std::to_string(k) + " has extra values " + quote(tk.rest) +
                      " after its last property");
      if (is_vertex) b.vertex(k, values, types, lc.line);
    }
  }
  while (lc.next(line)) {
    Tokens tk{line};
    if (!tk.at_end()) fail_line(name, lc.line, "unexpected data " + quote(tk.rest) + " after the last element");
  }
  return b.finish();
}

}  // namespace io_detail

/// Parses PLY content held in memory; `name` (usually the path) starts every error message, followed
/// by "line N" (header, ASCII body) or "byte N" (binary body). Throws IoError on malformed content.
inline PlyMesh parse_ply_with_colours(std::string_view data, std::string_view name) {
  using namespace io_detail;
  const PlyHeader h = parse_ply_header(data, name);
  const PlyLayout L = ply_layout(h, name);
  return h.format == PlyFormat::ascii ? parse_ply_ascii(data, name, h, L) : parse_ply_binary(data, name, h, L);
}

/// Reads a PLY file with its vertex colours, if any.
inline PlyMesh read_ply_with_colours(const std::filesystem::path& path) {
  const io_detail::FileBytes data = io_detail::read_file(path);
  return parse_ply_with_colours(data.view(), path.string());
}

/// Reads a PLY file's mesh (mm); see the file comment.
inline TriMesh<double> read_ply(const std::filesystem::path& path) { return read_ply_with_colours(path).mesh; }

/// Encodes a mesh as PLY bytes; see `PlyWriteOptions`. Throws InputError when a face index is out of
/// range or the colours do not have one row per vertex.
template <TriangleMesh M>
std::string encode_ply(const M& mesh, const PlyWriteOptions& opt = {}, std::string_view name = "<memory>") {
  using namespace io_detail;
  using S = mesh_scalar_t<M>;
  check_mesh_for_writing(mesh, name, std::is_same_v<S, float>);
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  const VertexColours* col = opt.vertex_colours;
  if (col && static_cast<std::size_t>(col->rows()) != nv)
    throw InputError(std::string(name) + ": " + std::to_string(col->rows()) + " vertex colours for " + std::to_string(nv) + " vertices");
  constexpr bool single = std::is_same_v<S, float>;
  using Out = std::conditional_t<single, float, double>;
  const char* type = single ? "float" : "double";
  std::string out;
  out += "ply\nformat ";
  out += !opt.binary ? "ascii" : opt.big_endian ? "binary_big_endian" : "binary_little_endian";
  out += " 1.0\ncomment written by toothprep (mm)\nelement vertex ";
  out += std::to_string(nv);
  for (const char* c : {"x", "y", "z"}) out += std::string("\nproperty ") + type + " " + c;
  if (col) out += "\nproperty uchar red\nproperty uchar green\nproperty uchar blue";
  out += "\nelement face " + std::to_string(nf) + "\nproperty list uchar int vertex_indices\nend_header\n";
  if (opt.binary) {
    out.reserve(out.size() + nv * (3 * sizeof(Out) + (col ? 3 : 0)) + nf * 13);
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3<S> p = vertex(mesh, i);
      for (int k = 0; k < 3; ++k) store<Out>(out, static_cast<Out>(p(k)), opt.big_endian);
      if (col)
        for (int k = 0; k < 3; ++k) out += static_cast<char>((*col)(static_cast<Eigen::Index>(i), k));
    }
    for (std::size_t f = 0; f < nf; ++f) {
      out += static_cast<char>(3);
      for (int v : face(mesh, f)) store<std::int32_t>(out, v, opt.big_endian);
    }
  } else {
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3<S> p = vertex(mesh, i);
      for (int k = 0; k < 3; ++k) {
        if (k) out += ' ';
        append_number(out, static_cast<Out>(p(k)));
      }
      if (col)
        for (int k = 0; k < 3; ++k) {
          out += ' ';
          append_number(out, static_cast<long long>((*col)(static_cast<Eigen::Index>(i), k)));
        }
      out += '\n';
    }
    for (std::size_t f = 0; f < nf; ++f) {
      out += '3';
      for (int v : face(mesh, f)) {
        out += ' ';
        append_number(out, static_cast<long long>(v));
      }
      out += '\n';
    }
  }
  return out;
}

/// Writes a mesh (mm) as a PLY file, replacing it; see `PlyWriteOptions`. Throws IoError naming
/// the file when it cannot be written.
template <TriangleMesh M>
void write_ply(const std::filesystem::path& path, const M& mesh, const PlyWriteOptions& opt = {}) {
  io_detail::write_file(path, encode_ply(mesh, opt, path.string()));
}

}  // namespace toothprep
