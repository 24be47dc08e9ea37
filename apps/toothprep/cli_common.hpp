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

namespace toothprep::cli {

/// Exit codes documented in docs/cli.md (and in `toothprep --help`). 3 covers both a plan that cannot be
/// made and one the safety gate blocks (plan) or a simulation that finds an unsafe result (simulate).
enum Exit : int { ok = 0, input_error = 1, usage_error = 2, plan_infeasible = 3, plan_unsafe = 3, internal_error = 4 };

/// Thrown by a subcommand whose plan cannot be carried out (tool cannot reach, no room for the cutter).
class Infeasible : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A subcommand: registers its options on `app` and returns the action to run after parsing.
/// The action writes human text to stderr/stdout and, with --json, one JSON object to stdout.
struct Context {
  bool json = false;
};

/// Progress on long stages: only when stderr is a terminal, never into pipes or CI logs.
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

/// Human-readable line on stdout unless --json (which reserves stdout for JSON).
template <class... A>
void say(const Context& ctx, const char* fmt, A... a) {
  std::FILE* out = ctx.json ? stderr : stdout;
  std::fprintf(out, fmt, a...);
}

using Action = std::function<int()>;
Action add_inspect(CLI::App& app, Context& ctx);
Action add_plan(CLI::App& app, Context& ctx);
Action add_simulate(CLI::App& app, Context& ctx);
Action add_evaluate(CLI::App& app, Context& ctx);
Action add_phantom(CLI::App& app, Context& ctx);
Action add_demo(CLI::App& app, Context& ctx);
Action add_design(CLI::App& app, Context& ctx);

}  // namespace toothprep::cli
