#pragma once
/// \file
/// URScript generation: (1) the control program uploaded on port 30002 that follows streamed joint
/// targets through RTDE input registers, and (2) a standalone program (`program.script`) that runs a
/// whole path on the controller without streaming.
///
/// Register mailbox of the control program (R = `register_offset`, default 24: the range UR reserves
/// for external RTDE clients):
/// | register                      | direction | meaning |
/// |-------------------------------|-----------|---------|
/// | input_int_register_R          | in        | target sequence number (increments by 1 per target) |
/// | input_int_register_R+1        | in        | command: 0 idle, 1 follow, 2 finish, 3 stop (`ControlCommand`) |
/// | input_double_register_R..R+5  | in        | joint target q1..q6, rad |
/// | output_int_register_R         | out       | acknowledged sequence (the last target applied) |
/// | output_int_register_R+1       | out       | status (`ProgramStatus`) |
/// The program acts on "follow" and "finish" only after it has seen "idle" once (so a command left in the
/// register by an earlier session never reaches it); "stop" is obeyed at any time. It applies a target
/// when the sequence changes while the command is "follow" (servoj with
/// t = one control period, so it runs once per 2 ms cycle), holds the last target otherwise, and calls
/// stopl when (a) the command is "stop", or (b) no new target arrived for `watchdog_cycles` cycles
/// after following began (its own watchdog). rtde_set_watchdog on the command register (the client
/// writes it every cycle) with action "stop" is the backstop if the RTDE client vanishes before
/// following starts. Before anything else it declares the TCP (`set_tcp`, the bur tip in the flange)
/// and the payload (`set_payload`, mass and centre of gravity in the flange) so the controller's TCP
/// speed limits, safety planes, `actual_TCP_pose` and collision detection act on the bur and the
/// handpiece's mass, not on a bare flange. Units at this boundary: metres, radians, seconds.

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/pose/robot_model.hpp"

namespace toothprep::robot {

/// Options of the streaming control program.
struct ControlProgramOptions {
  int register_offset = 24;           ///< R: registers R..R+5 (doubles), R and R+1 (ints); 0..42
  int watchdog_cycles = 2;            ///< stopl after this many cycles without a new target (≥ 1)
  double rtde_watchdog_hz = 10.0;     ///< rtde_set_watchdog minimum update frequency of the command register
  double servo_lookahead_s = 0.03;    ///< servoj lookahead_time (0.03..0.2)
  double servo_gain = 300.0;          ///< servoj gain (100..2000)
  double stop_deceleration_m_s2 = 1.0;   ///< stopl deceleration
  double control_period_s = 0.002;    ///< servoj t (e-Series: 0.002)
  Isometry3<double> X_FC = Isometry3<double>::Identity();   ///< TCP (bur tip) in the flange, mm: set_tcp
  double payload_kg = 0;              ///< set_payload mass (robot/payload.hpp), 0..35 kg
  Vec3<double> payload_cog_F_mm = Vec3<double>::Zero();   ///< set_payload centre of gravity in the flange, mm
};

/// The first line after `def` of the control program; the simulator recognises the program by it
/// and reads its parameters (key=value) from the same line.
inline constexpr const char* control_program_tag = "# toothprep-control v1";

namespace detail {
inline std::string fmt(double v, int prec = 10) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}
inline void check_control_options(const ControlProgramOptions& o) {
  if (o.register_offset < 0 || o.register_offset > 42)
    throw InputError("control program: register_offset must be in 0..42 (uses R..R+5)");
  if (o.watchdog_cycles < 1) throw InputError("control program: watchdog_cycles must be ≥ 1");
  if (!(o.rtde_watchdog_hz > 0)) throw InputError("control program: rtde_watchdog_hz must be > 0");
  if (!(o.servo_lookahead_s >= 0.03 && o.servo_lookahead_s <= 0.2))
    throw InputError("control program: servo_lookahead_s must be in [0.03, 0.2]");
  if (!(o.servo_gain >= 100 && o.servo_gain <= 2000))
    throw InputError("control program: servo_gain must be in [100, 2000]");
  if (!(o.stop_deceleration_m_s2 > 0)) throw InputError("control program: stop deceleration must be > 0");
  if (!(o.control_period_s > 0)) throw InputError("control program: control period must be > 0");
  if (!o.X_FC.matrix().allFinite()) throw InputError("control program: the TCP is not finite");
  if (!(o.payload_kg >= 0 && o.payload_kg <= 35)) throw InputError("control program: payload mass must be in [0, 35] kg");
  if (!o.payload_cog_F_mm.allFinite()) throw InputError("control program: payload centre of gravity is not finite");
}
}  // namespace detail

/// A UR pose literal `p[x, y, z, rx, ry, rz]` (m, rotation vector rad) of a pose given in mm.
inline std::string ur_pose_literal(const Isometry3<double>& X_mm) {
  const Eigen::AngleAxisd aa(X_mm.linear());
  const Vec3<double> rv = aa.axis() * aa.angle();
  const Vec3<double> t = X_mm.translation() / 1000.0;
  return "p[" + detail::fmt(t.x()) + ", " + detail::fmt(t.y()) + ", " + detail::fmt(t.z()) + ", " +
         detail::fmt(rv.x()) + ", " + detail::fmt(rv.y()) + ", " + detail::fmt(rv.z()) + "]";
}

/// A URScript list `[x, y, z]` of a vector (already in the script's units).
inline std::string ur_vector_literal(const Vec3<double>& v) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "[" + std::string&&.
  std::string s = "[";
  s += detail::fmt(v.x());
  s += ", ";
  s += detail::fmt(v.y());
  s += ", ";
  s += detail::fmt(v.z());
  s += "]";
  return s;
}

/// The control program text (`def toothprep_control(): … end\n`). Throws InputError on bad options.
inline std::string control_program(const ControlProgramOptions& o = {}) {
  detail::check_control_options(o);
  const int R = o.register_offset;
  const std::string r = std::to_string(R), r1 = std::to_string(R + 1);
  const std::string a = detail::fmt(o.stop_deceleration_m_s2);
  const std::string servo = "servoj(q, 0, 0, " + detail::fmt(o.control_period_s) + ", " +
                            detail::fmt(o.servo_lookahead_s) + ", " + detail::fmt(o.servo_gain) + ")";
  std::ostringstream s;
  s << "def toothprep_control():\n"
    << "  " << control_program_tag << " register_offset=" << R << " watchdog_cycles=" << o.watchdog_cycles
    << " rtde_watchdog_hz=" << detail::fmt(o.rtde_watchdog_hz) << " lookahead=" << detail::fmt(o.servo_lookahead_s)
    << " gain=" << detail::fmt(o.servo_gain) << " stop_a=" << a << "\n"
    << "  # Follows joint targets streamed over RTDE; see toothprep/robot/urscript.hpp for the mailbox.\n"
    << "  set_tcp(" << ur_pose_literal(o.X_FC) << ")\n"
    << "  set_payload(" << detail::fmt(o.payload_kg) << ", " << ur_vector_literal(o.payload_cog_F_mm / 1000.0) << ")\n"
    << "  write_output_integer_register(" << r << ", read_input_integer_register(" << r << "))\n"
    << "  write_output_integer_register(" << r1 << ", 1)\n"
    << "  rtde_set_watchdog(\"input_int_register_" << r1 << "\", " << detail::fmt(o.rtde_watchdog_hz)
    << ", \"stop\")\n"
    << "  last = read_input_integer_register(" << r << ")\n"
    << "  q = get_actual_joint_positions()\n"
    << "  stale = 0\n"
    << "  following = False\n"
    << "  armed = False\n"
    << "  while True:\n"
    << "    cmd = read_input_integer_register(" << r1 << ")\n"
    << "    if cmd == 0:\n"
    << "      armed = True\n"
    << "    end\n"
    << "    if cmd == 3:\n"
    << "      stopl(" << a << ")\n"
    << "      write_output_integer_register(" << r1 << ", 5)\n"
    << "      halt\n"
    << "    elif armed and cmd == 2:\n"
    << "      break\n"
    << "    end\n"
    << "    seq = read_input_integer_register(" << r << ")\n"
    << "    if armed and cmd == 1 and seq != last:\n"
    << "      q = [";
  for (int j = 0; j < 6; ++j) s << (j ? ", " : "") << "read_input_float_register(" << (R + j) << ")";
  s << "]\n"
    << "      last = seq\n"
    << "      stale = 0\n"
    << "      following = True\n"
    << "      write_output_integer_register(" << r << ", seq)\n"
    << "      write_output_integer_register(" << r1 << ", 2)\n"
    << "      " << servo << "\n"
    << "    elif following:\n"
    << "      stale = stale + 1\n"
    << "      if stale >= " << o.watchdog_cycles << ":\n"
    << "        stopl(" << a << ")\n"
    << "        write_output_integer_register(" << r1 << ", 4)\n"
    << "        halt\n"
    << "      end\n"
    << "      " << servo << "\n"
    << "    else:\n"
    << "      sync()\n"
    << "    end\n"
    << "  end\n"
    << "  stopj(2.0)\n"
    << "  write_output_integer_register(" << r1 << ", 3)\n"
    << "end\n";
  return s.str();
}

/// The stop program sent on the script port when the executor aborts: a new program aborts the running
/// control program, and this one decelerates the tool with stopl.
inline std::string stop_program(double deceleration_m_s2 = 1.0) {
  return "def toothprep_stop():\n  stopl(" + detail::fmt(deceleration_m_s2) + ")\nend\n";
}


/// Isometry in mm → UR pose vector (m, rotation vector rad), as RTDE carries actual_TCP_pose.
inline std::array<double, 6> to_ur_pose(const Isometry3<double>& X_mm) {
  const Eigen::AngleAxisd aa(X_mm.linear());
  const Vec3<double> rv = aa.axis() * aa.angle();
  const Vec3<double> t = X_mm.translation() / 1000.0;
  return {t.x(), t.y(), t.z(), rv.x(), rv.y(), rv.z()};
}

/// UR pose vector (m, rotation vector) → Isometry in mm.
inline Isometry3<double> from_ur_pose(const std::array<double, 6>& p) {
  Isometry3<double> X = Isometry3<double>::Identity();
  const Vec3<double> rv(p[3], p[4], p[5]);
  const double ang = rv.norm();
  if (ang > 0) X.linear() = Eigen::AngleAxisd(ang, rv / ang).toRotationMatrix();
  X.translation() = Vec3<double>(p[0], p[1], p[2]) * 1000.0;
  return X;
}

/// Options of the standalone program.
struct StandaloneProgramOptions {
  std::string name = "toothprep_path";      ///< URScript function name
  Isometry3<double> X_FC = Isometry3<double>::Identity();   ///< TCP (bur tip) in the flange, mm
  double payload_kg = 0;                    ///< set_payload mass, kg
  Vec3<double> payload_cog_F_mm = Vec3<double>::Zero();   ///< set_payload centre of gravity in the flange, mm
  double acceleration_m_s2 = 0.5;           ///< movep/movel tool acceleration
  double blend_mm = 0.01;                   ///< movep blend radius (capped at 40 % of the shorter neighbour segment)
  double approach_joint_speed_rad_s = 0.2;  ///< movej to the first configuration
  double approach_joint_accel_rad_s2 = 0.5;
  std::string header_comment;               ///< extra comment lines (already without '#')
};

/// A standalone URScript program for the whole path: set_tcp, a movej to `q_start` (the first pose's
/// joint configuration, chosen by the caller's IK so the controller keeps that branch), then one movep
/// per pose at its feed (process moves keep the tool speed constant across blends). Poses X_BC are the
/// TCP in the robot base, mm; `feed_mm_s[i]` is the feed used to reach pose i (the first is ignored).
/// Throws InputError on empty input, size mismatch, non-positive feeds or non-finite values.
inline std::string standalone_program(const std::vector<Isometry3<double>>& X_BC, const std::vector<double>& feed_mm_s,
                                      const pose::JointVector<double>& q_start,
                                      const StandaloneProgramOptions& o = {}) {
  if (X_BC.empty()) throw InputError("standalone program: empty path");
  if (feed_mm_s.size() != X_BC.size())
    throw InputError("standalone program: " + std::to_string(feed_mm_s.size()) + " feeds for " +
                     std::to_string(X_BC.size()) + " poses");
  if (!q_start.allFinite()) throw InputError("standalone program: non-finite start configuration");
  std::ostringstream s;
  s << "def " << o.name << "():\n"
    << "  # Generated by toothprep: " << X_BC.size() << " poses, TCP = bur tip centre, base frame, m/rad.\n";
  if (!o.header_comment.empty()) {
    std::istringstream hc(o.header_comment);
    for (std::string line; std::getline(hc, line);) s << "  # " << line << "\n";
  }
  s << "  set_tcp(" << ur_pose_literal(o.X_FC) << ")\n"
    << "  set_payload(" << detail::fmt(o.payload_kg) << ", " << ur_vector_literal(o.payload_cog_F_mm / 1000.0) << ")\n"
    << "  movej([";
  for (int j = 0; j < 6; ++j) s << (j ? ", " : "") << detail::fmt(q_start[j]);
  s << "], a=" << detail::fmt(o.approach_joint_accel_rad_s2) << ", v=" << detail::fmt(o.approach_joint_speed_rad_s)
    << ")\n";
  double planned_s = 0;
  for (std::size_t i = 0; i < X_BC.size(); ++i) {
    if (!X_BC[i].matrix().allFinite()) throw InputError("standalone program: non-finite pose " + std::to_string(i));
    if (i == 0) {
      s << "  movel(" << ur_pose_literal(X_BC[0]) << ", a=" << detail::fmt(o.acceleration_m_s2) << ", v=0.005)\n";
      continue;
    }
    if (!(feed_mm_s[i] > 0)) throw InputError("standalone program: feed of pose " + std::to_string(i) + " is not > 0");
    const double seg = (X_BC[i].translation() - X_BC[i - 1].translation()).norm();
    planned_s += seg / feed_mm_s[i];
    double r = o.blend_mm;
    r = std::min(r, 0.4 * seg);
    if (i + 1 < X_BC.size()) r = std::min(r, 0.4 * (X_BC[i + 1].translation() - X_BC[i].translation()).norm());
    else r = 0;
    s << "  movep(" << ur_pose_literal(X_BC[i]) << ", a=" << detail::fmt(o.acceleration_m_s2)
      << ", v=" << detail::fmt(feed_mm_s[i] / 1000.0) << ", r=" << detail::fmt(r / 1000.0, 6) << ")\n";
  }
  s << "  stopl(" << detail::fmt(o.acceleration_m_s2) << ")\n"
    << "  # planned path time " << detail::fmt(planned_s, 8) << " s\n"
    << "end\n";
  return s.str();
}

namespace detail {
/// The numbers inside the first `call(` … `)` of `text` (brackets and a leading `p` skipped).
inline std::vector<double> call_numbers(const std::string& text, const std::string& call) {
  std::vector<double> out;
  std::size_t at = 0;
  while ((at = text.find(call + "(", at)) != std::string::npos) {
    // Only a statement: start of line (after indentation).
    std::size_t b = at;
    while (b > 0 && (text[b - 1] == ' ' || text[b - 1] == '\t')) --b;
    if (b == 0 || text[b - 1] == '\n') break;
    at += call.size();
  }
  if (at == std::string::npos) return out;
  const std::size_t open = at + call.size() + 1;
  const std::size_t close = text.find(')', open);
  if (close == std::string::npos) return out;
  std::string args = text.substr(open, close - open);
  for (char& c : args)
    if (c == '[' || c == ']' || c == ',' || c == 'p') c = ' ';
  std::istringstream in(args);
  for (double v; in >> v;) out.push_back(v);
  return out;
}
}  // namespace detail

/// The TCP a program declares with its first `set_tcp(p[x, y, z, rx, ry, rz])` statement (m, rad),
/// or nullopt. What a controller — or the simulator — reads from the program.
inline std::optional<std::array<double, 6>> parse_set_tcp(const std::string& program) {
  const auto v = detail::call_numbers(program, "set_tcp");
  if (v.size() != 6) return std::nullopt;
  return std::array<double, 6>{v[0], v[1], v[2], v[3], v[4], v[5]};
}

/// The payload a program declares with its first `set_payload(m, [cx, cy, cz])` (kg, m), or nullopt.
inline std::optional<std::pair<double, std::array<double, 3>>> parse_set_payload(const std::string& program) {
  const auto v = detail::call_numbers(program, "set_payload");
  if (v.size() != 4) return std::nullopt;
  return std::pair{v[0], std::array<double, 3>{v[1], v[2], v[3]}};
}

/// Writes a program to a file (e.g. DIR/program.script). Throws IoError naming the file.
inline void write_script(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open for writing");
  f << text;
  if (!f) throw IoError(path + ": write failed");
}

}  // namespace toothprep::robot
