"""Python bindings: meshes as numpy arrays, analysis, planning, simulation and evaluation on a phantom molar."""
import os
import tempfile

import numpy as np
import pytest

import toothprep as tp


@pytest.fixture(scope="module")
def molar():
    return tp.phantom("molar", seed=3, resolution_mm=0.3)


def test_mesh_roundtrip_through_a_file(molar):
    V, F = molar["prepared"]
    assert V.dtype == np.float64 and V.shape[1] == 3 and F.dtype == np.int32
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "prep.ply")
        tp.write_mesh(path, V, F)
        V2, F2 = tp.read_mesh(path)
    np.testing.assert_allclose(V2, V, atol=0)
    np.testing.assert_array_equal(F2, F)


def test_bad_file_raises_ioerror_naming_it():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "truncated.stl")
        with open(path, "wb") as f:
            f.write(b"\0" * 80 + (1000).to_bytes(4, "little") + b"\0" * 10)
        with pytest.raises(OSError, match="truncated.stl"):
            tp.read_mesh(path)


def test_prepared_tooth_has_one_boundary_loop_equal_to_the_finishing_line(molar):
    V, F = molar["prepared"]
    loops = tp.boundary_loops(V, F)
    assert len(loops) == 1
    assert isinstance(loops[0], np.ndarray) and loops[0].dtype == np.int32
    assert len(loops[0]) == len(molar["finishing_line"])


def test_analysis_finds_the_insertion_axis_within_one_degree(molar):
    V, F = molar["prepared"]
    a = tp.analyse(V, F, tooth="molar", outward=molar["outward"])
    cos = float(np.dot(a["tool_axis"], molar["insertion_axis"]))
    assert np.degrees(np.arccos(min(1.0, cos))) < 1.0
    assert a["undercut_area_mm2"] == pytest.approx(0.0, abs=1e-9)
    # The optimised axis differs from the truth by ~1e-5 rad, which moves the projected origin by ~1e-4 mm.
    np.testing.assert_allclose(a["X_ST"][:3, 3], molar["X_ST"][:3, 3], atol=1e-3)
    assert a["occlusal_axial_found"]


def test_plan_simulate_and_evaluate(molar):
    V, F = molar["prepared"]
    plan = tp.plan(V, F, tooth="molar", outward=molar["outward"], original=molar["unprepared"])
    assert len(plan) > 1000
    pts = plan.points
    assert pts.shape == (len(plan), 3)
    # Cumulative time grows and equals the sum of stage times.
    assert np.all(np.diff(plan.time_s) >= 0)
    assert plan.total_time_s == pytest.approx(sum(plan.stage_time_s.values()), rel=1e-9)
    # Yaw is orthogonal to the bur axis and points out of the mouth.
    assert np.max(np.abs(plan.yaw @ plan.axis)) < 1e-9
    assert np.min(plan.yaw @ molar["outward"]) > 0
    sim = tp.simulate(plan, *molar["unprepared"], neighbours=molar["neighbours"], resolution_mm=0.05)
    assert sim["removed_mm3"] > 10
    assert sim["neighbour_intersection_mm3"] == 0
    ev = tp.evaluate(V, F, sim["V"], sim["F"])
    assert ev["best_fit"]["rmse_mm"] < 0.1
    assert "material left" in ev["convention"]


def test_bad_arrays_are_rejected():
    with pytest.raises(ValueError):
        tp.analyse(np.zeros((3, 2)), np.zeros((1, 3), dtype=np.int32))
    with pytest.raises(ValueError):
        tp.boundary_loops(np.zeros((3, 3)), np.array([[0, 1, 5]], dtype=np.int32))


def test_plan_safety_verdict_is_one_structured_result(molar):
    """The phantom molar between its neighbours: the gate's checks, each with status, value and limit. With
    a bur clearance no plan between neighbours 0.2 mm away can keep (5 mm), the bur check fails and names the
    part, the points and the distance; without a scan the clearance cannot be checked, which also blocks."""
    V, F = molar["prepared"]
    plan = tp.plan(V, F, tooth="molar", outward=molar["outward"], original=molar["unprepared"])
    s = tp.check_plan(plan, V, F, scan=molar["scan"], original=molar["unprepared"], neighbours=molar["neighbours"])
    ids = [c.id for c in s.checks]
    assert ids == ["plan_size", "reachable", "non_cutting_moves", "cutting_depth", "shank_design", "bur_clearance",
                   "handpiece_clearance"]
    for c in s.checks:
        assert c.status in ("passed", "failed", "not checked")
        assert c.limit in ("at most", "at least")
        assert c.message
    assert s["plan_size"].value == len(plan)
    assert s["bur_clearance"].threshold == pytest.approx(0.05)
    assert s["handpiece_clearance"].threshold == pytest.approx(0.5)
    assert len(s.clearance_mm) == len(plan)
    d = s.to_dict()
    assert d["safe"] == s.safe and len(d["checks"]) == 7
    assert bool(s) == s.safe
    with pytest.raises(KeyError):
        s["no_such_check"]
    # Without a scan or neighbours nothing outside the tooth is known: not checked, and that blocks.
    bare = tp.check_plan(plan, V, F)
    assert bare["bur_clearance"].status == "not checked"
    assert not bare.safe
    assert any(c.id == "bur_clearance" for c in bare.blocking)
    # Tight thresholds: a 5 mm bur clearance cannot hold between two neighbours 0.2 mm away.
    tight = tp.check_plan(plan, V, F, scan=molar["scan"], original=molar["unprepared"], neighbours=molar["neighbours"],
                          bur_clearance_mm=5.0)
    c = tight["bur_clearance"]
    assert c.status == "failed" and not tight.safe
    assert c.value < 5.0 and c.points > 0 and c.runs >= 1
    w = c.where[0]
    assert w.part in ("flute", "shank")
    assert w.first <= w.at <= w.last < len(plan)
    np.testing.assert_allclose(w.tip_S, plan.points[w.at], atol=1e-9)
    assert "closer than 5.000 mm" in c.message


def test_rest_material_of_a_plan(molar):
    """Rest material from the plan's swept bur, bounded by the unprepared tooth: one residual per design
    vertex, regions above the tolerance (every vertex of a region above it) with their area and cause."""
    V, F = molar["prepared"]
    plan = tp.plan(V, F, tooth="molar", outward=molar["outward"], original=molar["unprepared"])
    rest = tp.rest_material(plan, V, F, original=molar["unprepared"])
    r = rest.residual_mm
    assert r.shape == (len(V),) and np.all(r >= 0)
    assert rest.max_mm == pytest.approx(float(r.max()))
    assert 0 <= rest.coverage <= 1
    assert rest.area_mm2 == pytest.approx(sum(g["area_mm2"] for g in rest.regions))
    for g in rest.regions:
        assert g["max_mm"] > rest.tolerance_mm
        assert np.all(r[g["vertices"]] > rest.tolerance_mm)
        assert g["cause"] in ("protection", "undercut", "sharper_than_any_bur", "narrower_than_bur", "flat_end_on_slope",
                              "between_passes")
        assert g["reason"]
    # A looser tolerance can only shrink the rest material.
    loose = tp.rest_material(plan, V, F, original=molar["unprepared"], tolerance_mm=0.2)
    assert loose.area_mm2 <= rest.area_mm2
    with pytest.raises(ValueError):
        tp.rest_material(plan, V, F, tolerance_mm=0.0)
