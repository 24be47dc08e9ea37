"""A notebook-style walk through toothprep from Python (Debian's /usr/bin/python3 with numpy).

Run after `pip install --no-build-isolation .` (README), or from a build folder: PYTHONPATH=build/python /usr/bin/python3 examples/python_walkthrough.py
Every array is in millimetres in the scan frame; times in seconds.
"""
import numpy as np

import toothprep as tp

# %% 1. A case to plan on: a generated molar preparation with its neighbours and ground truth.
case = tp.phantom("molar", seed=1, resolution_mm=0.2)
V, F = case["prepared"]
print(f"prepared tooth: {len(V)} vertices, {len(F)} faces; one boundary loop: {len(tp.boundary_loops(V, F)) == 1}")

# %% 2. Mesh analysis (the paper's section IV-A): tool axis, undercuts, finishing line, tooth frame.
a = tp.analyse(V, F, tooth="molar", outward=case["outward"])
angle = np.degrees(np.arccos(np.clip(a["tool_axis"] @ case["insertion_axis"], -1, 1)))
print(f"tool axis {np.round(a['tool_axis'], 4)}, {angle:.3f} deg from the insertion axis; "
      f"undercut area {a['undercut_area_mm2']:.4f} mm2; finishing line {a['finishing_line_perimeter_mm']:.2f} mm")

# %% 3. The plan: pre-finishing, axial layers, transition, occlusal spiral, with staged feeds and yaw.
plan = tp.plan(V, F, tooth="molar", outward=case["outward"], original=case["unprepared"])
print(f"plan: {len(plan)} points, {plan.length_mm:.0f} mm, {plan.total_time_s / 60:.1f} min")
for stage, t in plan.stage_time_s.items():
    print(f"  {stage:13s} {t:8.1f} s")
plan.write_csv("toolpath.csv")

# %% 4. Predict the prepared tooth and its deviation table before any tooth is cut.
sim = tp.simulate(plan, *case["unprepared"], neighbours=case["neighbours"], resolution_mm=0.05)
ev = tp.evaluate(V, F, sim["V"], sim["F"])
print(f"removed {sim['removed_mm3']:.1f} mm3, neighbour intersection {sim['neighbour_intersection_mm3']} mm3")
print(ev["convention"])
for frame in ("in_situ", "best_fit"):
    s = ev[frame]
    print(f"  {frame:9s} min {s['min_mm']:+.3f}  max {s['max_mm']:+.3f}  RMSE {s['rmse_mm']:.3f}  P90 {s['p90_abs_mm']:.3f} mm")
