#pragma once
// Shared plumbing of the toothprep subcommands: exit codes, JSON summaries, progress on a terminal.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <utility>

namespace toothprep::cli {

/// Exit codes documented in docs/cli.md (and in `toothprep --help`, from `exit_code_help`; a test checks
/// both list every code). 3 covers both a plan that cannot be made and one the safety gate blocks (plan)
/// or a simulation that finds an unsafe result (simulate).
enum Exit : int { ok = 0, input_error = 1, usage_error = 2, plan_infeasible = 3, plan_unsafe = 3, internal_error = 4 };

/// Every exit code with its meaning, as `--help` prints it.
inline constexpr std::pair<int, const char*> kExitCodes[] = {
    {Exit::ok, "ok"},
    {Exit::input_error, "input error (a file that cannot be read, a mesh that cannot be planned on, --out not empty)"},
    {Exit::usage_error, "usage error (unknown option, missing or bad value)"},
    {Exit::plan_infeasible, "plan infeasible, or unsafe: the plan blocked by the safety gate (no program.script), or simulate "
                            "finding a neighbour cut or over-reduction"},
    {Exit::internal_error, "internal error (a bug: please report it with the input)"},
};

inline std::string exit_code_help() {
  std::string s = "Exit codes:";
  for (const auto& [code, what] : kExitCodes) s += "\n  " + std::to_string(code) + " " + what;
  return s;
}

/// Thrown by a subcommand whose plan cannot be carried out (tool cannot reach, no room for the cutter).
class Infeasible : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A subcommand: registers its options on `app` and returns the action to run after parsing.
/// The action writes human text to stderr/stdout and, with --json, one JSON object to stdout.
struct Context {
  bool json = false;
  int verbosity = 1;   ///< 0: -q (errors and the verdict only), 1: normal, 2: -v (also inputs, timings, files)
  int threads = 2;     ///< worker threads (0 on the command line = all hardware threads; resolved here)
};

/// Progress on long stages: only when stderr is a terminal, never into pipes or CI logs, not with -q.
void set_progress_enabled(bool on);
class Progress {
 public:
  explicit Progress(std::string stage);
  void update(double fraction);
  ~Progress();

 private:
  std::string stage_;
  bool tty_;
  int last_ = -1;
};

/// Prints the JSON summary (with --json) or nothing.
inline void emit_json(const Context& ctx, const nlohmann::json& j) {
  if (ctx.json) std::cout << j.dump(2) << "\n";
}

/// Human-readable line on stdout unless --json (which reserves stdout for JSON); nothing with -q.
template <class... A>
void say(const Context& ctx, const char* fmt, A... a) {
  if (ctx.verbosity < 1) return;
  std::FILE* out = ctx.json ? stderr : stdout;
  std::fprintf(out, fmt, a...);
}

/// A line that -q keeps: the safety verdict and what was not written because of it.
template <class... A>
void say_always(const Context& ctx, const char* fmt, A... a) {
  std::FILE* out = ctx.json || ctx.verbosity < 1 ? stderr : stdout;
  std::fprintf(out, fmt, a...);
}

/// Detail for -v (to stderr, so it never mixes with a --json summary).
template <class... A>
void detail(const Context& ctx, const char* fmt, A... a) {
  if (ctx.verbosity < 2) return;
  std::fprintf(stderr, fmt, a...);
}

using Action = std::function<int()>;
Action add_inspect(CLI::App& app, Context& ctx);
Action add_plan(CLI::App& app, Context& ctx);
Action add_simulate(CLI::App& app, Context& ctx);
Action add_evaluate(CLI::App& app, Context& ctx);
Action add_phantom(CLI::App& app, Context& ctx);
Action add_demo(CLI::App& app, Context& ctx);
Action add_design(CLI::App& app, Context& ctx);
Action add_burs(CLI::App& app, Context& ctx);

}  // namespace toothprep::cli
