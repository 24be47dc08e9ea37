// toothprep plan: the whole preparation plan and its files.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "plan_job.hpp"

namespace toothprep::cli {

Action add_plan(CLI::App& app, Context& ctx) {
  struct Args {
    std::string prep, scan, original, neighbours, tooth, outward, bur = "flat:d=1.0,l=4.0", registration, handpiece, out;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--prep", a->prep, "the designed prepared tooth (STL, PLY or OBJ; mm)")->required();
  app.add_option("--scan", a->scan, "the intraoral scan with the neighbouring teeth");
  app.add_option("--original", a->original, "the unprepared tooth (the stock; sets the pre-finishing height)");
  app.add_option("--neighbours", a->neighbours, "the neighbouring crowns as closed meshes (checked by `simulate`)");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine or incisor")->required()
      ->check(CLI::IsMember({"molar", "premolar", "canine", "incisor"}));
  app.add_option("--outward", a->outward, "out-of-the-mouth direction x,y,z in the mesh frame (default: suggested from --scan)");
  app.add_option("--bur", a->bur, "bur: flat:d=1.0,l=4.0 | ball:d=.. | bull:d=..,rc=.. | taper_flat:d=..,angle=.. | taper_round:d=..,angle=..")
      ->capture_default_str();
  app.add_option("--registration", a->registration, "X_BS: robot base <- scan, a 4x4 matrix file (mm)");
  app.add_option("--handpiece", a->handpiece, "handpiece geometry JSON (default: data/handpiece/default.json)");
  app.add_option("--out", a->out, "output directory")->required();
  return [&ctx, a] {
    PlanJob job;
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
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
