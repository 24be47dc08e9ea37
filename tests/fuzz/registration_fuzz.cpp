// Registration harness: parse_registration (what read_registration does with a file's text). A
// refusal must be an InputError naming the source. An accepted X_BS must be an exact rigid transform
// (finite, orthonormal rotation with determinant +1, bottom row 0 0 0 1), and written out by
// write_registration's format and read again it must give the same transform.
#include <iomanip>
#include <sstream>
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/pose/registration.hpp"

namespace toothprep_fuzz {
namespace {
constexpr std::string_view kRegistration = "registration";
constexpr std::string_view kRegistrationFile = "fuzz.txt";
}  // namespace

int registration(const std::uint8_t* data, std::size_t size) {
  Eigen::Isometry3d X;
  if (!accepted<toothprep::InputError>(kRegistration, std::string(kRegistrationFile) + ":",
                                       [&] { X = toothprep::pose::parse_registration(as_text(data, size), std::string(kRegistrationFile)); }))
    return 0;
  require_none(kRegistration, rigid_problem(X.matrix(), 1e-12));
  // The text write_registration writes (17 significant digits, mm).
  std::ostringstream out;
  out << "# units: mm\n" << std::setprecision(17);
  for (int r = 0; r < 4; ++r) out << X(r, 0) << ' ' << X(r, 1) << ' ' << X(r, 2) << ' ' << X(r, 3) << '\n';
  const Eigen::Isometry3d back = toothprep::pose::parse_registration(out.str(), "round-trip.txt");
  const double scale = 1 + X.translation().cwiseAbs().maxCoeff();
  if (!((back.linear() - X.linear()).cwiseAbs().maxCoeff() <= 1e-12) ||
      !((back.translation() - X.translation()).cwiseAbs().maxCoeff() <= 1e-12 * scale))
    violated(kRegistration, "the transform changed in a write/read round trip");
  return 0;
}

}  // namespace toothprep_fuzz
