#pragma once
/// \file
/// The run log: one row per controller state while the executor streams (500 Hz on an e-Series arm),
/// for traceability of a preparation — what was commanded, where the arm was, at which plan point,
/// at which speed scaling and in which modes.
///
/// `RunLogSink` receives rows; `CsvRunLog` writes them as CSV to a stream the caller owns (the library
/// never opens files itself). Columns, in order:
///
/// | column | unit | meaning |
/// |---|---|---|
/// | t_s | s | controller time (RTDE timestamp) |
/// | phase | | approach, path, hold (paused / speed 0), settle, retract, resume |
/// | plan_index | | toolpath point of the acknowledged target (−1: approach, retract, transfer) |
/// | seq, ack | | last target sequence sent, last one the controller applied |
/// | q_target_1..6 | rad | the acknowledged target |
/// | q_actual_1..6 | rad | actual_q |
/// | tcp_target_x_mm … tcp_target_rz | mm, rad | TCP of the acknowledged target (model FK), rotation vector |
/// | tcp_actual_x_mm … tcp_actual_rz | mm, rad | actual_TCP_pose as the controller reports it |
/// | speed_scaling | 0..1 | the controller's combined speed scaling |
/// | robot_mode, safety_mode, safety_status, runtime_state, program_status | | numeric codes (robot/ur_state.hpp names them) |

#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/robot/robot_connection.hpp"

namespace toothprep::robot {

struct RunLogRow {
  double t_s = 0;
  const char* phase = "path";
  std::int64_t plan_index = -1;
  std::int32_t seq = 0, ack = 0;
  pose::JointVector<double> q_target = pose::JointVector<double>::Zero();
  pose::JointVector<double> q_actual = pose::JointVector<double>::Zero();
  Isometry3<double> X_target = Isometry3<double>::Identity();   ///< mm
  Isometry3<double> X_actual = Isometry3<double>::Identity();   ///< mm
  double speed_scaling = 0;
  std::int32_t robot_mode = 0, safety_mode = 0, safety_status = 0;
  std::uint32_t runtime_state = 0;
  std::int32_t program_status = 0;
};

/// Receives one row per state; must not throw (a failing log must not stop a running arm: it records
/// the failure and carries on).
class RunLogSink {
 public:
  virtual ~RunLogSink() = default;
  virtual void row(const RunLogRow& r) noexcept = 0;
};

/// CSV writer (header on construction). `rows()` counts rows written; `failed()` reports a stream error.
class CsvRunLog final : public RunLogSink {
 public:
  explicit CsvRunLog(std::ostream& out) : out_(out) {
    out_ << "t_s,phase,plan_index,seq,ack";
    for (const char* w : {"q_target_", "q_actual_"})
      for (int j = 1; j <= 6; ++j) out_ << "," << w << j;
    for (const char* w : {"tcp_target_", "tcp_actual_"})
      for (const char* c : {"x_mm", "y_mm", "z_mm", "rx", "ry", "rz"}) out_ << "," << w << c;
    out_ << ",speed_scaling,robot_mode,safety_mode,safety_status,runtime_state,program_status\n";
  }
  void row(const RunLogRow& r) noexcept override {
    try {
      char b[1024];
      int n = std::snprintf(b, sizeof b, "%.4f,%s,%lld,%d,%d", r.t_s, r.phase, static_cast<long long>(r.plan_index),
                            r.seq, r.ack);
      for (const auto* q : {&r.q_target, &r.q_actual})
        for (int j = 0; j < 6; ++j) n += std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), ",%.7f", (*q)[j]);
      for (const auto* X : {&r.X_target, &r.X_actual}) {
        const Eigen::AngleAxisd aa(X->linear());
        const Vec3<double> rv = aa.angle() * aa.axis();
        const Vec3<double> t = X->translation();
        n += std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), ",%.5f,%.5f,%.5f,%.7f,%.7f,%.7f", t.x(), t.y(),
                           t.z(), rv.x(), rv.y(), rv.z());
      }
      n += std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), ",%.4f,%d,%d,%d,%u,%d\n", r.speed_scaling,
                         r.robot_mode, r.safety_mode, r.safety_status, r.runtime_state, r.program_status);
      out_.write(b, n);
      ++rows_;
    } catch (...) {
      failed_ = true;
    }
  }
  std::size_t rows() const { return rows_; }
  bool failed() const { return failed_ || !out_; }

 private:
  std::ostream& out_;
  std::size_t rows_ = 0;
  bool failed_ = false;
};

}  // namespace toothprep::robot
