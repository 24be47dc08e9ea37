#!/usr/bin/env bash
# End-to-end checks of the toothprep CLI as a user meets it: exit codes, messages that name the file,
# a phantom planned and simulated, the exact CSV header, the safety gate (no robot program for an unsafe
# plan, exit 3), atomic output folders, and the report rendered in headless Chromium with its verdict banner.
set -u
exe="$1"; data="$2"; work="$3"; cli_md="${4:-$(dirname "$0")/../../../docs/cli.md}"
src="$(cd "$(dirname "$cli_md")/.." && pwd)"
rm -rf "$work"; mkdir -p "$work"
fail=0
check() {  # check NAME EXPECTED_RC COMMAND... ; stderr+stdout kept in $work/NAME.log
  local name="$1" want="$2"; shift 2
  "$@" >"$work/$name.log" 2>&1; local rc=$?
  if [ "$rc" != "$want" ]; then echo "FAIL $name: exit $rc, expected $want"; sed 's/^/    /' "$work/$name.log" | head -20; fail=1;
  else echo "ok   $name"; fi
}
expect_text() {  # expect_text NAME TEXT
  if ! grep -qF -- "$2" "$work/$1.log"; then echo "FAIL $1: output lacks '$2'"; sed 's/^/    /' "$work/$1.log" | head -20; fail=1; fi
}

check help 0 "$exe" --help
# Every exit code the CLI returns (the Exit enum of cli_common.hpp) is listed in its help and in docs/cli.md.
codes=$(grep -o 'enum Exit : int {[^}]*}' "$src/apps/toothprep/cli_common.hpp" | grep -o '= [0-9]*' | grep -o '[0-9]*' | sort -u)
[ -n "$codes" ] || { echo "FAIL exit codes: none found in cli_common.hpp"; fail=1; }
for code in $codes; do
  grep -qE "^  $code [a-z]" "$work/help.log" || { echo "FAIL help: exit code $code is not listed"; fail=1; }
  grep -qE "^\| $code \| " "$cli_md" || { echo "FAIL docs/cli.md: exit code $code is not in its table"; fail=1; }
done
for code in "0 ok" "1 input error" "2 usage error" "3 plan infeasible, or unsafe" "4 internal error"; do expect_text help "$code"; done
for opt in --threads --config -q -v; do expect_text help "$opt"; done
check plan_help 0 "$exe" plan --help
for opt in --bur-clearance --handpiece-clearance --design-tolerance --max-points --margin-band --allow-unsafe --force; do expect_text plan_help "$opt"; done
check no_subcommand 2 "$exe"
check unknown_option 2 "$exe" plan --bogus
check bad_tooth 2 "$exe" plan --prep x.stl --tooth wisdom --out "$work/x"
expect_text bad_tooth "molar, premolar, canine, incisor"
# Not an FDI tooth, not a bur in the catalogue: usage errors that name the valid choices.
check bad_fdi 2 "$exe" plan --prep x.stl --tooth 19 --out "$work/x"
expect_text bad_fdi "19: not an FDI tooth number"
expect_text bad_fdi "11-18, 21-28, 31-38, 41-48"
check bad_bur_code 2 "$exe" plan --prep x.stl --tooth 36 --bur 847KR-016 --out "$work/x"
expect_text bad_bur_code "856 round-end taper (012, 014, 016, 018, 021)"
expect_text bad_bur_code "SF-10"
check bad_robot 2 "$exe" plan --prep x.stl --tooth 36 --robot ur7 --out "$work/x"
expect_text bad_robot "expected ur3e, ur5e, ur10e or dh:FILE"
check burs 0 "$exe" burs
expect_text burs "856"
expect_text burs "round-end taper"
check quiet_verbose 2 "$exe" -q -v burs
check missing_file 1 "$exe" inspect --prep "$work/does-not-exist.stl"
expect_text missing_file "does-not-exist.stl"
check truncated_stl 1 "$exe" inspect --prep "$data/bad/stl_truncated.stl"
expect_text truncated_stl "stl_truncated.stl"
check bad_bur 2 "$exe" plan --prep "$data/bad/stl_truncated.stl" --tooth molar --outward 0,1,0 --bur flat:d=-1 --out "$work/x"
expect_text bad_bur "dimensions out of range"

check phantom 0 "$exe" phantom --kind 36 --seed 2 --resolution 0.3 --out "$work/case"
# A mesh in metres (the phantom scaled by 1/1000): refused with the units hint, not a geometric message.
python3 - "$work/case/prepared.stl" "$work/prepared_m.stl" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
n = struct.unpack_from("<I", b, 80)[0]
out = bytearray(b[:84])
for i in range(n):
    rec = b[84 + 50 * i: 84 + 50 * (i + 1)]
    v = struct.unpack_from("<12f", rec)
    out += struct.pack("<12f", *(v[:3] + tuple(x / 1000 for x in v[3:]))) + rec[48:]
open(sys.argv[2], "wb").write(out)
PY
check metres 1 "$exe" inspect --prep "$work/prepared_m.stl" --tooth 36
expect_text metres "the mesh looks like metres: scale by 1000?"
check closed_mesh 1 "$exe" inspect --prep "$work/case/unprepared.stl"
expect_text closed_mesh "closed surface"
check outward_along_axis 1 "$exe" plan --prep "$work/case/prepared.stl" --tooth molar --outward 0,0,1 --out "$work/x"
check inspect 0 "$exe" inspect --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" --tooth molar --json
expect_text inspect '"tool_axis"'
check plan 0 "$exe" plan --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" --original "$work/case/unprepared.stl" \
  --tooth molar --outward 0,1,0 --out "$work/plan" --json
expect_text plan '"time_s"'
expect_text plan '"safe": true'
for f in toolpath.json toolpath.csv program.script report.html plan.json clearance.csv rest_material.csv; do
  [ -s "$work/plan/$f" ] || { echo "FAIL plan: $f missing"; fail=1; }
done
# Rest material: plan.json's totals agree with the per-vertex file.
python3 - "$work/plan" <<'PY' || { echo "FAIL plan: rest material"; fail=1; }
import csv, json, sys
d = sys.argv[1]
j = json.load(open(d + "/plan.json"))["rest_material"]
r = [float(x["residual_mm"]) for x in csv.DictReader(open(d + "/rest_material.csv"))]
assert abs(max(r) - j["max_mm"]) < 1e-4, (max(r), j["max_mm"])
assert 0 <= j["coverage"] <= 1 and j["tolerance_mm"] == 0.05 and j["bounded_by_original"]
assert len(j["regions"]) == min(20, j["regions_total"])
assert all(g["max_mm"] > 0.05 and g["reason"] for g in j["regions"])
print("ok   rest material (%d vertices, %d regions, max %.3f mm, coverage %.1f %%)" % (len(r), j["regions_total"], j["max_mm"], 100 * j["coverage"]))
# Feeds by removal rate: the plan's time is the scheduled one, below the staged one, and no point
# removes faster than the cap; the toolpath's feeds never exceed the fastest cap (1.5 mm/s).
p = json.load(open(d + "/plan.json"))
f = p["feeds"]
assert f["schedule"] == "removal_rate", f
assert abs(f["scheduled_time_s"] - p["time_s"]) < 1e-6 * p["time_s"], (f, p["time_s"])
assert f["scheduled_time_s"] < f["staged_time_s"] and f["light_points"] > 0
assert f["scheduled_max_rate_mm3_s"] <= f["rate_limit_mm3_s"] * (1 + 1e-9) or f["floored_points"] > 0
feeds = [float(x["feed_mm_s"]) for x in csv.DictReader(open(d + "/toolpath.csv"))]
assert max(feeds) <= 1.5 + 1e-9 and min(feeds) > 0
print("ok   feeds by removal rate (%.1f min instead of %.1f)" % (f["scheduled_time_s"] / 60, f["staged_time_s"] / 60))
PY
check rest_tolerance_zero 2 "$exe" plan --prep "$work/case/prepared.stl" --tooth molar --outward 0,1,0 --rest-tolerance 0 --out "$work/x"
expect_text rest_tolerance_zero "--rest-tolerance"
grep -q '"format_version": 1' "$work/plan/plan.json" || { echo "FAIL plan: plan.json has no format_version"; fail=1; }
grep -q '"robot": "UR3e"' "$work/plan/plan.json" || { echo "FAIL plan: plan.json does not name the arm (UR3e by default)"; fail=1; }
grep -q '"format_version": 1' "$work/case/truth.json" || { echo "FAIL phantom: truth.json has no format_version"; fail=1; }
grep -q 'd=1.000000' "$work/plan.log" && { echo "FAIL plan: the bur is printed with six decimals"; fail=1; }
# The same plan with one thread and with all of them, quietly, from a configuration file: the same path;
# -q prints the verdict only.
printf 'threads = 1\n[plan]\nbur = "SF-10"\n' > "$work/one.toml"
check plan_threads1 0 "$exe" --config "$work/one.toml" plan --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" \
  --original "$work/case/unprepared.stl" --tooth 36 --outward 0,1,0 --out "$work/plan_t1" -q
check plan_threads0 0 "$exe" plan --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" \
  --original "$work/case/unprepared.stl" --tooth molar --outward 0,1,0 --out "$work/plan_t0" --threads 0 -v --robot ur5e
cmp -s "$work/plan_t1/toolpath.csv" "$work/plan_t0/toolpath.csv" || { echo "FAIL threads: the toolpath depends on the thread count"; fail=1; }
cmp -s "$work/plan/toolpath.csv" "$work/plan_t0/toolpath.csv" || { echo "FAIL threads: --threads 0 changed the toolpath"; fail=1; }
expect_text plan_threads1 "safety gate: PASSED"
grep -vE '^  (safety gate|simulation): |^    NOT RUN ' "$work/plan_threads1.log" | grep -q . && { echo "FAIL -q: more than the verdicts printed"; sed 's/^/    /' "$work/plan_threads1.log" | head; fail=1; }
grep -q '"label": "SF-10' "$work/plan_t1/plan.json" || { echo "FAIL --config: the [plan] bur was not used"; fail=1; }
expect_text plan_threads0 "threads"
grep -q '"robot": "UR5e"' "$work/plan_t0/plan.json" || { echo "FAIL --robot: plan.json does not name the UR5e"; fail=1; }
ls -a "$work" | grep -q '^\.plan\.' && { echo "FAIL plan: a temporary folder was left beside --out"; fail=1; }
# A non-empty --out is refused without --force (nothing is planned, the earlier run stays whole) …
check out_not_empty 1 "$exe" plan --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" --original "$work/case/unprepared.stl" \
  --tooth molar --outward 0,1,0 --out "$work/plan"
expect_text out_not_empty "not empty"
expect_text out_not_empty "--force"
[ -s "$work/plan/program.script" ] || { echo "FAIL out_not_empty: the earlier run's program.script was touched"; fail=1; }
# … and --force never deletes a folder toothprep did not write.
mkdir -p "$work/precious"; echo keep > "$work/precious/notes.txt"
check force_foreign 1 "$exe" plan --prep "$work/case/prepared.stl" --tooth molar --outward 0,1,0 --out "$work/precious" --force
expect_text force_foreign "refusing to delete"
[ -s "$work/precious/notes.txt" ] || { echo "FAIL force_foreign: a foreign file was deleted"; fail=1; }
header=$(head -1 "$work/plan/toolpath.csv")
[ "$header" = "index,segment,x,y,z,axis_x,axis_y,axis_z,yaw_x,yaw_y,yaw_z,feed_mm_s,time_s" ] || { echo "FAIL csv header: $header"; fail=1; }
check simulate 0 "$exe" simulate --plan "$work/plan" --resolution 0.08 --json
expect_text simulate '"neighbour_intersection_mm3"'
check evaluate 0 "$exe" evaluate --design "$work/plan/design.stl" --prepared "$work/plan/simulated.stl"
expect_text evaluate "Root mean square error"
# A preparation designed on the bundled real molar FDI 36 between its neighbours, then planned.
real="$data/real/sjtu-case0-lower-molar36"
check design 0 "$exe" design --unprepared "$real/Ref_Mesh_Tag=0_FDI=36.obj" \
  --neighbours "$real/Ref_Mesh_Tag=0_FDI=35.obj,$real/Ref_Mesh_Tag=0_FDI=37.obj" --tooth molar --out "$work/design" --json
expect_text design '"insertion_axis"'
expect_text design '"offset_from_neighbours_chord_mm"'
for f in prepared.stl unprepared.stl neighbours.stl scan.stl design.json; do
  [ -s "$work/design/$f" ] || { echo "FAIL design: $f missing"; fail=1; }
done
check design_missing 1 "$exe" design --unprepared "$work/nope.obj" --out "$work/x"
expect_text design_missing "nope.obj"
check design_three_neighbours 1 "$exe" design --unprepared "$real/Ref_Mesh_Tag=0_FDI=36.obj" \
  --neighbours "$real/Ref_Mesh_Tag=0_FDI=35.obj,$real/Ref_Mesh_Tag=0_FDI=37.obj,$real/Ref_Mesh_Tag=0_FDI=35.obj" --out "$work/x"
expect_text design_three_neighbours "at most two"
check design_open_prep 1 "$exe" design --unprepared "$work/case/prepared.stl" --out "$work/x"
grep -q '"format_version": 1' "$work/design/design.json" || { echo "FAIL design: design.json has no format_version"; fail=1; }
outward=$(python3 -c "import json,sys; print(','.join(str(v) for v in json.load(open(sys.argv[1]))['outward']['direction']))" "$work/design/design.json")
# The design folder planned directly (no jq): the same inputs, the design's axis and outward direction.
"$exe" plan --design "$work/design" --tooth 36 --out "$work/plan_design" --json >"$work/plan_design.log" 2>&1
rc=$?
if [ $rc = 0 ] || [ $rc = 3 ]; then echo "ok   plan_design (exit $rc)"; else echo "FAIL plan_design: exit $rc"; head -20 "$work/plan_design.log"; fail=1; fi
python3 - "$work/plan_design/plan.json" "$work/design/design.json" <<'PY' || fail=1
import json, sys
p, d = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
ok = (p["format_version"] == 1 and p["fdi"] == 36 and p["design_folder"] and "design.json" in p["outward_source"]
      and p["tool_axis_source"] == "the design's insertion axis"
      and max(abs(a - b) for a, b in zip(p["tool_axis"], d["insertion_axis"])) < 1e-9
      and sum(a * b for a, b in zip(p["outward"], d["outward"]["direction"])) > 0.99
      and all("design: " + w in p["input_warnings"] for w in d["warnings"]))
if not ok:
    print("FAIL plan_design: plan.json does not carry the design folder's inputs:", json.dumps({k: p.get(k) for k in
          ("format_version", "fdi", "design_folder", "outward_source", "tool_axis_source", "tool_axis", "outward", "input_warnings")}))
    sys.exit(1)
PY
check plan_design_missing 1 "$exe" plan --design "$work/nowhere" --out "$work/x"
expect_text plan_design_missing "nowhere"
# The real molar plans (reachable) and the gate decides: exit 0 with program.script, or exit 3 with the
# reason and no program — never a program with a failed check.
"$exe" plan --prep "$work/design/prepared.stl" --scan "$work/design/scan.stl" --original "$work/design/unprepared.stl" \
  --neighbours "$work/design/neighbours.stl" --tooth molar --outward "$outward" --out "$work/plan_real" >"$work/plan_real.log" 2>&1
rc=$?
if [ $rc = 0 ] && [ -s "$work/plan_real/program.script" ] && grep -q "PASSED" "$work/plan_real.log"; then echo "ok   plan_real (safe: program written)"
elif [ $rc = 3 ] && [ ! -e "$work/plan_real/program.script" ] && grep -q "FAILED" "$work/plan_real.log"; then
  echo "ok   plan_real (blocked: $(grep -c 'FAILED' "$work/plan_real.log") checks failed, no program)"
else echo "FAIL plan_real: exit $rc, program.script $( [ -e "$work/plan_real/program.script" ] && echo present || echo absent)"; head -30 "$work/plan_real.log"; fail=1; fi
expect_text plan_real "every pose reachable"
check simulate_not_a_plan 1 "$exe" simulate --plan "$work/case"
# A rest_material.csv that is not a list of residuals is refused, naming the file, before any work.
cp -r "$work/plan" "$work/plan_badrest"
printf 'vertex,x,y,z,residual_mm\n0,0,0,0,abc\n' > "$work/plan_badrest/rest_material.csv"
check simulate_bad_rest 1 "$exe" simulate --plan "$work/plan_badrest"
expect_text simulate_bad_rest "rest_material.csv: line 2"
expect_text simulate_not_a_plan "toolpath.json"

# Real anatomy: the lower first premolar FDI 34 between its neighbours 33 and 35 (bundled crowns). It
# plans safely: the gate and plan's own simulation pass and the robot program is written. Asked for a
# handpiece clearance this real mouth cannot give (4 mm from the scan), the same plan is blocked, exit 3,
# and no robot program exists afterwards — also not the one an earlier run left in the same folder
# (replaced with --force).
ant="$data/real/sjtu-case0-lower-anterior"
check design_34 0 "$exe" design --unprepared "$ant/Ref_Mesh_Tag=0_FDI=34.obj" \
  --neighbours "$ant/Ref_Mesh_Tag=0_FDI=33.obj,$real/Ref_Mesh_Tag=0_FDI=35.obj" --tooth premolar --out "$work/design34"
ow34=$(python3 -c "import json,sys; print(','.join(str(v) for v in json.load(open(sys.argv[1]))['outward']['direction']))" "$work/design34/design.json")
plan34=(plan --prep "$work/design34/prepared.stl" --scan "$work/design34/scan.stl" --original "$work/design34/unprepared.stl"
  --neighbours "$work/design34/neighbours.stl" --tooth premolar --outward "$ow34")
check plan34_safe 0 "$exe" "${plan34[@]}" --out "$work/plan34s"
expect_text plan34_safe "safety gate: PASSED"
expect_text plan34_safe "simulation: PASSED"
[ -s "$work/plan34s/program.script" ] || { echo "FAIL plan34_safe: no program.script"; fail=1; }
python3 - "$work/plan34s/simulation.json" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
if not (s["safe"] is True and s["neighbours_checked"] and s["neighbour_intersection_mm3"] == 0):
    print("FAIL plan34_safe: simulation.json", json.dumps(s)[:400]); sys.exit(1)
PY
cp -r "$work/plan" "$work/plan34"   # an earlier, safe run's folder: program.script, simulated.stl, simulation.json …
plan34+=(--handpiece-clearance 4)
check plan_unsafe 3 "$exe" "${plan34[@]}" --out "$work/plan34" --force
expect_text plan_unsafe "BLOCKED"
expect_text plan_unsafe "FAILED"
expect_text plan_unsafe "program.script was NOT written"
expect_text plan_unsafe "handpiece_clearance"
for f in program.script toolpath.json toolpath.csv simulated.stl simulation.json deviation_map.ply; do
  [ -e "$work/plan34/$f" ] && { echo "FAIL plan_unsafe: $f exists after a blocked plan"; fail=1; }
done
for f in plan.json report.html; do [ -s "$work/plan34/$f" ] || { echo "FAIL plan_unsafe: $f missing"; fail=1; }; done
python3 - "$work/plan34/plan.json" <<'PY' || fail=1
import json, sys
p = json.load(open(sys.argv[1]))
s = p["safety"]
bad = [c for c in s["checks"] if not c["passed"]]
ok = p["safe"] is False and s["safe"] is False and bad and not p["program_written"]
for c in bad:
    ok = ok and c["message"] and c["status"] in ("failed", "not checked")
    for w in c["where"]:
        ok = ok and w["first"] <= w["at"] <= w["last"] < p["points"] and len(w["tip_S"]) == 3 and w["part"]
if not ok:
    print("FAIL plan_unsafe: plan.json does not carry the verdict:", json.dumps(s)[:600])
    sys.exit(1)
PY
check simulate_blocked 1 "$exe" simulate --plan "$work/plan34"
expect_text simulate_blocked "blocked"
# --allow-unsafe keeps the toolpath for study, never the program.
check plan_allow_unsafe 3 "$exe" "${plan34[@]}" --out "$work/plan34u" --allow-unsafe
[ -s "$work/plan34u/toolpath.json" ] || { echo "FAIL plan_allow_unsafe: toolpath.json missing"; fail=1; }
[ -e "$work/plan34u/program.script" ] && { echo "FAIL plan_allow_unsafe: program.script written"; fail=1; }
# The executor refuses a plan the gate blocked, even with its toolpath on disk.
ur3e="$(dirname "$exe")/../ur3e/toothprep-ur3e"
if [ -x "$ur3e" ]; then
  check ur3e_refuses_unsafe 3 "$ur3e" --plan "$work/plan34u" --registration "$work/plan34u/registration.txt"
  expect_text ur3e_refuses_unsafe "safety gate"
  [ -e "$work/plan34u/program.script" ] && { echo "FAIL ur3e_refuses_unsafe: program.script written"; fail=1; }
fi
# simulate judges a toolpath against the folder's neighbours.stl: given one that occupies the tooth
# itself (the unprepared crown), it must find the cut and refuse, exit 3.
cp "$work/design34/unprepared.stl" "$work/plan34u/neighbours.stl"
check simulate_unsafe 3 "$exe" simulate --plan "$work/plan34u" --resolution 0.05 --json
expect_text simulate_unsafe '"neighbour_intersection"'
expect_text simulate_unsafe "FAILED"
python3 - "$work/plan34u/simulation.json" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
c = {k["id"]: k for k in s["simulation_safety"]["checks"]}
if not (s["safe"] is False and s["neighbour_intersection_mm3"] > 0 and not c["neighbour_intersection"]["passed"]
        and "deviation_mm_without_protection" in s and s["deviation_mm_without_protection"]["samples"] <= s["samples_used"]):
    print("FAIL simulate_unsafe: simulation.json", json.dumps(s)[:600]); sys.exit(1)
PY

# The report renders in headless Chromium without errors and draws a non-blank 3D view.
chrome=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chrome" ]; then
  echo "FAIL report: chromium is not installed (scripts/test installs it)"; fail=1
else
  "$chrome" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --use-angle=swiftshader --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$work/chrome" --virtual-time-budget=15000 \
    --enable-logging=stderr --v=0 --dump-dom "file://$work/plan/report.html" >"$work/dom.html" 2>"$work/chrome.log"
  if ! grep -q 'data-ready="1"' "$work/dom.html"; then
    echo "FAIL report: the page did not finish (data-ready)"; grep -o 'data-[a-z-]*="[^"]*"' "$work/dom.html" | head; fail=1
  fi
  colours=$(grep -o 'data-view-colours="[0-9]*"' "$work/dom.html" | grep -o '[0-9]*')
  if [ -z "$colours" ] || [ "$colours" -lt 20 ]; then echo "FAIL report: 3D view looks blank (${colours:-no} colours)"; fail=1; fi
  if grep -q 'data-view-error="' "$work/dom.html" || grep -qE 'Uncaught|CONSOLE.*[Ee]rror' "$work/chrome.log"; then
    echo "FAIL report: the page logged errors"; grep -E 'Uncaught|CONSOLE' "$work/chrome.log" | head; fail=1
  fi
  [ $fail -eq 0 ] && echo "ok   report ($colours colours in the 3D view)"
  # After simulate: the deviation as a colour map on the prepared tooth, the clearance plot kept, no JSON
  # string and no unrounded number shown.
  grep -q 'data-deviation-map="applied"' "$work/dom.html" || { echo "FAIL report: no deviation colour map in the 3D view"; fail=1; }
  grep -q 'id="deviation-legend"' "$work/dom.html" || { echo "FAIL report: no deviation legend"; fail=1; }
  grep -q 'data-json-visible="0"' "$work/dom.html" || { echo "FAIL report: a JSON string is shown"; fail=1; }
  grep -q 'data-long-number=""' "$work/dom.html" || { echo "FAIL report: an unrounded number is shown: $(grep -o 'data-long-number="[^"]*"' "$work/dom.html")"; fail=1; }
  grep -q '>no data</text>' "$work/dom.html" && { echo "FAIL report: a plot says 'no data' after simulate"; fail=1; }
  grep -q 'id="stages"' "$work/dom.html" || { echo "FAIL report: no per-stage table"; fail=1; }
  grep -q 'id="rest-summary"' "$work/dom.html" || { echo "FAIL report: no rest-material section"; fail=1; }
  grep -q 'data-rest-map="applied"' "$work/dom.html" || { echo "FAIL report: no rest-material highlight in the 3D view"; fail=1; }
  grep -q 'id="removal-rate"' "$work/dom.html" || { echo "FAIL report: no removal-rate plot after simulate"; fail=1; }
  grep -q 'data-banner="safe"' "$work/dom.html" && grep -q 'data-banner-colour="rgb(46, 125, 50)"' "$work/dom.html" \
    || { echo "FAIL report: the safe plan's report has no green banner"; fail=1; }
  # The blocked plan's report shows a red banner naming the failed checks.
  "$chrome" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --use-angle=swiftshader --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$work/chrome" --virtual-time-budget=15000 \
    --dump-dom "file://$work/plan34/report.html" >"$work/dom34.html" 2>"$work/chrome34.log"
  if grep -q 'data-banner="blocked"' "$work/dom34.html" && grep -q 'data-banner-colour="rgb(198, 40, 40)"' "$work/dom34.html" \
     && grep -q 'Safety gate: BLOCKED' "$work/dom34.html" && grep -q 'data-json-visible="0"' "$work/dom34.html"; then
    echo "ok   report banner (red: blocked, green: safe)"
  else echo "FAIL report: the blocked plan's report has no red banner"; grep -o 'data-banner[a-z-]*="[^"]*"' "$work/dom34.html"; fail=1; fi
fi
exit $fail
