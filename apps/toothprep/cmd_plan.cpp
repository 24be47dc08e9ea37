// toothprep plan: the whole preparation plan and its files.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "plan_job.hpp"
#include "simulate_job.hpp"

namespace toothprep::cli {

Action add_plan(CLI::App& app, Context& ctx) {
  struct Args {
    std::string design, prep, scan, original, neighbours, tooth, outward, bur = "flat:d=1.0,l=4.0", registration, handpiece, out, robot = "ur3e";
    std::string feeds = "removal-rate";
    PlanJob defaults;
    bool allow_unsafe = false, force = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--design", a->design,
                 "a folder written by `toothprep design`: its prepared.stl, scan.stl, unprepared.stl, neighbours.stl, the insertion "
                 "axis (the bur axis), the suggested outward direction and the tooth (each overridden by its own option)");
  app.add_option("--prep", a->prep, "the designed prepared tooth (STL, PLY or OBJ; mm); required without --design");
  app.add_option("--scan", a->scan, "the intraoral scan with the neighbouring teeth");
  app.add_option("--original", a->original, "the unprepared tooth (the stock; sets the pre-finishing height)");
  app.add_option("--neighbours", a->neighbours, "the neighbouring crowns as closed meshes (obstacles of the safety gate; checked again by `simulate`)");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine, incisor or an FDI number (11-48, e.g. 36); required without --design")
      ->check(tooth_validator());
  app.add_option("--outward", a->outward, "out-of-the-mouth direction x,y,z in the mesh frame (default: suggested from --scan)");
  app.add_option("--bur", a->bur,
                 "bur: a catalogue code (856-016, 6856.314.016, round-end-taper-016, SF-10; `toothprep burs` lists them) or a description "
                 "flat:d=1.0,l=4.0 | ball:d=.. | bull:d=..,rc=.. | taper_flat:d=..,angle=.. | taper_round:d=..,angle=..")
      ->capture_default_str()
      ->check(bur_validator());
  app.add_option("--registration", a->registration, "X_BS: robot base <- scan, a 4x4 matrix file (mm)");
  app.add_option("--robot", a->robot, "the arm the reachability is checked on: ur3e, ur5e, ur10e or dh:FILE (a DH table, docs/ur3e.md)")
      ->capture_default_str()
      ->check(robot_validator());
  app.add_option("--handpiece", a->handpiece, "handpiece geometry JSON (default: data/handpiece/default.json)");
  app.add_option("--out", a->out, "output directory (must be empty or new; see --force)")->required();
  auto& d = a->defaults;
  app.add_option("--bur-clearance", d.safety.bur_clearance_mm, "gate: least distance of the flute and shank to the neighbours, gingiva, cheek and the tooth below the margin, mm")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--handpiece-clearance", d.safety.handpiece_clearance_mm, "gate: least distance of the head, neck and body to the scan and the design, mm")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--design-tolerance", d.safety.design_tolerance_mm, "gate: overlap with the design read as touching (non-cutting moves, shank, cuts beyond the recorded protection depth), mm")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--max-points", d.safety.max_points, "gate: largest plan, points")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--margin-band", d.margin_band_mm, "the target tooth lower than this under its finishing line is an obstacle, mm")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--feeds", a->feeds,
                 "removal-rate: each point's feed from the material it removes (needs --original), capped by its stage's paper feed, "
                 "light cuts at the axial feed, and --max-removal-rate; staged: the paper's feed per stage")
      ->capture_default_str()
      ->check(CLI::IsMember({"removal-rate", "staged"}));
  app.add_option("--max-removal-rate", d.max_removal_rate_mm3_s, "the removal-rate cap of --feeds removal-rate, mm3/s")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 100.0));
  app.add_option("--rest-tolerance", d.rest_tolerance_mm,
                 "design surface the planned bur leaves more than this under material is reported as rest material, mm (in (0, 5])")
      ->capture_default_str()->check(CLI::Range(1e-6, 5.0));
  app.add_flag("--allow-unsafe", a->allow_unsafe, "write toolpath.json/.csv of a plan the gate blocks, for study (never program.script; the exit code stays 3)");
  app.add_flag("--force", a->force, "replace a non-empty --out folder that an earlier plan wrote");
  return [&ctx, a] {
    PlanJob job = a->defaults;
    job.allow_unsafe = a->allow_unsafe;
    job.removal_rate_feeds = a->feeds == "removal-rate";
    job.force = a->force;
    job.threads = ctx.threads;
    job.safety.threads = ctx.threads;
    namespace fs = std::filesystem;
    std::string prep = a->prep, scan = a->scan, original = a->original, neighbours = a->neighbours, tooth = a->tooth;
    std::vector<int> design_target_faces;
    if (!a->design.empty()) {
      // A design folder: its files and what design.json says, unless an option says otherwise.
      const fs::path d = a->design;
      if (!fs::is_directory(d)) throw IoError("--design " + d.string() + ": no such folder (a folder written by `toothprep design`)");
      const auto j = read_versioned_json(d / "design.json", "--design: the design summary");
      const auto pick = [&](std::string& v, const char* file) {
        if (v.empty() && fs::exists(d / file)) v = (d / file).string();
      };
      pick(prep, "prepared.stl");
      pick(scan, "scan.stl");
      pick(original, "unprepared.stl");
      pick(neighbours, "neighbours.stl");
      if (prep.empty()) throw IoError((d / "prepared.stl").string() + ": no such file (--design needs the designed prepared tooth)");
      if (tooth.empty()) {
        if (j.contains("fdi") && j["fdi"].is_number_integer()) tooth = std::to_string(j["fdi"].get<int>());
        else if (j.contains("tooth") && j["tooth"].is_string()) tooth = j["tooth"].get<std::string>();
      }
      if (j.contains("insertion_axis") && j["insertion_axis"].is_array() && j["insertion_axis"].size() == 3) {
        Vec3<double> ax;
        for (int k = 0; k < 3; ++k) ax(k) = j["insertion_axis"][static_cast<std::size_t>(k)].get<double>();
        if (ax.norm() > 0 && ax.allFinite()) job.tool_axis = ax.normalized();
      }
      if (a->outward.empty() && j.contains("outward") && j["outward"].is_object() && j["outward"].contains("direction")) {
        const auto& o = j["outward"];
        Vec3<double> v;
        for (int k = 0; k < 3; ++k) v(k) = o["direction"][static_cast<std::size_t>(k)].get<double>();
        job.outward = v;
        job.outward_from = "design.json";
        if (o.contains("source") && o["source"].is_string()) job.outward_from += " (" + o["source"].get<std::string>() + ")";
        if (o.contains("confidence") && o["confidence"].is_number()) {
          const double c = o["confidence"].get<double>();
          job.outward_from += ", confidence " + std::to_string(c).substr(0, 4);
          if (c < 0.3)
            job.input_warnings.push_back("the design's outward direction has a low confidence (" + std::to_string(c).substr(0, 4) +
                                         "): check it, or give --outward");
        }
      }
      if (j.contains("warnings") && j["warnings"].is_array())
        for (const auto& w : j["warnings"])
          if (w.is_string()) job.input_warnings.push_back("design: " + w.get<std::string>());
      // The scan's faces that are the target tooth (the design writes them first in scan.stl), used
      // only when that scan.stl is the one planned with.
      if (a->scan.empty() && j.contains("plan") && j["plan"].is_object() && j["plan"].contains("scan_target_faces")) {
        const auto& t = j["plan"]["scan_target_faces"];
        if (t.is_object() && t.value("first", -1) >= 0 && t.value("count", -1) > 0)
          for (int f = 0; f < t["count"].get<int>(); ++f) design_target_faces.push_back(t["first"].get<int>() + f);
      }
      job.design_dir = d.string();
    }
    if (prep.empty()) throw InputError("give --prep P.stl (the designed prepared tooth) or --design DIR");
    if (tooth.empty()) throw InputError("give --tooth (" + std::string(tooth_choices()) + ")");
    job.prep = read_checked_mesh(prep, "prepared tooth");
    job.prep_name = prep;
    if (!scan.empty()) {
      job.scan = read_checked_mesh(scan, "scan");
      for (const int f : design_target_faces)
        if (f >= job.scan->F.rows()) throw InputError(scan + ": design.json names target face " + std::to_string(f) + " of a scan with " + std::to_string(job.scan->F.rows()) + " faces");
      job.scan_target_faces = std::move(design_target_faces);
    }
    if (!original.empty()) job.original = read_checked_mesh(original, "original tooth");
    if (!neighbours.empty()) job.neighbours = read_checked_mesh(neighbours, "neighbouring teeth");
    const ToothArg t = parse_tooth_arg(tooth);
    job.tooth = t.kind;
    job.fdi = t.fdi;
    if (!a->outward.empty()) {
      job.outward = parse_vec3(a->outward, "--outward");
      job.outward_from = "--outward";
    }
    if (!job.outward && !job.scan) throw InputError("give --outward X,Y,Z (out of the mouth) or --scan to suggest it");
    const Bur bur = resolve_bur(bur_catalogue(), a->bur);
    job.bur = bur.spec;
    job.bur_label = bur.label;
    if (!a->registration.empty()) job.registration_path = a->registration;
    if (!a->handpiece.empty()) job.handpiece_path = a->handpiece;
    job.robot = a->robot;
    job.out = a->out;
    detail(ctx, "inputs: prepared %s, scan %s, original %s, neighbours %s; tooth %s; bur %s; %d threads\n", prep.c_str(),
           scan.empty() ? "-" : scan.c_str(), original.empty() ? "-" : original.c_str(), neighbours.empty() ? "-" : neighbours.c_str(),
           tooth_name(t).c_str(), bur.label.c_str(), ctx.threads);
    const auto res = run_plan(ctx, job);
    emit_json(ctx, res.summary);
    if (!res.safe) return static_cast<int>(Exit::plan_unsafe);
    // The last check before a program stands: the plan simulated through the stock (0.05 mm dexels),
    // no volume of the neighbours cut and no over-reduction of the design. A failure removes the
    // program and marks plan.json unsafe (`simulate` at a finer resolution refines the prediction).
    SimulateOptions so;
    so.resolution_mm = 0.05;
    so.threads = ctx.threads;
    const auto sim = simulate_plan_dir(ctx, job.out, so);
    return static_cast<int>(sim.safe ? Exit::ok : Exit::plan_unsafe);
  };
}

}  // namespace toothprep::cli
