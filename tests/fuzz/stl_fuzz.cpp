// STL harness: parse_stl (binary and ASCII) on the input as given, and on the same bytes with the
// binary triangle count at byte 80 rewritten to match the size, so that every input also drives
// the binary body parser. A binary file is checked against a decoder written here (the 9 floats of
// each triangle at 84 + 50 f + 12); an ASCII file must start with "solid", give a soup of finite
// vertices and write back to the same soup. Then read_mesh's weld (and the dropping variant) and
// validate must cope with whatever the reader accepted.
#include <bit>
#include <cstring>
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/io/stl.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/mesh/weld.hpp"

namespace toothprep_fuzz {
namespace {

constexpr std::string_view kStl = "stl";
constexpr std::string_view kStlFile = "fuzz.stl";

std::string soup_problem(const toothprep::TriMesh<double>& m) {
  if (m.V.rows() != 3 * m.F.rows()) return "a soup needs 3 vertices per face";
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int j = 0; j < 3; ++j)
      if (m.F(f, j) != 3 * f + j) return "face " + std::to_string(f) + " is not (3f, 3f+1, 3f+2)";
  return mesh_problem(m);
}

/// read_mesh welds an STL soup; the weld and validate must take every mesh the reader returns.
void check_weld(const toothprep::TriMesh<double>& m) {
  const auto w = toothprep::weld(m, toothprep::WeldOptions<double>{});
  require_none(kStl, mesh_problem(w));
  if (w.V.rows() > m.V.rows() || w.F.rows() != m.F.rows()) violated(kStl, "weld added vertices or changed the face count");
  const auto d = toothprep::weld_with_map(m, {.drop_degenerate_faces = true});
  require_none(kStl, mesh_problem(d.mesh));
  if (d.mesh.F.rows() + d.num_dropped_faces != m.F.rows()) violated(kStl, "dropped + kept faces != input faces");
  if (d.vertex_map.size() != std::size_t(m.V.rows())) violated(kStl, "the vertex map has the wrong length");
  for (int v : d.vertex_map)
    if (v < 0 || v >= d.mesh.V.rows()) violated(kStl, "the vertex map points outside the welded mesh");
  (void)toothprep::validate(w);
}

/// `bytes` has exactly 84 + 50 n bytes: the reader must agree with the decoder here.
void check_binary(std::string_view bytes) {
  static_assert(std::endian::native == std::endian::little, "the decoder below reads little-endian floats");
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  std::uint64_t first_bad = 0;
  std::string first_bad_what;
  for (std::uint32_t f = 0; f < n && first_bad_what.empty(); ++f)
    for (int j = 0; j < 3 && first_bad_what.empty(); ++j)
      for (int k = 0; k < 3; ++k) {
        const std::size_t at = 84 + 50 * std::size_t(f) + 12 + 12 * std::size_t(j) + 4 * std::size_t(k);
        float x;
        std::memcpy(&x, bytes.data() + at, 4);
        if (!std::isfinite(x)) {
          first_bad = at;
          first_bad_what = "triangle " + std::to_string(f) + " vertex " + std::to_string(j) + " has a non-finite coordinate";
          break;
        }
      }
  toothprep::TriMesh<double> m;
  std::string message;
  const bool ok =
      accepted<toothprep::IoError>(kStl, std::string(kStlFile) + ": byte ", [&] { m = toothprep::parse_stl(bytes, kStlFile); }, &message);
  if (!first_bad_what.empty()) {
    const std::string expected = std::string(kStlFile) + ": byte " + std::to_string(first_bad) + ": " + first_bad_what;
    if (ok) violated(kStl, "accepted a binary STL with a non-finite coordinate at byte " + std::to_string(first_bad));
    if (!message.starts_with(expected)) violated(kStl, "refused with '" + message + "', expected '" + expected + "'");
    return;
  }
  if (!ok) violated(kStl, "refused a binary STL of " + std::to_string(n) + " finite triangles");
  require_none(kStl, soup_problem(m));
  if (m.F.rows() != Eigen::Index(n)) violated(kStl, "binary STL: the face count is not the header's");
  for (std::uint32_t f = 0; f < n; ++f)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        float x;
        std::memcpy(&x, bytes.data() + 84 + 50 * std::size_t(f) + 12 + 12 * std::size_t(j) + 4 * std::size_t(k), 4);
        if (m.V(3 * Eigen::Index(f) + j, k) != double(x)) violated(kStl, "binary STL: a coordinate differs from the file's float");
      }
  check_weld(m);
}

bool starts_with_solid(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n' || s[i] == '\f' || s[i] == '\v')) ++i;
  return s.size() - i >= 5 && toothprep::io_detail::iequals(s.substr(i, 5), "solid");
}

void check_any(std::string_view bytes) {
  if (bytes.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (84 + 50 * std::uint64_t(n) == bytes.size()) return check_binary(bytes);
  }
  toothprep::TriMesh<double> m;
  if (!accepted<toothprep::IoError>(kStl, std::string(kStlFile) + ": ", [&] { m = toothprep::parse_stl(bytes, kStlFile); })) return;
  // Not sized as a binary STL, so it was read as ASCII.
  if (!starts_with_solid(bytes)) violated(kStl, "accepted a file that is neither a sized binary STL nor starts with 'solid'");
  require_none(kStl, soup_problem(m));
  const auto back = toothprep::parse_stl(toothprep::encode_stl(m, /*binary=*/false), "round-trip.stl");
  require_none(kStl, same_mesh_problem(m, back));
  check_weld(m);
}

}  // namespace

int stl(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = as_text(data, size);
  check_any(bytes);
  if (size >= 84) {
    const std::uint32_t n = static_cast<std::uint32_t>((size - 84) / 50);
    std::string sized(bytes.substr(0, 84 + 50 * std::size_t(n)));
    std::memcpy(sized.data() + 80, &n, 4);
    if (sized != bytes) check_binary(sized);
  }
  return 0;
}

}  // namespace toothprep_fuzz
