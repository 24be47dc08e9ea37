#pragma once
/// \file
/// The four tooth kinds the planner distinguishes; they change the frame origin and the path strategy.

#include <string>
#include <string_view>

#include "toothprep/core/error.hpp"

namespace toothprep {

enum class ToothKind { molar, premolar, canine, incisor };

/// Posterior teeth (molars, premolars) have an occlusal surface planned by drop-cutter.
constexpr bool is_posterior(ToothKind k) { return k == ToothKind::molar || k == ToothKind::premolar; }

inline std::string_view to_string(ToothKind k) {
  switch (k) {
    case ToothKind::molar: return "molar";
    case ToothKind::premolar: return "premolar";
    case ToothKind::canine: return "canine";
    case ToothKind::incisor: return "incisor";
  }
  return "unknown";
}

/// Parses "molar", "premolar", "canine" or "incisor"; throws InputError naming the bad word.
inline ToothKind parse_tooth_kind(std::string_view s) {
  if (s == "molar") return ToothKind::molar;
  if (s == "premolar") return ToothKind::premolar;
  if (s == "canine") return ToothKind::canine;
  if (s == "incisor") return ToothKind::incisor;
  throw InputError("unknown tooth kind '" + std::string(s) + "': expected molar, premolar, canine or incisor");
}

}  // namespace toothprep
