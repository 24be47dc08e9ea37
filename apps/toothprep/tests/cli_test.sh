#!/usr/bin/env bash
# End-to-end checks of the toothprep CLI as a user meets it: exit codes, messages that name the file,
# a phantom planned and simulated, the exact CSV header, and the report rendered in headless Chromium.
set -u
exe="$1"; data="$2"; work="$3"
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
check no_subcommand 2 "$exe"
check unknown_option 2 "$exe" plan --bogus
check bad_tooth 2 "$exe" plan --prep x.stl --tooth wisdom --out "$work/x"
check missing_file 1 "$exe" inspect --prep "$work/does-not-exist.stl"
expect_text missing_file "does-not-exist.stl"
check truncated_stl 1 "$exe" inspect --prep "$data/bad/stl_truncated.stl"
expect_text truncated_stl "stl_truncated.stl"
check bad_bur 1 "$exe" plan --prep "$data/bad/stl_truncated.stl" --tooth molar --outward 0,1,0 --bur flat:d=-1 --out "$work/x"

check phantom 0 "$exe" phantom --kind molar --seed 2 --resolution 0.3 --out "$work/case"
check closed_mesh 1 "$exe" inspect --prep "$work/case/unprepared.stl"
expect_text closed_mesh "closed surface"
check outward_along_axis 1 "$exe" plan --prep "$work/case/prepared.stl" --tooth molar --outward 0,0,1 --out "$work/x"
check inspect 0 "$exe" inspect --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" --tooth molar --json
expect_text inspect '"tool_axis"'
check plan 0 "$exe" plan --prep "$work/case/prepared.stl" --scan "$work/case/scan.stl" --original "$work/case/unprepared.stl" \
  --tooth molar --outward 0,1,0 --out "$work/plan" --json
expect_text plan '"time_s"'
for f in toolpath.json toolpath.csv report.html plan.json; do
  [ -s "$work/plan/$f" ] || { echo "FAIL plan: $f missing"; fail=1; }
done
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
outward=$(python3 -c "import json,sys; print(','.join(str(v) for v in json.load(open(sys.argv[1]))['outward']['direction']))" "$work/design/design.json")
check plan_real 0 "$exe" plan --prep "$work/design/prepared.stl" --scan "$work/design/scan.stl" --original "$work/design/unprepared.stl" \
  --neighbours "$work/design/neighbours.stl" --tooth molar --outward "$outward" --out "$work/plan_real"
expect_text plan_real "every pose reachable"
check simulate_not_a_plan 1 "$exe" simulate --plan "$work/case"
expect_text simulate_not_a_plan "toolpath.json"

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
fi
exit $fail
