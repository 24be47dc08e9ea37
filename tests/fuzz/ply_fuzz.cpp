// PLY harness: parse_ply_with_colours on ASCII and binary (both byte orders) input. What it accepts
// must have finite vertices, face indices in range and either no colours or one row per vertex, and
// must come back unchanged when written in ASCII and in binary and read again. validate must take it.
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/io/ply.hpp"
#include "toothprep/mesh/validate.hpp"

namespace toothprep_fuzz {
namespace {
constexpr std::string_view kPly = "ply";
constexpr std::string_view kPlyFile = "fuzz.ply";
}  // namespace

int ply(const std::uint8_t* data, std::size_t size) {
  toothprep::PlyMesh p;
  if (!accepted<toothprep::IoError>(kPly, std::string(kPlyFile) + ": ",
                                    [&] { p = toothprep::parse_ply_with_colours(as_text(data, size), kPlyFile); }))
    return 0;
  require_none(kPly, mesh_problem(p.mesh));
  if (p.has_colours() && p.colours.rows() != p.mesh.V.rows()) violated(kPly, "the colours do not have one row per vertex");
  for (const bool binary : {false, true}) {
    const std::string bytes =
        toothprep::encode_ply(p.mesh, {.binary = binary, .vertex_colours = p.has_colours() ? &p.colours : nullptr});
    const toothprep::PlyMesh back = toothprep::parse_ply_with_colours(bytes, "round-trip.ply");
    require_none(kPly, same_mesh_problem(p.mesh, back.mesh));
    if (back.colours != p.colours) violated(kPly, "the colours changed in a round trip");
  }
  (void)toothprep::validate(p.mesh);
  return 0;
}

}  // namespace toothprep_fuzz
