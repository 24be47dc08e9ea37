// Renders report.html. Geometry travels as base64 Float32/Int32 arrays; plots are SVG drawn here.

#include "report.hpp"

#include "toothprep/version.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string_view>

#include "toothprep/simulation/deviation_map.hpp"

std::string_view toothprep_three_js();

namespace toothprep::cli {
namespace {

std::string base64(const void* data, std::size_t n) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v = (unsigned(p[i]) << 16) | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? unsigned(p[i + 2]) : 0u);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < n ? tbl[(v >> 6) & 63] : '=';
    out += i + 2 < n ? tbl[v & 63] : '=';
  }
  return out;
}

nlohmann::json mesh_json(const TriMesh<double>& m) {
  std::vector<float> v(static_cast<std::size_t>(m.V.size()));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) v[static_cast<std::size_t>(i * 3 + k)] = static_cast<float>(m.V(i, k));
  std::vector<std::int32_t> f(m.F.data(), m.F.data() + m.F.size());
  return {{"positions", base64(v.data(), v.size() * sizeof(float))}, {"indices", base64(f.data(), f.size() * sizeof(std::int32_t))}};
}

const char* stage_colour(Segment s) {
  switch (s) {
    case Segment::entry: return "#7f7f7f";
    case Segment::prefinishing: return "#ff7f0e";
    case Segment::axial: return "#1f77b4";
    case Segment::transition: return "#9467bd";
    case Segment::occlusal: return "#2ca02c";
    case Segment::exit: return "#8c564b";
    case Segment::link: return "#bcbd22";
  }
  return "#000000";
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

std::string fmt(double x, int prec = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, x);
  return buf;
}

/// A polyline plot of y over x with one colour per point's class; axes labelled.
struct Series {
  std::vector<double> x, y;
  std::vector<std::string> colour;  // per point (segment from i-1 to i)
};

std::string svg_plot(const Series& s, const std::string& xlabel, const std::string& ylabel, const std::string& title) {
  const double W = 720, H = 260, L = 60, R = 15, T = 30, B = 45;
  std::ostringstream o;
  o << "<svg class='plot' xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' viewBox='0 0 " << W << " " << H << "'>";
  o << "<text x='" << W / 2 << "' y='18' text-anchor='middle' font-weight='bold'>" << esc(title) << "</text>";
  if (s.x.empty()) {
    o << "<text x='" << W / 2 << "' y='" << H / 2 << "' text-anchor='middle'>no data</text></svg>";
    return o.str();
  }
  double x0 = *std::min_element(s.x.begin(), s.x.end()), x1 = *std::max_element(s.x.begin(), s.x.end());
  double y0 = std::min(0.0, *std::min_element(s.y.begin(), s.y.end())), y1 = *std::max_element(s.y.begin(), s.y.end());
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
  o << "<rect x='" << L << "' y='" << T << "' width='" << W - L - R << "' height='" << H - T - B << "' fill='none' stroke='#999'/>";
  for (int i = 0; i <= 4; ++i) {
    const double xv = x0 + (x1 - x0) * i / 4, yv = y0 + (y1 - y0) * i / 4;
    o << "<text x='" << px(xv) << "' y='" << H - B + 16 << "' text-anchor='middle' font-size='11'>" << fmt(xv, 1) << "</text>";
    o << "<text x='" << L - 5 << "' y='" << py(yv) + 4 << "' text-anchor='end' font-size='11'>" << fmt(yv, 2) << "</text>";
  }
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 8 << "' text-anchor='middle' font-size='12'>" << esc(xlabel) << "</text>";
  o << "<text transform='translate(14," << (T + H - B) / 2 << ") rotate(-90)' text-anchor='middle' font-size='12'>" << esc(ylabel) << "</text>";
  // Consecutive points of one colour form one polyline; thin to at most ~4000 vertices.
  const std::size_t stride = std::max<std::size_t>(1, s.x.size() / 4000);
  std::size_t i = 0;
  while (i + 1 < s.x.size()) {
    const std::string& c = s.colour[i + 1];
    o << "<polyline fill='none' stroke='" << c << "' stroke-width='1.5' points='" << fmt(px(s.x[i]), 1) << "," << fmt(py(s.y[i]), 1);
    std::size_t j = i + 1;
    for (; j < s.x.size() && s.colour[j] == c; j += (j + stride < s.x.size() && s.colour[std::min(j + stride, s.x.size() - 1)] == c) ? stride : 1)
      o << " " << fmt(px(s.x[j]), 1) << "," << fmt(py(s.y[j]), 1);
    if (j >= s.x.size()) j = s.x.size() - 1;
    o << "'/>";
    i = j;
    if (i + 1 >= s.x.size()) break;
  }
  o << "</svg>";
  return o.str();
}

std::string svg_histogram(const DeviationTable& t) {
  const double W = 720, H = 260, L = 60, R = 15, T = 30, B = 45;
  std::ostringstream o;
  o << "<svg class='plot' xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "'>";
  o << "<text x='" << W / 2 << "' y='18' text-anchor='middle' font-weight='bold'>Signed deviation histogram (best-fit frame; + material left, - over-reduction)</text>";
  const auto& e = t.histogram_edges_mm;
  const auto& c = t.histogram_counts;
  if (c.empty() || e.size() != c.size() + 1) {
    o << "<text x='" << W / 2 << "' y='" << H / 2 << "' text-anchor='middle'>no data</text></svg>";
    return o.str();
  }
  const double cmax = std::max(1.0, *std::max_element(c.begin(), c.end()));
  const double x0 = e.front(), x1 = e.back() > e.front() ? e.back() : e.front() + 1;
  auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double h = c[i] / cmax * (H - T - B);
    const double mid = 0.5 * (e[i] + e[i + 1]);
    o << "<rect x='" << fmt(px(e[i]), 1) << "' y='" << fmt(H - B - h, 1) << "' width='" << fmt(std::max(0.5, px(e[i + 1]) - px(e[i]) - 0.5), 1)
      << "' height='" << fmt(h, 1) << "' fill='" << (mid < 0 ? "#d62728" : "#1f77b4") << "'/>";
  }
  for (int i = 0; i <= 4; ++i) {
    const double xv = x0 + (x1 - x0) * i / 4;
    o << "<text x='" << px(xv) << "' y='" << H - B + 16 << "' text-anchor='middle' font-size='11'>" << fmt(xv, 2) << "</text>";
  }
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 8 << "' text-anchor='middle' font-size='12'>signed deviation (mm)</text>";
  o << "</svg>";
  return o.str();
}

/// The verdict block: a banner (red when blocked, green when every check passed) and the checks' table.
std::string render_verdict(const nlohmann::json& v, const std::string& id, const std::string& what, const std::string& blocked_text,
                           const std::string& safe_text) {
  if (!v.is_object() || !v.contains("checks")) return {};
  const bool safe = v.value("safe", false);
  std::size_t failed = 0;
  for (const auto& c : v["checks"]) failed += c.value("passed", false) ? 0 : 1;
  std::ostringstream h;
  h << "<div id='" << id << "' class='banner " << (safe ? "safe" : "blocked") << "' data-verdict='" << (safe ? "safe" : "blocked") << "'><strong>"
    << esc(what) << ": " << (safe ? "SAFE" : "BLOCKED") << "</strong> &mdash; "
    << esc(safe ? safe_text : std::to_string(failed) + " of " + std::to_string(v["checks"].size()) + " checks did not pass; " + blocked_text);
  if (!safe)
    for (const auto& c : v["checks"])
      if (!c.value("passed", false)) h << "<br>" << esc(c.value("id", std::string())) << ": " << esc(c.value("message", std::string()));
  h << "</div>\n<table class='verdict'><tr><th>check</th><th>status</th><th>value</th><th>limit</th><th>what</th><th>result</th></tr>";
  for (const auto& c : v["checks"]) {
    const bool ok = c.value("passed", false);
    const std::string unit = c.value("unit", std::string());
    const int prec = unit == "points" || unit == "poses" ? 0 : unit == "mm3" ? 2 : 3;
    const auto num = [&](const nlohmann::json& x) { return x.is_number() ? fmt(x.get<double>(), prec) : std::string("-"); };
    h << "<tr class='" << (ok ? "pass" : "fail") << "'><td>" << esc(c.value("id", std::string())) << "</td><td>" << esc(c.value("status", std::string()))
      << "</td><td>" << num(c["value"]) << " " << esc(unit) << "</td><td>" << esc(c.value("limit", std::string())) << " "
      << num(c["threshold"]) << "</td><td>" << esc(c.value("title", std::string())) << "</td><td>" << esc(c.value("message", std::string()))
      << "</td></tr>";
  }
  h << "</table>\n";
  return h.str();
}


/// A number with its unit, rounded for reading ("1.2 mm", "47.7 min"); "-" for null.
std::string num_unit(const nlohmann::json& v, int prec, const char* unit) {
  if (!v.is_number()) return "-";
  return fmt(v.get<double>(), prec) + (unit[0] ? std::string(" ") + unit : std::string());
}

std::string duration(double s) {
  char b[64];
  if (s >= 60) std::snprintf(b, sizeof b, "%.1f min (%d min %02d s)", s / 60, static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

std::string vec_text(const nlohmann::json& v) {
  if (!v.is_array() || v.size() != 3) return "-";
  // Appended piece by piece: `"(" + std::string&&` trips GCC 12's -Wrestrict false positive.
  std::string s = "(";
  for (std::size_t k = 0; k < 3; ++k) {
    if (k) s += ", ";
    s += fmt(v[k].get<double>(), 3);
  }
  s += ")";
  return s;
}

std::string str_of(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

/// The facts of the plan a clinician reads, rounded and with units (never raw JSON).
std::string render_facts(const nlohmann::json& s) {
  if (!s.is_object()) return {};
  std::ostringstream h;
  auto row = [&](const std::string& k, const std::string& v) {
    if (!v.empty() && v != "-") h << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>";
  };
  h << "<table id='facts' class='facts'>";
  std::string tooth = str_of(s, "tooth");
  if (s.contains("fdi") && s["fdi"].is_number_integer()) tooth = std::to_string(s["fdi"].get<int>()) + " (" + tooth + ")";
  row("Tooth", tooth);
  if (s.contains("bur")) row("Bur", s["bur"].is_object() ? str_of(s["bur"], "label") : s["bur"].is_string() ? s["bur"].get<std::string>() : "");
  row("Design", str_of(s, "design"));
  if (s.contains("outward")) row("Out of the mouth", vec_text(s["outward"]) + " — " + str_of(s, "outward_source"));
  if (s.contains("tool_axis")) row("Bur axis", vec_text(s["tool_axis"]) + (s.contains("tool_axis_source") ? " — " + str_of(s, "tool_axis_source") : ""));
  if (s.contains("points")) row("Path", num_unit(s["points"], 0, "points") + ", " + num_unit(s["length_mm"], 1, "mm"));
  if (s.contains("time_s") && s["time_s"].is_number()) row("Preparation time", duration(s["time_s"].get<double>()));
  if (s.contains("protection_points"))
    row("Protection points", num_unit(s["protection_points"], 0, "") + " (the bur kept inside the finishing line; deepest " +
                                 num_unit(s["max_penetration_mm"], 3, "mm") + " into the design)");
  if (s.contains("reachable") && s["reachable"].is_boolean())
    row("UR3e", s["reachable"].get<bool>() ? "every pose reachable within the joint limits and speeds"
                                           : "NOT reachable everywhere (" + num_unit(s["unreachable_poses"], 0, "poses without a solution") + ")");
  row("Registration", str_of(s, "registration"));
  if (s.contains("obstacles") && s["obstacles"].is_object()) {
    const auto& o = s["obstacles"];
    row("Obstacles", num_unit(o["faces"], 0, "faces") + " (target tooth told apart by " + str_of(o, "target_identified_by") + ")");
  }
  if (s.contains("program_written") && s["program_written"].is_boolean())
    row("Robot program", s["program_written"].get<bool>() ? "program.script written" : "none: the plan did not pass the safety gate");
  if (s.contains("removed_mm3")) row("Removed (simulated)", num_unit(s["removed_mm3"], 1, "mm³"));
  if (s.contains("simulation_resolution_mm")) row("Simulation grid", num_unit(s["simulation_resolution_mm"], 3, "mm"));
  h << "</table>\n";
  return h.str();
}

/// Rest material (plan.json "rest_material"): the totals and a table of the deepest regions, with the
/// legend of the 3D view's highlight when it is drawn.
std::string render_rest(const nlohmann::json& s, bool drawn) {
  if (!s.is_object() || !s.contains("rest_material") || !s["rest_material"].is_object()) return {};
  const auto& r = s["rest_material"];
  std::ostringstream h;
  h << "<h2>Rest material</h2><p id='rest-summary'>Design surface the planned bur leaves more than "
    << num_unit(r["tolerance_mm"], 2, "mm") << " under material (found from the plan's swept bur" << (r.value("bounded_by_original", false) ? ", bounded by the unprepared tooth" : "")
    << "): " << num_unit(r["area_mm2"], 2, "mm²") << " of " << num_unit(r["design_area_mm2"], 1, "mm²") << " in "
    << num_unit(r["regions_total"], 0, "") << " regions, deepest " << num_unit(r["max_mm"], 3, "mm") << "; "
    << (r["coverage"].is_number() ? fmt(100 * r["coverage"].get<double>(), 1) : std::string("-")) << " % of the design within tolerance.";
  if (drawn) h << " <span class='swatch' style='background:#ff00c8'></span>highlighted in the 3D view (brighter = deeper, saturating at 0.3 mm).";
  h << "</p>\n";
  if (!r.contains("regions") || !r["regions"].is_array() || r["regions"].empty()) return h.str();
  h << "<table id='rest-regions'><tr><th>deepest</th><th>area</th><th>where</th><th>why</th></tr>";
  for (const auto& g : r["regions"])
    h << "<tr><td>" << num_unit(g["max_mm"], 3, "mm") << "</td><td>" << num_unit(g["area_mm2"], 2, "mm²") << "</td><td>" << esc(str_of(g, "location"))
      << " " << vec_text(g["at"]) << "</td><td>" << esc(str_of(g, "reason")) << "</td></tr>";
  h << "</table>\n";
  if (r["regions_total"].is_number() && r["regions_total"].get<double>() > double(r["regions"].size()))
    h << "<p>The " << r["regions"].size() << " deepest regions are listed; plan.json counts them all and rest_material.csv holds every vertex.</p>\n";
  return h.str();
}

/// Per stage: points, length, time and feed (from the toolpath).
std::string render_stages(const Toolpath<double>& P) {
  struct Acc {
    std::size_t n = 0;
    double len = 0, t = 0, fmin = 1e300, fmax = 0;
  };
  std::array<Acc, 7> acc{};
  for (std::size_t i = 0; i < P.points.size(); ++i) {
    auto& a = acc[static_cast<std::size_t>(P.points[i].segment)];
    ++a.n;
    if (i > 0) {
      a.len += (P.p_S(i) - P.p_S(i - 1)).norm();
      a.t += P.points[i].time_s - P.points[i - 1].time_s;
    }
    a.fmin = std::min(a.fmin, P.points[i].feed_mm_s);
    a.fmax = std::max(a.fmax, P.points[i].feed_mm_s);
  }
  std::ostringstream h;
  h << "<table id='stages'><tr><th>stage</th><th>points</th><th>length</th><th>time</th><th>feed</th></tr>";
  Acc tot;
  for (Segment sg : {Segment::entry, Segment::prefinishing, Segment::axial, Segment::transition, Segment::occlusal, Segment::link, Segment::exit}) {
    const auto& a = acc[static_cast<std::size_t>(sg)];
    if (a.n == 0) continue;
    tot.n += a.n, tot.len += a.len, tot.t += a.t;
    const std::string feed = std::abs(a.fmax - a.fmin) < 1e-9 ? fmt(a.fmax, 1) + " mm/s" : fmt(a.fmin, 1) + "–" + fmt(a.fmax, 1) + " mm/s";
    h << "<tr><td><span class='swatch' style='background:" << stage_colour(sg) << "'></span>" << to_string(sg) << "</td><td>" << a.n
      << "</td><td>" << fmt(a.len, 1) << " mm</td><td>" << duration(a.t) << "</td><td>" << feed << "</td></tr>";
  }
  h << "<tr class='total'><td>total</td><td>" << tot.n << "</td><td>" << fmt(tot.len, 1) << " mm</td><td>" << duration(tot.t)
    << "</td><td></td></tr></table>\n";
  return h.str();
}

/// Every warning of the design, the plan and the simulation.
std::string render_warnings(const nlohmann::json& s) {
  std::vector<std::pair<std::string, std::string>> w;
  auto take = [&](const char* key, const char* from) {
    if (s.is_object() && s.contains(key) && s[key].is_array())
      for (const auto& x : s[key])
        if (x.is_string()) w.emplace_back(from, x.get<std::string>());
  };
  take("input_warnings", "inputs");
  take("warnings", "plan");
  take("simulation_warnings", "simulation");
  std::ostringstream h;
  h << "<h2>Warnings</h2>";
  if (w.empty()) {
    h << "<p id='warnings' data-count='0'>None from the design, the plan or the simulation.</p>\n";
    return h.str();
  }
  h << "<ul id='warnings' class='warnings' data-count='" << w.size() << "'>";
  for (const auto& [from, text] : w) h << "<li><strong>" << esc(from) << ":</strong> " << esc(text) << "</li>";
  h << "</ul>\n";
  return h.str();
}

}  // namespace

std::string format_deviation_table(const DeviationTable& t) {
  std::ostringstream o;
  char line[200];
  auto rows = [&](const DeviationRows& r) {
    const std::array<std::tuple<const char*, double, double>, 4> v{{{"Minimum signed error", r.min_in_situ, r.min_best_fit},
                                                                    {"Maximum signed error", r.max_in_situ, r.max_best_fit},
                                                                    {"Root mean square error", r.rmse_in_situ, r.rmse_best_fit},
                                                                    {"90% absolute deviation", r.p90_in_situ, r.p90_best_fit}}};
    for (const auto& [name, a, b] : v) {
      std::snprintf(line, sizeof line, "%-26s %16.3f %16.3f\n", name, a, b);
      o << line;
    }
  };
  if (t.samples > 0) {
    std::snprintf(line, sizeof line, "%-26s %16s %16s   (all %zu design samples)\n", "Metric", "In-situ (mm)", "Best-fit (mm)", t.samples);
  } else {
    std::snprintf(line, sizeof line, "%-26s %16s %16s\n", "Metric", "In-situ (mm)", "Best-fit (mm)");
  }
  o << line;
  rows(t);
  for (const auto& v : t.variants) {
    std::snprintf(line, sizeof line, "%s (%zu samples):\n", v.label.c_str(), v.samples);
    o << line;
    rows(v);
  }
  return o.str();
}

std::string render_report(const ReportInput& in) {
  nlohmann::json scene;
  if (in.design_S) scene["design"] = mesh_json(*in.design_S);
  if (in.scan_S) scene["scan"] = mesh_json(*in.scan_S);
  if (in.simulated_S) scene["simulated"] = mesh_json(*in.simulated_S);
  Series feed, clearance, rate;
  if (in.path) {
    const auto& P = *in.path;
    std::vector<float> pts, cols, yaws;
    pts.reserve(P.points.size() * 3);
    for (std::size_t i = 0; i < P.points.size(); ++i) {
      const Vec3<double> p = P.p_S(i);
      const Vec3<double> y = P.X_ST.linear() * P.points[i].yaw_T;
      for (int k = 0; k < 3; ++k) {
        pts.push_back(static_cast<float>(p(k)));
        yaws.push_back(static_cast<float>(y(k)));
      }
      unsigned rgb = 0;
      std::sscanf(stage_colour(P.points[i].segment) + 1, "%x", &rgb);
      cols.push_back(float((rgb >> 16) & 255) / 255.f);
      cols.push_back(float((rgb >> 8) & 255) / 255.f);
      cols.push_back(float(rgb & 255) / 255.f);
      feed.x.push_back(P.points[i].time_s / 60.0);
      feed.y.push_back(P.points[i].feed_mm_s);
      feed.colour.push_back(stage_colour(P.points[i].segment));
      if (i < in.removal_rate_mm3_s.size()) {
        rate.x.push_back(P.points[i].time_s / 60.0);
        rate.y.push_back(in.removal_rate_mm3_s[i]);
        rate.colour.push_back(stage_colour(P.points[i].segment));
      }
      if (i < in.clearance_mm.size()) {
        clearance.x.push_back(P.points[i].time_s / 60.0);
        clearance.y.push_back(in.clearance_mm[i]);
        clearance.colour.push_back(in.clearance_mm[i] <= 0 ? "#d62728" : "#1f77b4");
      }
    }
    const Vec3<double> axis = P.axis_S();
    scene["path"] = {{"points", base64(pts.data(), pts.size() * sizeof(float))},
                     {"colours", base64(cols.data(), cols.size() * sizeof(float))},
                     {"yaws", base64(yaws.data(), yaws.size() * sizeof(float))},
                     {"count", P.points.size()},
                     {"axis", {axis.x(), axis.y(), axis.z()}},
                     {"times", nullptr}};
    std::vector<float> times;
    for (const auto& p : P.points) times.push_back(static_cast<float>(p.time_s));
    scene["path"]["times"] = base64(times.data(), times.size() * sizeof(float));
    std::vector<float> radius{static_cast<float>(P.cutter.radius_mm)};
    scene["bur_radius"] = P.cutter.radius_mm;
  }
  scene["handpiece"] = {{"head_d", in.handpiece_head_diameter_mm}, {"head_h", in.handpiece_head_height_mm},
                        {"bur_len", in.bur_length_mm}, {"body_len", in.handpiece_body_length_mm}};
  // The predicted deviation as vertex colours of the prepared tooth (the design), on the map of
  // simulation/deviation_map.hpp (blue: over-reduction, grey: on target, red: material left).
  const bool have_map = in.design_S && !in.design_deviation_mm.empty() &&
                        in.design_deviation_mm.size() == static_cast<std::size_t>(in.design_S->V.rows());
  if (have_map) {
    std::vector<float> cols;
    cols.reserve(in.design_deviation_mm.size() * 3);
    for (double v : in.design_deviation_mm) {
      const auto c = simulation::deviation_colour(v, in.deviation_range_mm);
      for (int k = 0; k < 3; ++k) cols.push_back(static_cast<float>(c[static_cast<std::size_t>(k)]) / 255.f);
    }
    scene["design_colours"] = base64(cols.data(), cols.size() * sizeof(float));
  }
  // The rest material as a highlight on the design's own colour: magenta, brighter with depth.
  const bool have_rest = in.design_S && !in.rest_mm.empty() && in.rest_mm.size() == static_cast<std::size_t>(in.design_S->V.rows());
  if (have_rest) {
    std::vector<float> cols;
    cols.reserve(in.rest_mm.size() * 3);
    for (double v : in.rest_mm) {
      const float t = v > in.rest_tolerance_mm ? static_cast<float>(0.45 + 0.55 * std::min(1.0, v / 0.3)) : 0.f;
      const float base[3] = {0xe8 / 255.f, 0xd8 / 255.f, 0xb0 / 255.f}, hi[3] = {1.f, 0.f, 0xc8 / 255.f};
      for (int k = 0; k < 3; ++k) cols.push_back(base[k] + t * (hi[k] - base[k]));
    }
    scene["rest_colours"] = base64(cols.data(), cols.size() * sizeof(float));
  }

  const nlohmann::json& S = in.summary;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'><title>" << esc(in.title) << "</title>\n<style>"
       "body{font-family:sans-serif;margin:16px;color:#222;max-width:1100px}"
       "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}"
       "table.facts th{background:#f4f4f4;font-weight:normal;width:190px}"
       "#stages td:nth-child(n+2){text-align:right}#stages tr.total td{font-weight:bold}"
       ".swatch,.legend span{display:inline-block;width:12px;height:12px;margin:0 6px 0 0;vertical-align:middle}"
       ".legend span{margin-left:12px}"
       "#view{width:100%;height:520px;border:1px solid #ccc;background:#f4f4f4;position:relative}"
       ".plot{display:block;margin:10px 0;border:1px solid #eee}"
       ".banner{padding:10px 14px;margin:10px 0;border-radius:4px;color:#fff;font-size:15px}"
       ".banner.blocked{background:#c62828}.banner.safe{background:#2e7d32}"
       "table.verdict tr.fail td{background:#fde0e0}table.verdict tr.pass td{background:#e6f4e6}"
       "ul.warnings{background:#fff8e1;border:1px solid #f0c36d;padding:8px 8px 8px 28px}"
       ".deviation{display:flex;gap:24px;flex-wrap:wrap;align-items:flex-start}"
       "#colour-bar{width:320px;height:14px;border:1px solid #999;background:linear-gradient(to right,rgb(59,76,192),rgb(221,221,221),rgb(180,4,38))}"
       "#colour-bar-labels{display:flex;justify-content:space-between;width:322px;font-size:12px}"
       ".controls{margin:6px 0}"
       "@media print{body{max-width:none;margin:8mm}.controls,#slider-row,.noprint{display:none}"
       "#view{height:420px;page-break-inside:avoid}table,.plot,.banner{page-break-inside:avoid}"
       ".banner,table.verdict td,ul.warnings,#colour-bar{-webkit-print-color-adjust:exact;print-color-adjust:exact}}"
       "</style></head><body>\n";
  h << "<h1>" << esc(in.title) << "</h1>\n";
  h << "<p>Everything is in the scan (input mesh) frame, millimetres. Generated by toothprep " << toothprep::version_string << ".</p>\n";
  if (S.is_object() && S.contains("safety"))
    h << render_verdict(S["safety"], "safety-banner", "Safety gate", "no robot program (program.script) was written for this plan.",
                        "every safety check passed; program.script was written.");
  if (S.is_object() && S.contains("simulation_safety"))
    h << render_verdict(S["simulation_safety"], "simulation-banner", "Simulation",
                        "the simulated preparation cuts what must stay.", "no neighbour is cut and no over-reduction beyond the limit.");
  h << render_warnings(S);
  h << "<h2>Plan</h2>" << render_facts(S);
  if (in.path) h << "<h3>Stages</h3>" << render_stages(*in.path);
  h << render_rest(S, have_rest);
  if (in.deviation) {
    const auto& t = *in.deviation;
    auto rows = [&](const DeviationRows& r, bool paper) {
      const double pi[4] = {-0.511, 0.757, 0.321, 0.561}, pb[4] = {-0.423, 0.245, 0.117, 0.210};
      const char* names[4] = {"Minimum signed error", "Maximum signed error", "Root mean square error", "90% absolute deviation"};
      const double a[4] = {r.min_in_situ, r.max_in_situ, r.rmse_in_situ, r.p90_in_situ}, b[4] = {r.min_best_fit, r.max_best_fit, r.rmse_best_fit, r.p90_best_fit};
      for (int k = 0; k < 4; ++k) {
        h << "<tr><td>" << names[k] << "</td><td>" << fmt(a[k]) << "</td><td>" << fmt(b[k]) << "</td>";
        if (paper) h << "<td class='paper'>" << fmt(pi[k]) << "</td><td class='paper'>" << fmt(pb[k]) << "</td>";
        else h << "<td></td><td></td>";
        h << "</tr>";
      }
    };
    h << "<h2>Predicted deviation (simulated prepared tooth vs design)</h2><div class='deviation'><div>"
         "<table id='deviation'><tr><th rowspan='2'>Metric (mm)</th><th colspan='2'>this plan, simulated</th><th colspan='2'>the paper's Table I "
         "(a molar, milled and scanned)</th></tr><tr><th>in situ</th><th>best fit</th><th>in situ</th><th>best fit</th></tr>";
    if (t.samples > 0) h << "<tr><th colspan='5'>all " << t.samples << " design samples</th></tr>";
    rows(t, true);
    for (const auto& v : t.variants) {
      h << "<tr><th colspan='5'>" << esc(v.label) << " (" << v.samples << " samples)</th></tr>";
      rows(v, false);
    }
    h << "</table><p>Positive = material left, negative = over-reduction (sign from the design's normal). The paper's values "
         "include registration, robot and scanning errors; the simulation has none of them.</p></div>";
    if (have_map) {
      const double r = in.deviation_range_mm;
      h << "<div id='deviation-legend'><strong>Deviation on the prepared tooth (3D view)</strong><div id='colour-bar'></div><div id='colour-bar-labels'>";
      for (int k = 0; k <= 4; ++k) h << "<span>" << (k == 2 ? "0" : fmt(-r + r * k / 2.0, 2)) << "</span>";
      h << "</div><div style='font-size:12px'>mm; blue: over-reduction, grey: on target, red: material left; beyond ±" << fmt(r, 2)
        << " mm the end colours</div></div>";
    }
    h << "</div>\n";
  }
  h << "<h2>3D view</h2><div class='legend'>Path stages:";
  for (Segment sg : {Segment::entry, Segment::prefinishing, Segment::axial, Segment::transition, Segment::occlusal, Segment::exit, Segment::link})
    h << "<span style='background:" << stage_colour(sg) << "'></span>" << to_string(sg);
  h << "</div><div id='view'></div>\n<p id='slider-row' class='controls'><label>Handpiece at point <input id='slider' type='range' min='0' max='"
    << (in.path && !in.path->points.empty() ? in.path->points.size() - 1 : 0)
    << "' value='0' style='width:60%'> <span id='slider-label'></span></label></p><p class='controls'>"
       "<label><input id='show-scan' type='checkbox' checked> scan</label> "
       "<label><input id='show-design' type='checkbox' checked> design</label> "
       "<label><input id='show-path' type='checkbox' checked> path</label> "
    << (have_map ? "<label><input id='show-deviation' type='checkbox' checked> deviation colours</label> " : "")
    << (have_rest ? std::string("<label><input id='show-rest' type='checkbox'") + (have_map ? "" : " checked") + "> rest material</label> " : std::string())
    << (in.simulated_S ? "<label><input id='show-simulated' type='checkbox'> simulated tooth</label> " : "")
    << "&nbsp; Drag to rotate, wheel to zoom.</p>\n";
  h << "<h2>Feed profile</h2>" << svg_plot(feed, "time (min)", "feed (mm/s)", "Feed over time, coloured by stage (the paper's Fig. 7)");
  if (!rate.x.empty())
    h << "<h2 id='removal-rate'>Removal rate</h2>"
      << svg_plot(rate, "time (min)", "removal rate (mm³/s)", "Simulated material removal rate at the planned feeds, over ±0.1 mm of path, coloured by stage");
  h << "<h2>Clearance profile</h2>"
    << svg_plot(clearance, "time (min)", "clearance (mm)", "Least distance of the bur and handpiece to the obstacles along the path (red: contact)");
  if (in.deviation) h << "<h2>Deviation histogram</h2>" << svg_histogram(*in.deviation);
  h << "\n<script id='scene-data' type='application/json'>" << scene.dump() << "</script>\n";
  // Self-check of the verdict banner for tests and users: which verdict, drawn in which colour.
  h << "<script>(function(){var t=document.body.innerText;"
       "document.body.setAttribute('data-json-visible',/[{\\[]\\s*\"|\"\\s*:|\\[\\s*\\[/.test(t)?'1':'0');"
       "var m=t.match(/[0-9]\\.[0-9]{6,}/);document.body.setAttribute('data-long-number',m?m[0]:'');"
       "var b=document.getElementById('safety-banner');if(!b)return;"
       "document.body.setAttribute('data-banner',b.getAttribute('data-verdict'));"
       "document.body.setAttribute('data-banner-colour',getComputedStyle(b).backgroundColor);})();</script>\n";
  const std::string_view three = toothprep_three_js();
  if (!three.empty()) {
    // three.cjs assigns to `exports`; give it one and publish it as window.THREE.
    h << "<script>(function(){var exports={};var module={exports:exports};\n" << three << "\nwindow.THREE=exports;})();</script>\n";
  }
  h << R"JS(<script>
(function(){
  var view = document.getElementById('view');
  if (!window.THREE) { view.textContent = '3D view unavailable: three.js was not installed when toothprep was built.'; document.body.setAttribute('data-ready', 'no-three'); return; }
  window.addEventListener('error', function(e){ document.body.setAttribute('data-view-error', String(e.message)); });
  var T = window.THREE, data = JSON.parse(document.getElementById('scene-data').textContent);
  function b64(s, Type){ var bin = atob(s), u = new Uint8Array(bin.length); for (var i=0;i<bin.length;i++) u[i]=bin.charCodeAt(i); return new Type(u.buffer); }
  var scene = new T.Scene(); scene.background = new T.Color(0xf4f4f4);
  var camera = new T.PerspectiveCamera(40, view.clientWidth / view.clientHeight, 0.1, 5000);
  var renderer;
  try { renderer = new T.WebGLRenderer({antialias:true, preserveDrawingBuffer:true}); }
  catch (e) { view.textContent = '3D view unavailable: this browser gave no WebGL context (' + e.message + ')';
              document.body.setAttribute('data-view-error', 'webgl: ' + e.message); document.body.setAttribute('data-ready', 'no-webgl'); return; }
  renderer.setSize(view.clientWidth, view.clientHeight); view.appendChild(renderer.domElement);
  scene.add(new T.AmbientLight(0xffffff, 0.6)); var sun = new T.DirectionalLight(0xffffff, 0.9); sun.position.set(1,2,3); scene.add(sun);
  var root = new T.Group(); scene.add(root);
  function addMesh(m, colour, opacity){
    var g = new T.BufferGeometry();
    g.setAttribute('position', new T.BufferAttribute(b64(m.positions, Float32Array), 3));
    g.setIndex(new T.BufferAttribute(new Uint32Array(b64(m.indices, Int32Array)), 1)); g.computeVertexNormals();
    var mat = new T.MeshPhongMaterial({color:colour, transparent:opacity<1, opacity:opacity, side:T.DoubleSide});
    var mesh = new T.Mesh(g, mat); root.add(mesh); return mesh;
  }
  var design = data.design ? addMesh(data.design, 0xe8d8b0, 1.0) : null;
  var scanMesh = data.scan ? addMesh(data.scan, 0xd0a0a0, 0.35) : null;
  var simMesh = data.simulated ? addMesh(data.simulated, 0x88aadd, 0.6) : null;
  if (simMesh) simMesh.visible = false;
  // The predicted deviation on the prepared tooth: per-vertex colours (legend beside Table I).
  var plainMat = design ? design.material : null, mapMat = null;
  if (design && data.design_colours) {
    design.geometry.setAttribute('color', new T.BufferAttribute(b64(data.design_colours, Float32Array), 3));
    mapMat = new T.MeshPhongMaterial({vertexColors:true, side:T.DoubleSide, shininess:10});
    design.material = mapMat;
    document.body.setAttribute('data-deviation-map', 'applied');
    document.body.setAttribute('data-deviation-vertices', String(design.geometry.getAttribute('color').count));
  }
  // The rest material: a second set of vertex colours on the same geometry (shown unless the deviation map is).
  var restMat = null, restColours = null;
  if (design && data.rest_colours) {
    restColours = new T.BufferAttribute(b64(data.rest_colours, Float32Array), 3);
    restMat = new T.MeshPhongMaterial({vertexColors:true, side:T.DoubleSide, shininess:10});
    if (!mapMat) { design.geometry.setAttribute('color', restColours); design.material = restMat; }
    document.body.setAttribute('data-rest-map', 'applied');
  }
  var mapColours = design && mapMat ? design.geometry.getAttribute('color') : null;
  function showColours(which){
    if (!design) return;
    if (which === 'deviation' && mapMat) { design.geometry.setAttribute('color', mapColours); design.material = mapMat; }
    else if (which === 'rest' && restMat) { design.geometry.setAttribute('color', restColours); design.material = restMat; }
    else design.material = plainMat;
  }
  var pts = null, yaws = null, times = null;
  if (data.path && data.path.count > 1) {
    pts = b64(data.path.points, Float32Array); yaws = b64(data.path.yaws, Float32Array); times = b64(data.path.times, Float32Array);
    var g = new T.BufferGeometry(); g.setAttribute('position', new T.BufferAttribute(pts, 3));
    g.setAttribute('color', new T.BufferAttribute(b64(data.path.colours, Float32Array), 3));
    var pathLine = new T.Line(g, new T.LineBasicMaterial({vertexColors:true})); root.add(pathLine);
  }
  // The handpiece: bur, head and body; z = bur axis, y = handpiece yaw (toward the flange).
  var hp = new T.Group(), grey = new T.MeshPhongMaterial({color:0x888888, transparent:true, opacity:0.7});
  var hpd = data.handpiece, br = data.bur_radius || 0.5;
  var bur = new T.Mesh(new T.CylinderGeometry(br, br, hpd.bur_len, 16), new T.MeshPhongMaterial({color:0x3050ff}));
  bur.rotation.x = Math.PI/2; bur.position.z = hpd.bur_len/2; hp.add(bur);
  var head = new T.Mesh(new T.CylinderGeometry(hpd.head_d/2, hpd.head_d/2, hpd.head_h, 24), grey);
  head.rotation.x = Math.PI/2; head.position.z = hpd.bur_len + hpd.head_h/2; hp.add(head);
  var body = new T.Mesh(new T.CylinderGeometry(hpd.head_d*0.35, hpd.head_d*0.45, hpd.body_len, 16), grey);
  body.position.set(0, hpd.body_len/2, hpd.bur_len + hpd.head_h/2); hp.add(body);
  hp.visible = !!pts; root.add(hp);
  var axis = data.path ? new T.Vector3().fromArray(data.path.axis) : new T.Vector3(0,0,1);
  function placeHandpiece(i){
    if (!pts) return;
    var p = new T.Vector3(pts[3*i], pts[3*i+1], pts[3*i+2]);
    var y = new T.Vector3(yaws[3*i], yaws[3*i+1], yaws[3*i+2]);
    if (y.lengthSq() < 1e-12) { y = new T.Vector3(0,1,0).sub(axis.clone().multiplyScalar(axis.y)); if (y.lengthSq()<1e-9) y.set(1,0,0); }
    y.normalize(); var x = new T.Vector3().crossVectors(y, axis).normalize();
    var m = new T.Matrix4().makeBasis(x, y, axis); m.setPosition(p); hp.matrixAutoUpdate = false; hp.matrix.copy(m);
    document.getElementById('slider-label').textContent = 'point ' + i + (times ? ', t = ' + (times[i]/60).toFixed(2) + ' min' : '');
  }
  var box = new T.Box3().setFromObject(design || root), centre = box.getCenter(new T.Vector3()), size = box.getSize(new T.Vector3()).length() || 10;
  root.position.sub(centre);
  var rotX = -1.0, rotZ = 0.6, dist = size * 2.2;
  function render(){ root.rotation.set(0,0,0); var q = new T.Quaternion().setFromEuler(new T.Euler(rotX, 0, rotZ, 'XZY'));
    scene.quaternion.copy(q); camera.position.set(0, 0, dist); camera.lookAt(0,0,0); renderer.render(scene, camera); }
  var drag = null;
  renderer.domElement.addEventListener('mousedown', function(e){ drag = [e.clientX, e.clientY]; });
  window.addEventListener('mouseup', function(){ drag = null; });
  window.addEventListener('mousemove', function(e){ if (!drag) return; rotZ += (e.clientX-drag[0])*0.01; rotX += (e.clientY-drag[1])*0.01; drag=[e.clientX,e.clientY]; render(); });
  renderer.domElement.addEventListener('wheel', function(e){ e.preventDefault(); dist *= e.deltaY > 0 ? 1.1 : 0.9; render(); }, {passive:false});
  var slider = document.getElementById('slider');
  slider.addEventListener('input', function(){ placeHandpiece(+slider.value); render(); });
  document.getElementById('show-scan').addEventListener('change', function(e){ if (scanMesh) scanMesh.visible = e.target.checked; render(); });
  document.getElementById('show-design').addEventListener('change', function(e){ if (design) design.visible = e.target.checked; render(); });
  document.getElementById('show-path').addEventListener('change', function(e){ if (pts) { pathLine.visible = e.target.checked; hp.visible = e.target.checked; } render(); });
  var dv = document.getElementById('show-deviation');
  var rv = document.getElementById('show-rest');
  if (dv) dv.addEventListener('change', function(e){ if (e.target.checked && rv) rv.checked = false; showColours(e.target.checked ? 'deviation' : 'none'); render(); });
  if (rv) rv.addEventListener('change', function(e){ if (e.target.checked && dv) dv.checked = false; showColours(e.target.checked ? 'rest' : (dv && dv.checked ? 'deviation' : 'none')); render(); });
  var sv = document.getElementById('show-simulated');
  if (sv) sv.addEventListener('change', function(e){ if (simMesh) simMesh.visible = e.target.checked; render(); });
  placeHandpiece(0); render();
  // Self-check for tests and users: how many distinct colours did the 3D view draw?
  try {
    var c2 = document.createElement('canvas'); c2.width = 64; c2.height = 64;
    var g2 = c2.getContext('2d'); g2.drawImage(renderer.domElement, 0, 0, 64, 64);
    var px = g2.getImageData(0, 0, 64, 64).data, seen = {};
    for (var k = 0; k < px.length; k += 4) seen[px[k] + ',' + px[k+1] + ',' + px[k+2]] = 1;
    document.body.setAttribute('data-view-colours', String(Object.keys(seen).length));
  } catch (e) { document.body.setAttribute('data-view-error', String(e)); }
  document.body.setAttribute('data-ready', '1');
})();
</script>
</body></html>
)JS";
  return h.str();
}

}  // namespace toothprep::cli
