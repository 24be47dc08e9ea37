// arch_validation: runs the arch sweep (tests/arch/sweep.hpp) over the bundled real arches, phantom
// whole teeth and phantom crowns of every kind and tilt, prints one line per tooth and writes the
// per-tooth table of docs/validation.md. `scripts/validation` builds and runs it.
//
//   arch_validation [--out FILE] [--only real|whole|crowns|NAME,...] [--campaign N [--seed S]] [--full]
//   arch_validation --tooth FILE --neighbours MESIAL,DISTAL --kind KIND [--out FILE]
// The last form runs one tooth given as meshes (a crown or a whole tooth, and its neighbours, which
// are also the scan), outward from the neighbours' chord. A plan the gate's design or reachability
// checks refuse is not put through the clearance checks, the simulation and the deviation unless
// --full is given (the arch test runs the same way as without --full).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "arch/cases.hpp"
#include "arch/report.hpp"

using namespace toothprep;
using namespace toothprep::sweep;

namespace {

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "arch_validation: %s\nusage: arch_validation [--out FILE] [--only real|whole|crowns|NAME,...] [--campaign N [--seed S]] [--full]\n"
               "       arch_validation --tooth FILE --neighbours MESIAL,DISTAL --kind molar|premolar|canine|incisor [--out FILE]\n",
               why.c_str());
  std::exit(2);
}

bool selected(const std::string& only, const std::string& group, const std::string& name) {
  if (only.empty()) return true;
  std::stringstream ss(only);
  std::string item;
  while (std::getline(ss, item, ','))
    if (item == group || item == name) return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, only, tooth_file, neighbour_files, kind_name;
  int campaign = 0;
  bool full = false;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--only") only = next();
    else if (a == "--campaign") campaign = std::atoi(next().c_str());
    else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--tooth") tooth_file = next();
    else if (a == "--neighbours") neighbour_files = next();
    else if (a == "--kind") kind_name = next();
    else if (a == "--full") full = true;
    else usage("unknown argument " + a);
  }
  SweepOptions opt = sweep_options();
  opt.stop_at_first_refusal = !full;
  std::vector<ReportSection> sections;
  auto run = [&](ReportSection& sec, const SweepCase& c) {
    SweepRow r = run_sweep_case(c, opt);
    std::cout << row_line(r) << std::endl;
    sec.rows.push_back(std::move(r));
  };

  if (!tooth_file.empty()) {
    ReportSection sec;
    sec.title = "Tooth " + tooth_file;
    SweepCase c;
    c.name = tooth_file;
    if (kind_name == "molar") c.kind = ToothKind::molar;
    else if (kind_name == "premolar") c.kind = ToothKind::premolar;
    else if (kind_name == "canine") c.kind = ToothKind::canine;
    else if (kind_name == "incisor") c.kind = ToothKind::incisor;
    else usage("--kind must be molar, premolar, canine or incisor");
    try {
      c.unprepared_S = read_mesh(tooth_file);
      std::stringstream ss(neighbour_files);
      std::string f;
      while (std::getline(ss, f, ',')) {
        c.neighbours_S.push_back(read_mesh(f));
        c.rest_S = c.rest_S.F.rows() ? concatenate(c.rest_S, c.neighbours_S.back()) : c.neighbours_S.back();
      }
    } catch (const std::exception& e) {
      usage(e.what());
    }
    run(sec, c);
    sections.push_back(std::move(sec));
  } else if (campaign > 0) {
    ReportSection sec;
    sec.title = "Randomised phantom campaign";
    for (int k = 0; k < campaign; ++k) {
      run(sec, campaign_case(campaign_draw(seed, k)));
    }
    sections.push_back(std::move(sec));
  } else {
    const RealArches& arches = real_arches(TOOTHPREP_TEST_DATA);
    for (Jaw jaw : {Jaw::upper, Jaw::lower}) {
      ReportSection sec;
      sec.title = std::string("Real ") + std::string(to_string(jaw)) + " arch";
      for (int fdi : real_arch_fdis())
        if (fdi_jaw(fdi) == jaw && selected(only, "real", std::to_string(fdi))) run(sec, real_case(arches, fdi));
      if (!sec.rows.empty()) sections.push_back(std::move(sec));
    }
    {
      ReportSection sec;
      sec.title = "Phantom whole teeth (roots), designed by the designer";
      for (const auto& w : whole_teeth())
        if (selected(only, "whole", whole_tooth_name(w))) run(sec, phantom_case(make_whole_tooth(w), whole_tooth_name(w), false));
      if (!sec.rows.empty()) sections.push_back(std::move(sec));
    }
    {
      ReportSection sec;
      sec.title = "Phantom crowns with their true design, every kind and tilt";
      for (const auto& pk : crown_phantoms())
        if (selected(only, "crowns", pk.name)) run(sec, phantom_case(phantom::make_phantom(pk.options), pk.name, true));
      if (!sec.rows.empty()) sections.push_back(std::move(sec));
    }
  }
  if (!out.empty()) {
    std::ofstream f(out);
    f << markdown_report(sections, opt, campaign > 0 ? "scripts/campaign " + std::to_string(campaign) : "scripts/validation");
    if (!f) {
      std::fprintf(stderr, "arch_validation: cannot write %s\n", out.c_str());
      return 1;
    }
  }
  return 0;
}
