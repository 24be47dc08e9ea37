#!/bin/sh
# toothprep-ur3e against toothprep-ursim, loopback only, free ports:
# dry run by default (nothing connects), refusal without --robot-ip, a real run on the simulator.
# usage: cli_test.sh UR3E URSIM WORKDIR
set -eu
UR3E=$1; URSIM=$2; WORK=$3
rm -rf "$WORK"; mkdir -p "$WORK/plan"
cd "$WORK"
# A 1 mm ring at 2 mm/s in the scan frame (CSV of issue 5), registration placing it in front of the arm.
awk 'BEGIN{print "index,segment,x,y,z,axis_x,axis_y,axis_z,yaw_x,yaw_y,yaw_z,feed_mm_s,time_s"; n=60; t=0; px=1; py=0;
  for(i=0;i<=n;i++){a=2*3.141592653589793*i/n; x=cos(a); y=sin(a); if(i>0){t+=sqrt((x-px)^2+(y-py)^2)/2.0};
  printf "%d,axial,%.12f,%.12f,0,0,0,1,0,0,0,2,%.12f\n", i, x, y, t; px=x; py=y}}' > plan/toolpath.csv
printf '1 0 0 -200\n0 1 0 -200\n0 0 1 150\n0 0 0 1\n' > reg.txt

fail() { echo "FAIL: $*"; [ -n "${SIM_PID:-}" ] && kill "$SIM_PID" 2>/dev/null; exit 1; }

"$URSIM" --rtde-port 0 --script-port 0 --lockstep --port-file ports.txt --log sim.log --duration 60 > sim.out &
SIM_PID=$!
i=0; while [ ! -f ports.txt ]; do i=$((i+1)); [ $i -gt 200 ] && fail "simulator did not start"; sleep 0.05; done
read RTDE SCRIPT < ports.txt

# 1. Dry run (default, even with --robot-ip): prints the plan and the first pose, writes program.script.
"$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 --rtde-port "$RTDE" --script-port "$SCRIPT" > dry.out \
  || fail "dry run exit code"
grep -q "first pose (TCP in base)" dry.out || fail "dry run does not print the first pose"
grep -q "dry run: nothing sent" dry.out || fail "dry run did not say so"
grep -q "pre-move check ok" dry.out || fail "pre-move check"
[ "$(grep -c 'movep(' plan/program.script)" -eq 60 ] || fail "program.script should hold 60 movep"
grep -q "^def toothprep_path():" plan/program.script || fail "program.script header"

# 2. --yes-move-the-robot without --robot-ip is refused.
if "$UR3E" --plan plan --registration reg.txt --yes-move-the-robot > refuse.out 2>&1; then fail "moved without --robot-ip"; fi

# 3. A run on the simulator (loopback) with both flags.
"$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 --rtde-port "$RTDE" --script-port "$SCRIPT" \
  --yes-move-the-robot --stale-timeout-s 1.0 > run.out 2>&1 || { cat run.out; fail "run on the simulator"; }
grep -q "MOVING the robot" run.out || fail "no announcement before moving"
grep -q "^done:" run.out || fail "run did not complete"

kill "$SIM_PID"; wait "$SIM_PID" || true
grep -q "program_finished" sim.log || fail "simulator log: program did not finish"
[ "$(grep -c rtde_connected sim.log)" -eq 1 ] || fail "the dry run must not connect"
echo "cli test ok"; cat run.out | tail -3
