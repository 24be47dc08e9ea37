// Builds against toothprep::core alone (no FCL): the installed headers, version.hpp, the Clipper-based
// offset of planning/ (so the polygon library links), and the installed bur catalogue.
#include <toothprep/contact/bur_catalogue.hpp>
#include <toothprep/mesh.hpp>
#include <toothprep/planning/offset.hpp>
#include <toothprep/version.hpp>

#include <cstdio>
#include <cstring>

int main() {
  static_assert(TOOTHPREP_VERSION_NUMBER >= 100, "version.hpp");
  if (toothprep::version_string != EXPECTED_VERSION) {
    std::printf("version.hpp says %s, the package %s\n", TOOTHPREP_VERSION_STRING, EXPECTED_VERSION);
    return 1;
  }
  const auto cat = toothprep::read_bur_catalogue(BURS_JSON);
  const auto bur = toothprep::resolve_bur(cat, "856-016");
  if (bur.code != "856-016") return 1;
  // A 10 mm square offset inwards by 1 mm with Clipper: the area of an 8 mm square.
  toothprep::MatX3<double> sq(4, 3);
  sq << 0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0;
  const auto off = toothprep::offset_loop_inward(sq, 1.0);
  if (!off.ok || off.area_mm2 < 63.9 || off.area_mm2 > 64.1) {
    std::printf("offset area %.4f, expected 64\n", off.area_mm2);
    return 1;
  }
  std::puts("toothprep core consumer ok");
  return 0;
}
