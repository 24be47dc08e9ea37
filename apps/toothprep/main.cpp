// toothprep: the command-line planner. Each subcommand lives in its own cmd_*.cpp.

#include <unistd.h>

#include <map>

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/version.hpp"

namespace toothprep::cli {

namespace {
bool g_progress = true;
}
void set_progress_enabled(bool on) { g_progress = on; }

Progress::Progress(std::string stage) : stage_(std::move(stage)), tty_(g_progress && ::isatty(2) != 0) {}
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
  const std::string version(toothprep::version_string);
  CLI::App app{"toothprep " + version +
               ": coverage planning for robotic full-crown tooth preparation.\n"
               "Units: millimetres, seconds, radians. " +
               exit_code_help()};
  app.set_version_flag("--version", version);
  app.require_subcommand(1);
  // Options of the whole program may also follow the subcommand (toothprep plan ... --threads 4 -q).
  app.fallthrough();
  app.set_config("--config", "", "read options from a TOML or INI file ([plan], [simulate], ... sections; see docs/cli.md)");
  Context ctx;
  bool quiet = false, verbose = false;
  int threads = 2;
  app.add_flag("-q,--quiet", quiet, "print only errors, the safety verdict and what it withheld");
  app.add_flag("-v,--verbose", verbose, "also print the inputs, timings and files (to stderr)");
  app.add_option("--threads", threads, "worker threads: 0 = all hardware threads, 1 = the calling thread only (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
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
  add(app.add_subcommand("burs", "list the bur catalogue: shapes, codes and the cutter each is modelled as"), add_burs);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : usage_error;
  }
  if (quiet && verbose) {
    std::fprintf(stderr, "toothprep: -q and -v exclude each other\n");
    return usage_error;
  }
  ctx.verbosity = quiet ? 0 : verbose ? 2 : 1;
  set_progress_enabled(!quiet);
  try {
    ctx.threads = resolve_threads(threads);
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
