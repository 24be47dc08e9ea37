#!/bin/sh
# toothprep-ur3e against toothprep-ursim, loopback only, free ports: --help, --version, usage errors
# (exit 2), the dry run (connects nothing, JSON), the refusals before motion (resume index beyond the
# path, a plan folder the safety gate did not pass: exit 3; Local control, a calibration checksum that
# is not the recorded one: exit 4 — with no program started), bad DH files (exit 5), recording the
# calibration, and a complete run with the recorded calibration and a run log.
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

SIM_PID=""
fail() { echo "FAIL: $*"; [ -n "$SIM_PID" ] && kill "$SIM_PID" 2>/dev/null; exit 1; }
expect_rc() { want=$1; shift; set +e; "$@" > out.txt 2> err.txt; rc=$?; set -e
  [ "$rc" -eq "$want" ] || { cat out.txt err.txt; fail "expected exit $want, got $rc: $*"; }; }
start_sim() {   # start_sim NAME [ursim options]
  name=$1; shift
  rm -f "$name.ports"
  "$URSIM" --rtde-port 0 --script-port 0 --primary-port 0 --dashboard-port 0 --lockstep --unlock-delay-s 0 \
    --port-file "$name.ports" --log "$name.log" --duration 60 "$@" > "$name.out" &
  SIM_PID=$!
  i=0; while [ ! -f "$name.ports" ]; do i=$((i+1)); [ $i -gt 200 ] && fail "simulator $name did not start"; sleep 0.05; done
  read RTDE SCRIPT PRIMARY DASH < "$name.ports"
  PORTS="--rtde-port $RTDE --script-port $SCRIPT --primary-port $PRIMARY --dashboard-port $DASH"
}
stop_sim() { kill "$SIM_PID"; wait "$SIM_PID" || true; SIM_PID=""; }

# 1. --help and --version (exit 0), usage errors (exit 2) naming the option.
expect_rc 0 "$UR3E" --help
grep -q "Exit codes" out.txt || fail "--help does not document the exit codes"
grep -q -- "--resume-from" out.txt || fail "--help lacks --resume-from"
expect_rc 0 "$UR3E" --version
grep -q "^toothprep-ur3e " out.txt || fail "--version"
expect_rc 0 "$URSIM" --help
expect_rc 0 "$URSIM" --version
expect_rc 0 "$URSIM" --rtde-port 0 --script-port 0 --primary-port 0 --dashboard-port 0 --json --duration 0.3
python3 -c "import json; d=json.loads(open('out.txt').readline()); assert d['ports']['rtde'] > 0 and d['robot'].startswith('UR3e'), d" \
  || fail "toothprep-ursim --json"
expect_rc 2 "$UR3E" --plan plan --registration reg.txt --max-seconds abc
grep -q -- "--max-seconds" err.txt || fail "--max-seconds abc: the message does not name the option"
expect_rc 2 "$UR3E" --plan plan --registration reg.txt --no-such-option
expect_rc 2 "$UR3E" --plan plan --registration reg.txt --yes-move-the-robot
expect_rc 2 "$UR3E" --plan plan --registration reg.txt --robot kuka
grep -q "expected ur3e, ur5e, ur10e or dh:FILE" err.txt || fail "--robot kuka message"
expect_rc 2 "$UR3E" --plan plan --registration reg.txt --q-start 1,2,x,4,5,6
expect_rc 2 "$URSIM" --fault nonsense --fault-at-cycle 1
expect_rc 5 "$UR3E" --plan plan --registration missing.txt
expect_rc 5 "$UR3E" --plan plan --registration reg.txt --robot dh:missing.dh

start_sim main
# 2. Dry run (default, even with --robot-ip): prints the plan and the first pose, writes program.script,
#    connects nothing; --json gives one object on stdout.
expect_rc 0 "$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 $PORTS
grep -q "first pose (TCP in base)" out.txt || fail "dry run does not print the first pose"
grep -q "dry run: nothing sent" out.txt || fail "dry run did not say so"
grep -q "pre-move check ok" out.txt || fail "pre-move check"
[ "$(grep -c 'movep(' plan/program.script)" -eq 60 ] || fail "program.script should hold 60 movep"
grep -q "^def toothprep_path():" plan/program.script || fail "program.script header"
grep -q "set_payload(" plan/program.script || fail "program.script declares no payload"
expect_rc 0 "$UR3E" --plan plan --registration reg.txt --json
python3 -c "import json,sys; d=json.load(open('out.txt')); assert d['exit_code']==0 and d['status']=='dry_run' and d['pre_move_check']['ok'], d" \
  || fail "dry-run JSON"
# 3. --resume-from beyond the path: exit 3, nothing connects.
expect_rc 3 "$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot --resume-from 61
grep -q "beyond the path" err.txt || fail "resume index message"
# 3b. A plan folder the safety gate did not pass (plan.json says so, or lacks the verdict): exit 3,
#     no program.script, nothing connects (the simulator log below counts the RTDE connections).
mkdir -p blocked; cp plan/toolpath.csv blocked/
printf '{"safe": false, "safety": {"safe": false, "checks": []}}\n' > blocked/plan.json
expect_rc 3 "$UR3E" --plan blocked --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot
grep -q "did not pass toothprep's safety gate" err.txt || { cat err.txt; fail "blocked plan message"; }
[ -e blocked/program.script ] && fail "a blocked plan got a program.script"
expect_rc 3 "$UR3E" --plan blocked --registration reg.txt
[ -e blocked/program.script ] && fail "a blocked plan got a program.script (dry run)"
printf '{"safe": true, "safety": {"safe": false}}\n' > blocked/plan.json
expect_rc 3 "$UR3E" --plan blocked --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot --resume-from 3
printf '{"tool": "toothprep"}\n' > blocked/plan.json
expect_rc 3 "$UR3E" --plan blocked --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot
printf '{"safe": tru' > blocked/plan.json
expect_rc 5 "$UR3E" --plan blocked --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot
grep -q "plan.json: not valid JSON" err.txt || fail "invalid plan.json message"
[ -e blocked/program.script ] && fail "a blocked plan got a program.script"
# 4. Record the calibration (reads the primary interface only), then a run with it and a run log.
expect_rc 0 "$UR3E" --robot-ip 127.0.0.1 $PORTS --save-calibration arm.dh
grep -q "^checksum " arm.dh || fail "the saved calibration has no checksum"
expect_rc 0 "$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot \
  --calibration arm.dh --stale-timeout-s 1.0 --json
python3 -c "
import json; d=json.load(open('out.txt'))
assert d['status']=='completed' and d['calibration']['checksum_verified'] and d['result']['max_tracking_error_mm'] < 0.01, d
assert d['preflight']['ready'], d" || { cat err.txt; fail "run on the simulator"; }
grep -q "MOVING the robot" err.txt || fail "no announcement before moving"
[ "$(wc -l < plan/run_log.csv)" -gt 1000 ] || fail "run log too short"
head -1 plan/run_log.csv | grep -q "^t_s,phase,plan_index" || fail "run log header"
# 5. Bad DH files (NaN, five joints): exit 5 naming the file and line, nothing connects.
cp arm.dh nan.dh; sed -i '0,/^joint /s/^joint \([^ ]*\) \([^ ]*\) [^ ]*/joint \1 \2 nan/' nan.dh
grep -v '^joint' arm.dh > five.dh; grep '^joint' arm.dh | head -5 >> five.dh
expect_rc 5 "$UR3E" --plan plan --registration reg.txt --robot dh:nan.dh --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot
grep -q "nan.dh:[0-9]*: joint 1 alpha is not a finite number (nan)" err.txt || { cat err.txt; fail "NaN DH message"; }
expect_rc 5 "$UR3E" --plan plan --registration reg.txt --robot dh:five.dh --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot
grep -q "five.dh: 5 joint lines, a 6-R arm needs exactly six" err.txt || { cat err.txt; fail "five-joint DH message"; }
stop_sim
grep -q "program_finished" main.log || fail "simulator log: program did not finish"
[ "$(grep -c rtde_connected main.log)" -eq 1 ] || fail "only the real run may connect RTDE"

# 5. Local control: the pre-flight says what to do on the pendant, exit 4, no program.
start_sim local --local-control
expect_rc 4 "$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot --calibration arm.dh
grep -q "Remote Control" out.txt || fail "local control: no instruction"
stop_sim
grep -q "program_started" local.log && fail "local control: a program was started"
grep -q "rtde_connected" local.log && fail "local control: RTDE connected"

# 6. A calibration message whose checksum is not the recorded one: exit 4, no program, no motion.
start_sim bad --corrupt-checksum
expect_rc 4 "$UR3E" --plan plan --registration reg.txt --robot-ip 127.0.0.1 $PORTS --yes-move-the-robot --calibration arm.dh
grep -q "checksum mismatch" err.txt || fail "bad checksum message"
grep -q "joint 3 checksum" err.txt || fail "bad checksum: the joint is not named"
stop_sim
grep -q "program_started" bad.log && fail "bad checksum: a program was started"
grep -q "target_received" bad.log && fail "bad checksum: a motion command was sent"

echo "cli test ok"
