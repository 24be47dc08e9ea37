// OBJ harness: parse_obj. What it accepts must have finite vertices and face indices in range (also
// after negative relative indices and forward references), must come back unchanged when written and
// read again, and validate must take it.
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/io/obj.hpp"
#include "toothprep/mesh/validate.hpp"

namespace toothprep_fuzz {
namespace {
constexpr std::string_view kObj = "obj";
constexpr std::string_view kObjFile = "fuzz.obj";
}  // namespace

int obj(const std::uint8_t* data, std::size_t size) {
  toothprep::TriMesh<double> m;
  if (!accepted<toothprep::IoError>(kObj, std::string(kObjFile) + ": ", [&] { m = toothprep::parse_obj(as_text(data, size), kObjFile); }))
    return 0;
  require_none(kObj, mesh_problem(m));
  require_none(kObj, same_mesh_problem(m, toothprep::parse_obj(toothprep::encode_obj(m), "round-trip.obj")));
  (void)toothprep::validate(m);
  return 0;
}

}  // namespace toothprep_fuzz
