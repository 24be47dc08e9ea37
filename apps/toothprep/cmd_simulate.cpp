// toothprep simulate: predict the prepared tooth and its deviation table from a plan directory.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "simulate_job.hpp"

namespace toothprep::cli {

Action add_simulate(CLI::App& app, Context& ctx) {
  auto dir = std::make_shared<std::string>();
  auto res = std::make_shared<double>(0.02);
  app.add_option("--plan", *dir, "a plan directory written by `toothprep plan`")->required();
  app.add_option("--resolution", *res, "dexel spacing, mm")->capture_default_str();
  return [&ctx, dir, res] {
    emit_json(ctx, simulate_plan_dir(ctx, *dir, *res).summary);
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
