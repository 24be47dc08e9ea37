#pragma once
// What several design test files share: the two bundled real arches, labelled once per test
// executable, and a look-up in a design's warnings.
#include <algorithm>
#include <string>

#include "toothprep/design.hpp"
#include "toothprep/io/read_mesh.hpp"

namespace design_test {

/// The bundled real arch of `jaw` (tests/data/real/sjtu-case0-arch), FDI-labelled.
inline const toothprep::DentalArch<double>& real_arch(toothprep::Jaw jaw) {
  namespace tp = toothprep;
  const std::string dir = std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-arch/";
  static const auto lower = tp::label_dental_arch<double>(tp::read_mesh(dir + "Ref_Lower_Mesh_Tag=0.obj"), tp::Jaw::lower);
  static const auto upper = tp::label_dental_arch<double>(tp::read_mesh(dir + "Ref_Upper_Mesh_Tag=0.obj"), tp::Jaw::upper);
  return jaw == tp::Jaw::lower ? lower : upper;
}

/// True when one of the design's warnings contains `part`.
inline bool has_warning(const toothprep::CrownDesign<double>& d, const std::string& part) {
  return std::any_of(d.report.warnings.begin(), d.report.warnings.end(), [&](const std::string& w) { return w.find(part) != std::string::npos; });
}

}  // namespace design_test
