// Handpiece harness: parse_handpiece (what read_handpiece does with a file's text). A refusal must be
// an InputError naming the source. An accepted model must have a valid bur (the cutter parser's
// ranges), positive finite dimensions, parts with finite, distinct end points, a rigid X_HF, and its
// collision solids (what the safety checks and the yaw framing use) must be finite with positive
// lengths.
#include <string>

#include "fuzz/fuzz_check.hpp"
#include "toothprep/pose/handpiece.hpp"

namespace toothprep_fuzz {
namespace {

constexpr std::string_view kHandpiece = "handpiece";
constexpr std::string_view kHandpieceFile = "fuzz.json";

bool positive(double x) { return std::isfinite(x) && x > 0; }

std::string part_problem(const toothprep::pose::HandpiecePart& p) {
  if (!p.from_mm.allFinite() || !p.to_mm.allFinite()) return "part '" + p.name + "' has a non-finite end point";
  if (!(p.from_mm != p.to_mm)) return "part '" + p.name + "' has coinciding end points";
  if (p.shape == toothprep::pose::PartShape::cylinder ? !positive(p.radius_mm) : !(positive(p.width_mm) && positive(p.height_mm)))
    return "part '" + p.name + "' has a cross-section that is not positive and finite";
  return {};
}

std::string model_problem(const toothprep::pose::HandpieceModel& m) {
  const auto& tip = m.bur.tip;
  if (!positive(tip.radius_mm) || !positive(tip.flute_length_mm) || !(tip.corner_radius_mm >= 0) ||
      !(tip.half_angle_rad >= 0 && tip.half_angle_rad < 0.7853981634))
    return "the bur tip is out of the cutter parser's ranges";
  if (!positive(m.bur.shank_diameter_mm)) return "the shank diameter is not positive and finite";
  if (!(std::isfinite(m.bur.shank_exposed_length_mm) && m.bur.shank_exposed_length_mm >= 0))
    return "the exposed shank length is not finite and >= 0";
  if (!positive(m.head.diameter_mm) || !positive(m.head.height_mm)) return "a head dimension is not positive and finite";
  for (const auto* p : {&m.neck, &m.body})
    if (auto problem = part_problem(*p); !problem.empty()) return problem;
  for (const auto& p : m.extras)
    if (auto problem = part_problem(p); !problem.empty()) return problem;
  if (auto problem = rigid_problem(m.X_HF.matrix(), 1e-9); !problem.empty()) return "X_HF: " + problem;
  for (const auto& s : toothprep::pose::handpiece_solids(m)) {
    const bool finite = s.X_HP.matrix().allFinite() && std::isfinite(s.radius_mm) && std::isfinite(s.width_mm) &&
                        std::isfinite(s.height_mm) && std::isfinite(s.max_radius_from_tip_mm);
    if (!finite) return "solid '" + s.name + "' is not finite";
    if (!positive(s.length_mm)) return "solid '" + s.name + "' has a length that is not positive and finite";
    if (auto problem = rigid_problem(s.X_HP.matrix(), 1e-9); !problem.empty()) return "solid '" + s.name + "': " + problem;
  }
  return {};
}

}  // namespace

int handpiece(const std::uint8_t* data, std::size_t size) {
  toothprep::pose::HandpieceModel m;
  if (!accepted<toothprep::InputError>(kHandpiece, std::string(kHandpieceFile) + ": ", [&] {
        m = toothprep::pose::parse_handpiece(std::string(as_text(data, size)), std::string(kHandpieceFile));
      }))
    return 0;
  require_none(kHandpiece, model_problem(m));
  return 0;
}

}  // namespace toothprep_fuzz
