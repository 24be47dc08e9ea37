// Tests of robot/run_log.hpp: the CSV header and one row, field by field.
#include <gtest/gtest.h>

#include <sstream>

#include "toothprep/robot/run_log.hpp"

using namespace toothprep;
using namespace toothprep::robot;

TEST(RunLog, HeaderAndRowFormat) {
  std::ostringstream out;
  CsvRunLog log(out);
  RunLogRow r;
  r.t_s = 1.234;
  r.phase = "path";
  r.plan_index = 17;
  r.seq = 101;
  r.ack = 100;
  r.q_target << 0.1, -1.5, 1.5, -1.5, -1.5, 0.2;
  r.q_actual = r.q_target;
  r.X_target.translation() << -200.5, -100.25, 150.125;
  r.X_actual = r.X_target;
  r.speed_scaling = 0.5;
  r.robot_mode = 7;
  r.safety_mode = 1;
  r.safety_status = 1;
  r.runtime_state = 2;
  r.program_status = 2;
  log.row(r);
  EXPECT_EQ(log.rows(), 1u);
  EXPECT_FALSE(log.failed());
  std::istringstream in(out.str());
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header.substr(0, 40), "t_s,phase,plan_index,seq,ack,q_target_1,");
  EXPECT_NE(header.find(",tcp_actual_rz,speed_scaling,robot_mode,safety_mode,safety_status,runtime_state,program_status"),
            std::string::npos);
  EXPECT_EQ(row.substr(0, 23), "1.2340,path,17,101,100,");
  EXPECT_NE(row.find(",-200.50000,-100.25000,150.12500,0.0000000,0.0000000,0.0000000,"), std::string::npos) << row;
  EXPECT_EQ(row.substr(row.size() - 17), ",0.5000,7,1,1,2,2");
}
