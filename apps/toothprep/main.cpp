// toothprep: the command-line planner. Each subcommand lives in its own cmd_*.cpp.

#include <unistd.h>

#include <map>

#include "cli_common.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep::cli {

Progress::Progress(std::string stage) : stage_(std::move(stage)), tty_(::isatty(2) != 0) {}
void Progress::update(double fraction) {
  if (!tty_) return;
  const int pct = static_cast<int>(fraction * 100.0);
  if (pct == last_) return;
  last_ = pct;
  const int bars = pct / 4;
  std::fprintf(stderr, "\r%-14s [%-25.*s] %3d%%", stage_.c_str(), bars, "#########################", pct);
  std::fflush(stderr);
}
Progress::~Progress() {
  if (tty_ && last_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace toothprep::cli

int main(int argc, char** argv) {
  using namespace toothprep::cli;
  CLI::App app{"toothprep " TOOTHPREP_VERSION
               ": coverage planning for robotic full-crown tooth preparation.\n"
               "Units: millimetres, seconds, radians. Exit codes: 0 ok; 1 input error (bad file, bad value, --out not empty);\n"
               "2 usage error; 3 plan infeasible, or unsafe: plan blocked by the safety gate (no program.script) or simulate\n"
               "finding a neighbour cut or over-reduction; 4 internal error."};
  app.set_version_flag("--version", std::string(TOOTHPREP_VERSION));
  app.require_subcommand(1);
  Context ctx;
  std::map<const CLI::App*, Action> actions;
  auto add = [&](CLI::App* sub, Action (*make)(CLI::App&, Context&)) {
    sub->add_flag("--json", ctx.json, "print a JSON summary on stdout (human text goes to stderr)");
    actions[sub] = make(*sub, ctx);
  };
  add(app.add_subcommand("inspect", "analyse a prepared-tooth design: finishing line, tool axis, undercuts, frame, defects"), add_inspect);
  add(app.add_subcommand("plan", "plan the full preparation and write toolpath.json/.csv, program.script, report.html"), add_plan);
  add(app.add_subcommand("simulate", "simulate material removal of a plan and predict the deviation table"), add_simulate);
  add(app.add_subcommand("evaluate", "signed deviation of a prepared tooth (scan) against the design"), add_evaluate);
  add(app.add_subcommand("phantom", "write a generated full-crown preparation case with its ground truth"), add_phantom);
  add(app.add_subcommand("design", "derive a full-crown preparation target from an unprepared tooth (and its neighbours)"), add_design);
  add(app.add_subcommand("demo", "phantom molar, then a real molar (designed) -> plan -> simulate -> report, printing plan summaries and deviation tables"), add_demo);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : usage_error;
  }
  try {
    for (const auto* sub : app.get_subcommands()) return actions.at(sub)();
  } catch (const Infeasible& e) {
    std::fprintf(stderr, "toothprep: plan infeasible: %s\n", e.what());
    return plan_infeasible;
  } catch (const toothprep::IoError& e) {
    std::fprintf(stderr, "toothprep: %s\n", e.what());
    return input_error;
  } catch (const toothprep::InputError& e) {
    std::fprintf(stderr, "toothprep: %s\n", e.what());
    return input_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "toothprep: internal error: %s\n", e.what());
    return internal_error;
  }
  return usage_error;
}
