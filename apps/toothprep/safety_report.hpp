#pragma once
// The safety verdict as the CLI prints it and as plan.json / simulation.json store it (the same fields as
// the C++ `safety::PlanSafety` and the Python `PlanSafety`).

#include <nlohmann/json.hpp>

#include <string>

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "toothprep/safety/plan_safety.hpp"

namespace toothprep::cli {

inline nlohmann::json to_json(const safety::SafetyLocation& w) {
  nlohmann::json j = {{"first", w.first},     {"last", w.last},          {"at", w.at},
                      {"value_mm", w.value},  {"tip_S", to_json(w.p_tip_S)}, {"part", w.part},
                      {"segment", w.segment}, {"touches", w.touches},   {"collision", w.collision},
                      {"depth_mm", w.depth_mm}};
  j["contact_S"] = w.has_contact_point ? to_json(w.p_contact_S) : nlohmann::json(nullptr);
  return j;
}

inline nlohmann::json to_json(const safety::SafetyCheck& c) {
  nlohmann::json where = nlohmann::json::array();
  for (const auto& w : c.where) where.push_back(to_json(w));
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"id", c.id},
          {"title", c.title},
          {"status", std::string(safety::to_string(c.status))},
          {"passed", c.passed()},
          {"value", num(c.value)},
          {"threshold", num(c.threshold)},
          {"unit", c.unit},
          {"limit", c.upper_limit ? "at most" : "at least"},
          {"points", c.num_points},
          {"runs", c.num_runs},
          {"where", where},
          {"message", c.message}};
}

inline nlohmann::json to_json(const safety::PlanSafety& s) {
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : s.checks) checks.push_back(to_json(c));
  return {{"safe", s.safe()}, {"checks", checks}};
}

/// Prints the verdict: one line per check, the blocking ones with their reason. With -q only the verdict
/// and the checks that did not pass. `safe` is the caller's verdict: the gate blocks on a check it could
/// not run, the simulation only on one that found something (a missing neighbours.stl is reported).
inline void print_verdict(const Context& ctx, const char* what, const safety::PlanSafety& s, bool safe) {
  std::size_t not_run = 0;
  for (const auto& c : s.checks) not_run += c.status == safety::CheckStatus::not_checked;
  const std::string passed = not_run == 0 ? "PASSED (every check)" : "PASSED (" + std::to_string(not_run) + " check not run)";
  say_always(ctx, "  %s: %s\n", what, safe ? passed.c_str() : "BLOCKED");
  for (const auto& c : s.checks) {
    if (c.passed() && ctx.verbosity < 1) continue;
    const char* tag = c.passed() ? "ok     " : c.status == safety::CheckStatus::failed ? "FAILED " : "NOT RUN";
    say_always(ctx, "    %s %-20s %s\n", tag, c.id.c_str(), c.message.c_str());
    if (c.status == safety::CheckStatus::failed)
      for (std::size_t k = 1; k < c.where.size(); ++k) {
        const auto& w = c.where[k];
        say_always(ctx, "            %-20s also: %s %.3f mm, points %zu-%zu (%s), worst %zu at (%.2f, %.2f, %.2f)\n", "", w.part.c_str(), w.value,
                   w.first, w.last, w.segment.c_str(), w.at, w.p_tip_S.x(), w.p_tip_S.y(), w.p_tip_S.z());
      }
  }
}

}  // namespace toothprep::cli
