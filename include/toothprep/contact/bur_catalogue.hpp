#pragma once
/// \file
/// The bur catalogue: common crown-preparation burs under the codes clinicians use (figure number and
/// ISO 6360 size, e.g. `856-016`), each mapped onto a `CutterSpec` the contact kernels model exactly.
/// The catalogue is a JSON document (`data/burs.json`, installed as `share/toothprep/burs.json`):
///
///     { "format": "toothprep-bur-catalogue", "format_version": 1,
///       "shapes": [ { "figure": "856", "iso_shape": "198", "name": "round-end taper", "kind": "taper_round",
///                     "working_length_mm": 8.0, "half_angle_deg": 2.0, "sizes": ["012", "014", ...] }, ... ],
///       "aliases": [ { "code": "SF-10", "bur": "flat:d=1.0,l=4.0" } ] }
///
/// Mapping (D = size / 10 mm, the largest diameter of the working part; L = working length; α = half angle):
///   flat         radius D/2, flute L
///   ball         radius D/2, flute L (a round bur: L = D/2, its lower hemisphere)
///   bull         radius D/2, corner radius rc, flute L
///   taper_flat   tip radius D/2 − L·tan α, so the radius at the top of the flute is D/2
///   taper_round  tip sphere radius (D/2 − L·tan α)·cos α / (1 − sin α), the same condition
/// so every entry's largest radius is exactly D/2.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep {

inline constexpr const char* kBurCatalogueFormat = "toothprep-bur-catalogue";
inline constexpr int kBurCatalogueFormatVersion = 1;

/// One bur shape of the catalogue with the sizes it comes in.
struct BurShape {
  std::string figure;             ///< manufacturer-style shape code, e.g. "856"
  std::string iso_shape;          ///< ISO 6360 shape group, e.g. "198"
  std::string name;               ///< e.g. "round-end taper"
  std::string use;                ///< what clinicians use it for
  CutterKind kind = CutterKind::flat;
  std::optional<double> working_length_mm;  ///< absent for round burs (flute = radius)
  double half_angle_deg = 0;      ///< tapers
  double corner_radius_mm = 0;    ///< bull
  std::vector<std::string> sizes; ///< ISO size codes, e.g. "016" = 1.6 mm
};

/// A code that stands for an explicit cutter description (e.g. "SF-10" → "flat:d=1.0,l=4.0").
struct BurAlias {
  std::string code, bur, about;
};

struct BurCatalogue {
  std::vector<BurShape> shapes;
  std::vector<BurAlias> aliases;
  std::string source;  ///< the file (or name) it was read from, for messages
};

/// A resolved bur: the cutter and how to name it.
struct Bur {
  CutterSpec spec;
  std::string code;   ///< canonical catalogue code ("856-016", "SF-10") or the cutter description given
  std::string label;  ///< e.g. "856-016 round-end taper, Ø1.6 mm, 8.0 mm long"
  const BurShape* shape = nullptr;  ///< the catalogue entry, if any
};

namespace detail {

inline std::string bur_lower(std::string_view s) {
  std::string o(s);
  for (char& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

/// "round-end taper, long" → "round-end-taper-long"
inline std::string bur_slug(std::string_view name) {
  std::string o;
  for (char c : bur_lower(name)) {
    if (std::isalnum(static_cast<unsigned char>(c))) o += c;
    else if (!o.empty() && o.back() != '-') o += '-';
  }
  while (!o.empty() && o.back() == '-') o.pop_back();
  return o;
}

inline std::string bur_num(double v, int prec) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

inline CutterKind bur_kind(const std::string& k, const std::string& where) {
  if (k == "flat") return CutterKind::flat;
  if (k == "ball") return CutterKind::ball;
  if (k == "bull") return CutterKind::bull;
  if (k == "taper_flat") return CutterKind::taper_flat;
  if (k == "taper_round") return CutterKind::taper_round;
  throw InputError(where + ": unknown kind '" + k + "' (flat, ball, bull, taper_flat, taper_round)");
}

inline const char* bur_kind_words(CutterKind k) {
  switch (k) {
    case CutterKind::flat: return "flat-end cylinder";
    case CutterKind::ball: return "ball-end cylinder";
    case CutterKind::bull: return "corner-radius cylinder";
    case CutterKind::taper_flat: return "flat-end taper";
    case CutterKind::taper_round: return "round-end taper";
  }
  return "cutter";
}

}  // namespace detail

/// Parses a catalogue document. Throws InputError naming `source` and the entry on a wrong format tag,
/// an unsupported version, a missing or mistyped field, or dimensions that give no valid cutter.
inline BurCatalogue parse_bur_catalogue(std::string_view json_text, const std::string& source) {
  const auto j = nlohmann::json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(source + ": not a JSON object (a bur catalogue was expected)");
  if (j.value("format", std::string()) != kBurCatalogueFormat)
    throw InputError(source + ": \"format\" is not \"" + std::string(kBurCatalogueFormat) + "\"");
  if (!j.contains("format_version") || !j["format_version"].is_number_integer() || j["format_version"].get<int>() < 1 ||
      j["format_version"].get<int>() > kBurCatalogueFormatVersion)
    throw InputError(source + ": unsupported \"format_version\" " + (j.contains("format_version") ? j["format_version"].dump() : "(missing)") +
                     " (this reader knows 1.." + std::to_string(kBurCatalogueFormatVersion) + ")");
  BurCatalogue cat;
  cat.source = source;
  if (!j.contains("shapes") || !j["shapes"].is_array()) throw InputError(source + ": \"shapes\" must be an array");
  for (const auto& e : j["shapes"]) {
    const std::string where = source + ": shape " + (e.is_object() && e.contains("figure") ? e["figure"].dump() : "?");
    try {
      BurShape s;
      s.figure = e.at("figure").get<std::string>();
      s.iso_shape = e.value("iso_shape", std::string());
      s.name = e.at("name").get<std::string>();
      s.use = e.value("use", std::string());
      s.kind = detail::bur_kind(e.at("kind").get<std::string>(), where);
      if (e.contains("working_length_mm")) s.working_length_mm = e["working_length_mm"].get<double>();
      s.half_angle_deg = e.value("half_angle_deg", 0.0);
      s.corner_radius_mm = e.value("corner_radius_mm", 0.0);
      s.sizes = e.at("sizes").get<std::vector<std::string>>();
      if (s.sizes.empty()) throw InputError(where + ": no sizes");
      cat.shapes.push_back(std::move(s));
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(where + ": " + ex.what());
    }
  }
  if (j.contains("aliases")) {
    for (const auto& e : j["aliases"]) {
      try {
        cat.aliases.push_back({e.at("code").get<std::string>(), e.at("bur").get<std::string>(), e.value("about", std::string())});
      } catch (const nlohmann::json::exception& ex) {
        throw InputError(source + ": alias " + e.dump() + ": " + ex.what());
      }
    }
  }
  return cat;
}

/// Reads a catalogue file; IoError when it cannot be read, InputError (as above) when it is malformed.
inline BurCatalogue read_bur_catalogue(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw IoError(file.string() + ": cannot open the bur catalogue");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_bur_catalogue(text, file.string());
}

/// The cutter of a catalogue shape in size `size` (e.g. "016"); InputError if the size is not a
/// number or gives no valid cutter (e.g. a taper too long for its diameter).
inline CutterSpec bur_spec(const BurShape& s, std::string_view size) {
  int tenths = 0;
  for (char c : size) {
    if (!std::isdigit(static_cast<unsigned char>(c))) throw InputError("bur size '" + std::string(size) + "' is not an ISO size code (e.g. 016)");
    tenths = tenths * 10 + (c - '0');
  }
  const double D = tenths / 10.0;
  const double L = s.working_length_mm ? *s.working_length_mm : D / 2;
  const double a = s.half_angle_deg * 3.14159265358979323846 / 180.0;
  CutterSpec c;
  c.kind = s.kind;
  c.flute_length_mm = L;
  switch (s.kind) {
    case CutterKind::flat:
    case CutterKind::ball: c.radius_mm = D / 2; break;
    case CutterKind::bull:
      c.radius_mm = D / 2;
      c.corner_radius_mm = s.corner_radius_mm;
      break;
    case CutterKind::taper_flat:
      c.radius_mm = D / 2 - L * std::tan(a);
      c.half_angle_rad = a;
      break;
    case CutterKind::taper_round:
      c.radius_mm = (D / 2 - L * std::tan(a)) * std::cos(a) / (1 - std::sin(a));
      c.half_angle_rad = a;
      break;
  }
  if (s.kind == CutterKind::ball) c.corner_radius_mm = c.radius_mm;
  if (s.kind == CutterKind::taper_round) c.corner_radius_mm = c.radius_mm;
  if (!(c.radius_mm > 0) || !(c.flute_length_mm > 0) || c.corner_radius_mm < 0 || c.corner_radius_mm > c.radius_mm + 1e-12 ||
      !(c.half_angle_rad >= 0 && c.half_angle_rad < 3.14159265358979323846 / 4))
    throw InputError("bur " + s.figure + "-" + std::string(size) + ": the catalogue's dimensions give no valid cutter");
  return c;
}

/// A one-line description of a cutter in clinicians' terms, e.g. "flat-end cylinder Ø1.0 mm, 4.0 mm long"
/// or "round-end taper Ø1.6 mm at the top (tip Ø1.08 mm, 2.0° half angle), 8.0 mm long".
inline std::string describe_cutter(const CutterSpec& c) {
  using detail::bur_num;
  const double L = c.flute_length_mm;
  std::string s = detail::bur_kind_words(c.kind);
  switch (c.kind) {
    case CutterKind::flat:
    case CutterKind::ball: s += " Ø" + bur_num(2 * c.radius_mm, 2) + " mm"; break;
    case CutterKind::bull: s += " Ø" + bur_num(2 * c.radius_mm, 2) + " mm, corner radius " + bur_num(c.corner_radius_mm, 2) + " mm"; break;
    case CutterKind::taper_flat:
      s += " Ø" + bur_num(2 * (c.radius_mm + L * std::tan(c.half_angle_rad)), 2) + " mm at the top (tip Ø" + bur_num(2 * c.radius_mm, 2) +
           " mm, " + bur_num(c.half_angle_rad * 180 / 3.14159265358979323846, 1) + "° half angle)";
      break;
    case CutterKind::taper_round: {
      const double rb = c.corner_radius_mm > 0 ? c.corner_radius_mm : c.radius_mm, a = c.half_angle_rad;
      const double top = rb * std::cos(a) + (L - rb * (1 - std::sin(a))) * std::tan(a);
      s += " Ø" + bur_num(2 * top, 2) + " mm at the top (tip radius " + bur_num(rb, 2) + " mm, " + bur_num(a * 180 / 3.14159265358979323846, 1) +
           "° half angle)";
      break;
    }
  }
  return s + ", " + bur_num(L, 1) + " mm long";
}

/// Every catalogue code in canonical form ("801-010", …, "SF-10").
inline std::vector<std::string> bur_codes(const BurCatalogue& cat) {
  std::vector<std::string> out;
  for (const auto& s : cat.shapes)
    for (const auto& z : s.sizes) out.push_back(s.figure + "-" + z);
  for (const auto& a : cat.aliases) out.push_back(a.code);
  return out;
}

/// The valid choices, for messages: "801 round (010, 012, …); … ; aliases SF-10".
inline std::string bur_choices(const BurCatalogue& cat) {
  std::string o;
  for (const auto& s : cat.shapes) {
    o += (o.empty() ? "" : "; ") + s.figure + " " + s.name + " (";
    for (std::size_t i = 0; i < s.sizes.size(); ++i) o += (i ? ", " : "") + s.sizes[i];
    o += ")";
  }
  for (const auto& a : cat.aliases) o += "; " + a.code;
  return o;
}

/// Resolves what a user typed for a bur: a cutter description `kind:key=value,…` (see
/// `parse_cutter_spec`) or a catalogue code, case-insensitive, with '-', '.', '/' or spaces between its
/// parts: `856-016`, `856.314.016` (figure, shank, size), `6856-016` or `G856-016` (grit prefixes),
/// `856XC-016`, the ISO 6360 number `806 314 198 524 016`, `round-end-taper-016` (a name that is not
/// unique lists the figures it could be), or an alias such as `SF-10`. Throws InputError with the valid
/// choices when nothing matches.
inline Bur resolve_bur(const BurCatalogue& cat, std::string_view text) {
  using detail::bur_lower;
  const std::string t(text);
  const std::string kind = t.substr(0, t.find(':'));
  for (const char* k : {"flat", "ball", "bull", "taper_flat", "taper_round"})
    if (kind == k) {
      Bur b;
      b.spec = parse_cutter_spec(t);
      b.code = t;
      b.label = describe_cutter(b.spec);
      return b;
    }
  const std::string low = bur_lower(t);
  for (const auto& a : cat.aliases)
    if (bur_lower(a.code) == low) {
      Bur b;
      b.spec = parse_cutter_spec(a.bur);
      b.code = a.code;
      b.label = a.code + " " + describe_cutter(b.spec);
      return b;
    }
  const auto fail = [&](const std::string& why) -> Bur {
    throw InputError("bur '" + t + "': " + why + ". The catalogue (" + cat.source + ") has: " + bur_choices(cat) +
                     ". Give FIGURE-SIZE (e.g. 856-016) or describe the bur: flat:d=1.0,l=4.0 | ball:d=.. | bull:d=..,rc=.. | "
                     "taper_flat:d=..,angle=.. | taper_round:d=..,angle=..");
  };
  // Split into groups of letters/digits.
  std::vector<std::string> parts;
  std::string cur;
  for (char c : low) {
    if (c == '-' || c == '.' || c == '/' || c == ' ' || c == '_' || c == ':') {
      if (!cur.empty()) parts.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  if (parts.size() < 2) return fail("not a catalogue code (FIGURE-SIZE) or a cutter description");
  const std::string size = parts.back();
  const BurShape* shape = nullptr;
  const auto find_figure = [&](const std::string& f) -> const BurShape* {
    for (const auto& s : cat.shapes)
      if (bur_lower(s.figure) == f) return &s;
    return nullptr;
  };
  const auto all_digits = [](const std::string& s) { return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }); };
  if (parts.size() == 5 && all_digits(parts[0]) && all_digits(parts[2])) {
    // ISO 6360: material, shank, shape, grit, size.
    for (const auto& s : cat.shapes)
      if (s.iso_shape == parts[2]) shape = &s;
    if (!shape) return fail("ISO shape " + parts[2] + " is not in the catalogue");
  } else {
    const std::string fig = parts.front();
    // FIGURE-SIZE or FIGURE.SHANK.SIZE (856.314.016): the first group is the figure, the last the size.
    shape = find_figure(fig);
    if (!shape) {
      // Grit marks: a digit prefix on a 4-digit figure (6856: coarse), letter prefixes, the XC suffix.
      std::string f = fig;
      if (f.size() > 2 && f.compare(f.size() - 2, 2, "xc") == 0) f.resize(f.size() - 2);
      for (const char* p : {"sg", "sf", "ef", "uf", "g", "f"})
        if (f.rfind(p, 0) == 0 && all_digits(f.substr(std::char_traits<char>::length(p)))) {
          f = f.substr(std::char_traits<char>::length(p));
          break;
        }
      if (f.size() == 4 && all_digits(f) && (f[0] == '5' || f[0] == '6' || f[0] == '8')) f = f.substr(1);
      shape = find_figure(f);
    }
    if (!shape && parts.size() >= 2) {
      // NAME-SIZE: every group but the size is the name.
      std::string name;
      for (std::size_t i = 0; i + 1 < parts.size(); ++i) name += (i ? "-" : "") + parts[i];
      std::vector<const BurShape*> hits;
      for (const auto& s : cat.shapes) {
        const std::string sl = detail::bur_slug(s.name);
        if (sl == name || sl.rfind(name + "-", 0) == 0) hits.push_back(&s);
      }
      for (const auto* h : hits)
        if (detail::bur_slug(h->name) == name) { hits = {h}; break; }
      if (hits.size() > 1) {
        std::string which;
        for (const auto* h : hits)
          which += (which.empty() ? "" : ", ") + h->figure + " (" + h->name + ", " +
                   (h->working_length_mm ? detail::bur_num(*h->working_length_mm, 1) + " mm" : std::string("round")) + ")";
        throw InputError("bur '" + t + "': '" + name + "' could be " + which + ": give the figure, e.g. " + hits.front()->figure + "-" + size);
      }
      if (hits.size() == 1) shape = hits.front();
    }
    if (!shape) return fail("no bur shape '" + parts.front() + "' in the catalogue");
  }
  if (std::find(shape->sizes.begin(), shape->sizes.end(), size) == shape->sizes.end()) {
    std::string sizes;
    for (const auto& z : shape->sizes) sizes += (sizes.empty() ? "" : ", ") + z;
    throw InputError("bur '" + t + "': " + shape->figure + " " + shape->name + " comes in sizes " + sizes + " (ISO size = largest diameter in 1/10 mm), not '" +
                     size + "'");
  }
  Bur b;
  b.spec = bur_spec(*shape, size);
  b.code = shape->figure + "-" + size;
  b.shape = shape;
  b.label = b.code + " " + shape->name + " (" + describe_cutter(b.spec) + ")";
  return b;
}

}  // namespace toothprep
