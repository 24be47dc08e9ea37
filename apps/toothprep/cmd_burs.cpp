// toothprep burs: the bur catalogue (data/burs.json) as --bur accepts it.

#include "cli_common.hpp"
#include "cli_util.hpp"

namespace toothprep::cli {

Action add_burs(CLI::App&, Context& ctx) {
  return [&ctx] {
    const auto& cat = bur_catalogue();
    nlohmann::json shapes = nlohmann::json::array();
    say(ctx, "Bur catalogue: --bur takes FIGURE-SIZE (e.g. 856-016; ISO size = largest diameter in 1/10 mm), FIGURE.SHANK.SIZE,\n"
             "grit prefixes (6856, G856, 856XC), the ISO 6360 number or NAME-SIZE; or a description kind:d=..,l=...\n");
    say(ctx, "  %-7s %-5s %-30s %-12s %-7s %s\n", "figure", "ISO", "shape", "modelled as", "length", "sizes");
    for (const auto& s : cat.shapes) {
      std::string sizes;
      for (const auto& z : s.sizes) sizes += (sizes.empty() ? "" : " ") + z;
      char len[32];
      if (s.working_length_mm) std::snprintf(len, sizeof len, "%.1f mm", *s.working_length_mm);
      else std::snprintf(len, sizeof len, "d/2");
      say(ctx, "  %-7s %-5s %-30s %-12s %-7s %s\n", s.figure.c_str(), s.iso_shape.c_str(), s.name.c_str(), std::string(to_string(s.kind)).c_str(), len,
          sizes.c_str());
      nlohmann::json codes = nlohmann::json::array();
      for (const auto& z : s.sizes) {
        const Bur b = resolve_bur(cat, s.figure + "-" + z);
        codes.push_back({{"code", b.code}, {"cutter", describe_cutter(b.spec)}});
      }
      shapes.push_back({{"figure", s.figure}, {"iso_shape", s.iso_shape}, {"name", s.name}, {"use", s.use},
                        {"kind", std::string(to_string(s.kind))}, {"codes", codes}});
    }
    nlohmann::json aliases = nlohmann::json::array();
    for (const auto& a : cat.aliases) {
      say(ctx, "  %-7s %s = %s\n", a.code.c_str(), a.about.c_str(), a.bur.c_str());
      aliases.push_back({{"code", a.code}, {"bur", a.bur}, {"about", a.about}});
    }
    emit_json(ctx, {{"format_version", kJsonFormatVersion}, {"shapes", shapes}, {"aliases", aliases}});
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
