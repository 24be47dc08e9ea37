// Uses the installed toothprep::ur: starts the loopback simulator, reads the arm's calibration from
// its primary interface, runs the dashboard pre-flight, and executes a 1 mm line with the calibrated
// model over RTDE. Exit 0 only if every step succeeds and the bur followed the line.
#include <cstdio>

#include <toothprep/pose/ur_calibration.hpp>
#include <toothprep/robot/executor.hpp>
#include <toothprep/ur/dashboard.hpp>
#include <toothprep/ur/primary_protocol.hpp>
#include <toothprep/ur/rtde_connection.hpp>
#include <toothprep/ur/ursim.hpp>

using namespace toothprep;

int main() {
  ur3e::UrSimOptions so;
  so.rtde_port = so.script_port = so.primary_port = so.dashboard_port = 0;
  so.time_scale = 0;
  ur3e::UrSim sim(so);
  sim.start();
  const auto cal = ur3e::primary::read_calibration("127.0.0.1", sim.primary_port());
  const auto model = pose::calibrated_model(pose::ur3e<double>(), cal);
  ur3e::dashboard::DashboardClient d;
  d.connect("127.0.0.1", sim.dashboard_port());
  const auto pf = ur3e::dashboard::preflight(d);
  if (!pf.ready) {
    std::fprintf(stderr, "pre-flight: %s\n", pf.problem.c_str());
    return 1;
  }
  Isometry3<double> X_FC = Isometry3<double>::Identity();
  X_FC.translation() << 0, 0, 120;
  const Isometry3<double> X0 = pose::forward(model, so.q_initial) * X_FC;
  robot::RobotPath path;
  path.X_BC = {X0, X0};
  path.X_BC[1].translation() += Vec3<double>(0, 1, 0);
  path.time_s = {0, 0.5};
  ur3e::RtdeConnectionOptions co;
  co.rtde_port = sim.rtde_port();
  co.script_port = sim.script_port();
  ur3e::RtdeConnection conn(co);
  robot::ExecutorOptions eo;
  eo.stale_timeout_s = 1.0;
  robot::Executor ex(conn, model, X_FC, eo);
  const auto res = ex.run(path);
  sim.stop();
  std::printf("%s\n", res.message.c_str());
  return res.completed && res.max_tracking_error_mm < 0.01 ? 0 : 1;
}
