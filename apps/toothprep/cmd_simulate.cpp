// toothprep simulate: predict the prepared tooth and its deviation table from a plan directory.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "simulate_job.hpp"

namespace toothprep::cli {

Action add_simulate(CLI::App& app, Context& ctx) {
  auto dir = std::make_shared<std::string>();
  auto opt = std::make_shared<SimulateOptions>();
  app.add_option("--plan", *dir, "a plan directory written by `toothprep plan`")->required();
  app.add_option("--resolution", opt->resolution_mm, "dexel spacing, mm")->capture_default_str();
  app.add_option("--max-over-reduction", opt->max_over_reduction_mm,
                 "unsafe when the prepared tooth lies deeper than this inside the design (in situ, away from protection points), mm")
      ->capture_default_str();
  return [&ctx, dir, opt] {
    const auto out = simulate_plan_dir(ctx, *dir, *opt);
    emit_json(ctx, out.summary);
    return static_cast<int>(out.safe ? Exit::ok : Exit::plan_unsafe);
  };
}

}  // namespace toothprep::cli
