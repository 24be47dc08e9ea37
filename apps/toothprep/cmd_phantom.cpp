// toothprep phantom: writes a generated preparation case and its ground truth.

#include <filesystem>
#include <fstream>

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "toothprep/io.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::cli {

/// Writes every mesh of the case as binary STL and truth.json into `dir`; returns the JSON summary.
nlohmann::json write_phantom_case(const phantom::PhantomCase& c, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  write_mesh(dir / "prepared.stl", c.prepared);
  write_mesh(dir / "unprepared.stl", c.unprepared);
  write_mesh(dir / "scan.stl", c.scan);
  for (std::size_t i = 0; i < c.neighbours.size(); ++i)
    write_mesh(dir / ("neighbour_" + std::to_string(i) + ".stl"), c.neighbours[i]);
  if (c.cheek) write_mesh(dir / "cheek.stl", *c.cheek);
  nlohmann::json truth = {
      {"format_version", kJsonFormatVersion},
      {"kind", std::string(to_string(c.options.kind))},
      {"seed", c.options.seed},
      {"units", "mm"},
      {"frame", "scan (the frame of every .stl here)"},
      {"insertion_axis", to_json(c.insertion_axis_S)},
      {"outward", to_json(c.outward_S)},
      {"X_ST", to_json(c.X_ST)},
      {"finishing_line", to_json(c.finishing_line_S)},
      {"occlusal_axial_edge", to_json(c.occlusal_axial_edge_S)},
      {"undercut_area_mm2", c.undercut_area_mm2},
      {"interproximal_gap_mm", c.options.interproximal_gap_mm},
      {"tilt_deg", c.options.tilt_deg},
  };
  std::ofstream(dir / "truth.json") << truth.dump(2) << "\n";
  if (!std::ofstream(dir / "truth.json", std::ios::app)) throw IoError((dir / "truth.json").string() + ": cannot write");
  return {{"format_version", kJsonFormatVersion},
          {"out", dir.string()},
          {"kind", std::string(to_string(c.options.kind))},
          {"prepared_faces", c.prepared.F.rows()},
          {"unprepared_faces", c.unprepared.F.rows()},
          {"scan_faces", c.scan.F.rows()},
          {"outward", to_json(c.outward_S)},
          {"files", {"prepared.stl", "unprepared.stl", "scan.stl", "truth.json"}}};
}

Action add_phantom(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<phantom::PhantomOptions>();
  auto kind = std::make_shared<std::string>("molar");
  auto out = std::make_shared<std::string>();
  app.add_option("--kind,--tooth", *kind, "molar, premolar, canine, incisor or an FDI number (11-48, e.g. 36)")->capture_default_str()
      ->check(tooth_validator());
  app.add_option("--seed", opt->seed, "seed of the micro-geometry")->capture_default_str();
  app.add_option("--out", *out, "output directory")->required();
  app.add_option("--tilt", opt->tilt_deg, "tilt of the insertion axis against the neighbours, degrees")->capture_default_str();
  app.add_option("--gap", opt->interproximal_gap_mm, "interproximal gap at the contacts, mm")->capture_default_str();
  app.add_option("--convergence", opt->convergence_deg, "total convergence angle, degrees")->capture_default_str();
  app.add_option("--shoulder", opt->shoulder_width_mm, "shoulder width, mm")->capture_default_str();
  app.add_option("--resolution", opt->resolution_mm, "target edge length, mm")->capture_default_str();
  app.add_flag("--cheek", opt->cheek, "add a cheek (buccal mucosa) surface");
  return [&ctx, opt, kind, out] {
    opt->kind = parse_tooth_arg(*kind, "--kind").kind;
    const auto c = phantom::make_phantom(*opt);
    const auto j = write_phantom_case(c, *out);
    say(ctx, "phantom %s (seed %llu) written to %s: prepared.stl (%lld faces), unprepared.stl, scan.stl, truth.json\n",
        kind->c_str(), static_cast<unsigned long long>(opt->seed), out->c_str(), static_cast<long long>(c.prepared.F.rows()));
    emit_json(ctx, j);
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
