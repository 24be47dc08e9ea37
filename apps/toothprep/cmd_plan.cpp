// toothprep plan: the whole preparation plan and its files.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "plan_job.hpp"

namespace toothprep::cli {

Action add_plan(CLI::App& app, Context& ctx) {
  struct Args {
    std::string prep, scan, original, neighbours, tooth, outward, bur = "flat:d=1.0,l=4.0", registration, handpiece, out;
    PlanJob defaults;
    bool allow_unsafe = false, force = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--prep", a->prep, "the designed prepared tooth (STL, PLY or OBJ; mm)")->required();
  app.add_option("--scan", a->scan, "the intraoral scan with the neighbouring teeth");
  app.add_option("--original", a->original, "the unprepared tooth (the stock; sets the pre-finishing height)");
  app.add_option("--neighbours", a->neighbours, "the neighbouring crowns as closed meshes (obstacles of the safety gate; checked again by `simulate`)");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine or incisor")->required()
      ->check(CLI::IsMember({"molar", "premolar", "canine", "incisor"}));
  app.add_option("--outward", a->outward, "out-of-the-mouth direction x,y,z in the mesh frame (default: suggested from --scan)");
  app.add_option("--bur", a->bur, "bur: flat:d=1.0,l=4.0 | ball:d=.. | bull:d=..,rc=.. | taper_flat:d=..,angle=.. | taper_round:d=..,angle=..")
      ->capture_default_str();
  app.add_option("--registration", a->registration, "X_BS: robot base <- scan, a 4x4 matrix file (mm)");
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
  app.add_flag("--allow-unsafe", a->allow_unsafe, "write toolpath.json/.csv of a plan the gate blocks, for study (never program.script; the exit code stays 3)");
  app.add_flag("--force", a->force, "replace a non-empty --out folder that an earlier plan wrote");
  return [&ctx, a] {
    PlanJob job = a->defaults;
    job.allow_unsafe = a->allow_unsafe;
    job.force = a->force;
    job.prep = read_checked_mesh(a->prep, "prepared tooth");
    job.prep_name = a->prep;
    if (!a->scan.empty()) job.scan = read_checked_mesh(a->scan, "scan");
    if (!a->original.empty()) job.original = read_checked_mesh(a->original, "original tooth");
    if (!a->neighbours.empty()) job.neighbours = read_checked_mesh(a->neighbours, "neighbouring teeth");
    job.tooth = parse_tooth_kind(a->tooth);
    if (!a->outward.empty()) job.outward = parse_vec3(a->outward, "--outward");
    if (!job.outward && !job.scan) throw InputError("give --outward X,Y,Z (out of the mouth) or --scan to suggest it");
    job.bur = parse_cutter_spec(a->bur);
    if (!a->registration.empty()) job.registration_path = a->registration;
    if (!a->handpiece.empty()) job.handpiece_path = a->handpiece;
    job.out = a->out;
    const auto res = run_plan(ctx, job);
    emit_json(ctx, res.summary);
    return static_cast<int>(res.safe ? Exit::ok : Exit::plan_unsafe);
  };
}

}  // namespace toothprep::cli
