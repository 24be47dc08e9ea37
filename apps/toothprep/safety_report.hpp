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

/// Prints the verdict: one line per check, the blocking ones with their reason.
inline void print_verdict(const Context& ctx, const char* what, const safety::PlanSafety& s) {
  say(ctx, "  %s: %s\n", what, s.safe() ? "PASSED (every check)" : "BLOCKED");
  for (const auto& c : s.checks) {
    const char* tag = c.passed() ? "ok     " : c.status == safety::CheckStatus::failed ? "FAILED " : "NOT RUN";
    say(ctx, "    %s %-20s %s\n", tag, c.id.c_str(), c.message.c_str());
    if (c.status == safety::CheckStatus::failed)
      for (std::size_t k = 1; k < c.where.size(); ++k) {
        const auto& w = c.where[k];
        say(ctx, "            %-20s also: %s %.3f mm, points %zu-%zu (%s), worst %zu at (%.2f, %.2f, %.2f)\n", "", w.part.c_str(), w.value,
            w.first, w.last, w.segment.c_str(), w.at, w.p_tip_S.x(), w.p_tip_S.y(), w.p_tip_S.z());
      }
  }
}

}  // namespace toothprep::cli
