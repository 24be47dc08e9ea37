"""The package as a user meets it: version, paths as os.PathLike, numpy arrays for every array result,
PlanInfeasible apart from InputError, teeth as FDI numbers, burs from the catalogue, and the bindings for
design, outward suggestion, reachability, URScript, deviation maps and the contact kernels."""
import math
import pathlib
import re
import tempfile

import numpy as np
import pytest

import toothprep as tp


@pytest.fixture(scope="module")
def molar():
    return tp.phantom(36, seed=3, resolution_mm=0.3)


@pytest.fixture(scope="module")
def molar_plan(molar):
    V, F = molar["prepared"]
    return tp.plan(V, F, tooth=36, outward=molar["outward"], original=molar["unprepared"])


def test_version_is_the_projects():
    assert re.fullmatch(r"\d+\.\d+\.\d+", tp.__version__)
    try:
        from importlib.metadata import PackageNotFoundError, version
        installed = version("toothprep")
    except Exception:  # imported from a build folder: compare with the source tree's CMakeLists.txt
        installed = None
    if installed is not None:
        assert installed == tp.__version__
    else:
        cmake = (pathlib.Path(__file__).resolve().parents[2] / "CMakeLists.txt").read_text()
        assert re.search(r"project\(toothprep VERSION ([0-9.]+)", cmake).group(1) == tp.__version__


def test_paths_may_be_pathlib(molar, molar_plan):
    V, F = molar["prepared"]
    with tempfile.TemporaryDirectory() as d:
        p = pathlib.Path(d) / "prep.stl"
        tp.write_mesh(p, V, F)
        V2, F2 = tp.read_mesh(p)
        assert V2.shape == V.shape and F2.shape == F.shape
        j = pathlib.Path(d) / "toolpath.json"
        molar_plan.write_json(j)
        molar_plan.write_csv(pathlib.Path(d) / "toolpath.csv")
        again = tp.read_toolpath(j)
        assert len(again) == len(molar_plan)
        np.testing.assert_allclose(again.points, molar_plan.points, atol=1e-9)
        # A missing file is an IoError (an OSError) naming it, also through a Path.
        with pytest.raises(OSError, match="nope.stl"):
            tp.read_mesh(pathlib.Path(d) / "nope.stl")


def test_every_array_result_is_a_numpy_array(molar, molar_plan):
    p = molar_plan
    for a in (p.points, p.yaw, p.axis, p.feed_mm_s, p.time_s, p.X_ST, p.protection_indices, p.protection_penetration_mm):
        assert isinstance(a, np.ndarray)
    assert p.segments.dtype.kind == "U" and p.segments.shape == (len(p),)
    assert set(np.unique(p.segments)) <= {"entry", "prefinishing", "axial", "transition", "occlusal", "exit", "link"}
    assert p.protection_indices.dtype == np.int64 and p.protection_indices.shape == p.protection_penetration_mm.shape
    V, F = molar["prepared"]
    a = tp.analyse(V, F, tooth=36, outward=molar["outward"])
    for k in ("tool_axis", "undercut_faces", "finishing_line", "finishing_line_vertices", "X_ST", "face_labels"):
        assert isinstance(a[k], np.ndarray), k
    ev = tp.evaluate(V, F, V, F)
    for frame in ("in_situ", "best_fit"):
        assert isinstance(ev[frame]["histogram_edges_mm"], np.ndarray)
        assert isinstance(ev[frame]["histogram_counts"], np.ndarray)
        assert len(ev[frame]["histogram_edges_mm"]) == len(ev[frame]["histogram_counts"]) + 1
    assert isinstance(ev["signed_mm"], np.ndarray) and ev["signed_mm"].shape == (ev["points"].shape[0],)
    # The design against itself: no deviation anywhere.
    assert np.max(np.abs(ev["signed_mm"])) < 1e-9


def test_infeasible_plan_is_not_an_input_error(molar):
    """A molar's plan has tens of thousands of points: bounded to 100, valid input gives no plan."""
    V, F = molar["prepared"]
    with pytest.raises(tp.PlanInfeasible) as e:
        tp.plan(V, F, tooth="molar", outward=molar["outward"], max_points=100)
    assert isinstance(e.value, tp.Infeasible) and isinstance(e.value, RuntimeError)
    assert not isinstance(e.value, ValueError)
    assert "infeasible" in str(e.value) and "max_points = 100" in str(e.value)
    with pytest.raises(tp.InputError, match="max_points"):
        tp.plan(V, F, tooth="molar", outward=molar["outward"], max_points=0)
    with pytest.raises(tp.InputError):
        tp.plan(V, F, tooth="molar", outward=[0, 0, 0])


def test_teeth_by_fdi_number_and_bad_numbers(molar):
    V, F = molar["prepared"]
    a36 = tp.analyse(V, F, tooth=36, outward=molar["outward"])
    amol = tp.analyse(V, F, tooth="molar", outward=molar["outward"])
    np.testing.assert_allclose(a36["X_ST"], amol["X_ST"])
    assert "occlusal_axial_found" in tp.analyse(V, F, tooth="46", outward=molar["outward"])
    assert "occlusal_axial_found" not in tp.analyse(V, F, tooth=11, outward=molar["outward"])  # an incisor: no occlusal split
    with pytest.raises(tp.InputError, match=r"19 is not an FDI tooth number.*11-18, 21-28, 31-38, 41-48"):
        tp.analyse(V, F, tooth=19)
    with pytest.raises(tp.InputError, match="molar, premolar, canine, incisor"):
        tp.analyse(V, F, tooth="wisdom")


def test_cutters_from_the_catalogue_and_by_dimensions():
    c = tp.Cutter("856-016")
    assert c.kind == "taper_round" and c.code == "856-016"
    assert c.max_radius_mm == pytest.approx(0.8, abs=1e-12)
    assert c.flute_length_mm == pytest.approx(8.0)
    assert c.half_angle_deg == pytest.approx(2.0)
    # The profile grows from the tip to the top of the flute and is 0 outside it.
    r = c.radius_at_height([0.0, 4.0, 8.0, 9.0])
    assert isinstance(r, np.ndarray) and r[0] < r[1] < r[2] and r[3] == 0.0
    sf = tp.Cutter("SF-10")
    assert (sf.kind, sf.radius_mm, sf.flute_length_mm) == ("flat", 0.5, 4.0)
    assert tp.Cutter(sf.spec).radius_mm == 0.5
    assert tp.Cutter.ball(1.2).radius_mm == pytest.approx(0.6)
    assert tp.Cutter.taper_flat(0.8, 3.0, 6.0).max_radius_mm == pytest.approx(0.4 + 6 * math.tan(math.radians(3)))
    with pytest.raises(tp.InputError, match=r"856 round-end taper \(012, 014, 016, 018, 021\)"):
        tp.Cutter("847KR-016")
    with pytest.raises(tp.InputError):
        tp.Cutter.flat(-1.0)
    cat = tp.bur_catalogue()
    assert any(s.get("figure") == "856" and "856-016" in s["codes"] for s in cat)
    assert any(s.get("code") == "SF-10" for s in cat)


def square(z=2.0, half=5.0):
    V = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    return V, F


def test_batch_drop_cutter_on_a_plane():
    """A horizontal square at z = 2: a flat or ball cutter dropped over it stops with its tip at z = 2
    (facet contact); beyond the square's edge plus the radius nothing is under the cutter."""
    V, F = square()
    mesh = tp.ContactMesh(V, F)
    assert mesh.num_faces == 2
    xy = np.array([[0.0, 0.0], [1.0, -2.0], [20.0, 0.0], [5.3, 0.0]])
    for c in (tp.Cutter.flat(1.0), tp.Cutter.ball(1.0)):
        r = tp.drop_cutter(c, mesh, xy)
        assert r["hit"].tolist() == [True, True, False, True]
        np.testing.assert_allclose(r["z"][[0, 1]], [2.0, 2.0], atol=1e-12)
        assert math.isnan(r["z"][2]) and r["type"][2] == -1 and r["face"][2] == -1
        assert r["type"][0] == 0  # facet
        np.testing.assert_allclose(r["cl"][0], [0.0, 0.0, 2.0], atol=1e-12)
    # The flat end reaches 0.3 mm over the edge at x = 5.3 and sits on the edge at z = 2.
    r = tp.drop_cutter(tp.Cutter.flat(1.0), mesh, xy)
    assert r["z"][3] == pytest.approx(2.0, abs=1e-12) and r["type"][3] in (1, 2)
    # Thread counts give the same answer (0: all hardware threads).
    r0 = tp.drop_cutter(tp.Cutter.flat(1.0), mesh, xy, threads=0)
    np.testing.assert_array_equal(r0["hit"], r["hit"])
    np.testing.assert_allclose(r0["cl"][r["hit"]], r["cl"][r["hit"]])
    with pytest.raises(ValueError):
        tp.drop_cutter(tp.Cutter.flat(1.0), mesh, np.zeros((3, 3)))
    with pytest.raises(ValueError):
        tp.drop_cutter(tp.Cutter.flat(1.0), mesh, xy, threads=-1)


def test_batch_push_cutter_against_a_wall():
    """A vertical wall x = 5 (|y| <= 5, 0 <= z <= 10): a flat cutter of radius 0.5 pushed from x = 0 to
    x = 10 at tip height 2 touches it when its side reaches x = 5, at lambda = 0.45; pushed parallel to
    the wall it never touches."""
    V = np.array([[5, -5, 0], [5, 5, 0], [5, 5, 10], [5, -5, 10]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    mesh = tp.ContactMesh(V, F)
    p1 = np.array([[0.0, 0.0], [0.0, -3.0]])
    p2 = np.array([[10.0, 0.0], [0.0, 3.0]])
    r = tp.push_cutter(tp.Cutter.flat(1.0, 4.0), mesh, p1, p2, 2.0)
    assert r["hit"].tolist() == [True, False]
    assert r["lambda"][0] == pytest.approx(0.45, abs=1e-12)
    np.testing.assert_allclose(r["cl"][0], [4.5, 0.0, 2.0], atol=1e-12)
    assert math.isnan(r["lambda"][1])
    # Per-row tip heights: above the wall (z0 = 11) the cutter passes.
    r2 = tp.push_cutter(tp.Cutter.flat(1.0, 4.0), mesh, p1[:1].repeat(2, 0), p2[:1].repeat(2, 0), np.array([2.0, 11.0]))
    assert r2["hit"].tolist() == [True, False]


def test_design_from_an_unprepared_crown(molar):
    """The phantom's unprepared molar: a prepared tooth with one boundary loop (the finishing line), the
    insertion axis unit, no outward direction without neighbours, and the achieved axial reduction."""
    d = tp.design(*molar["unprepared"], tooth=36)
    PV, PF = d["prepared"]
    assert isinstance(PV, np.ndarray) and PF.dtype == np.int32
    assert len(tp.boundary_loops(PV, PF)) == 1
    assert d["finishing_line"].shape[1] == 3
    assert abs(np.linalg.norm(d["insertion_axis"]) - 1) < 1e-9
    assert d["outward"] is None
    assert d["report"]["min_axial_reduction_mm"] > 0.5
    assert isinstance(d["warnings"], list)
    with pytest.raises(tp.InputError, match="at most two"):
        tp.design(*molar["unprepared"], neighbours=[molar["neighbours"]] * 3)


def test_outward_suggestion_returns_arrays(molar):
    V, F = molar["prepared"]
    s = tp.suggest_outward(V, F, *molar["scan"])
    assert isinstance(s["found"], bool)
    assert isinstance(s["outward"], np.ndarray) and s["outward"].shape == (3,)
    assert isinstance(s["neighbour_centroids"], np.ndarray) and s["neighbour_centroids"].shape[1] == 3
    assert 0.0 <= s["confidence"] <= 1.0 and s["reason"]
    if s["found"]:
        assert float(np.dot(s["outward"], molar["outward"])) > 0.9


def test_reachability_and_the_program_of_a_safe_plan_only(molar, molar_plan):
    r = tp.reachability(molar_plan)
    assert r["ok"] and r["nominal_set_up"] and r["first_problem"] is None
    assert r["q"].shape == (len(molar_plan), 6) and r["solution"].shape == (len(molar_plan),)
    assert np.all(np.isfinite(r["q"]))
    assert r["max_speed_ratio"] <= 1.0
    V, F = molar["prepared"]
    verdict = tp.check_plan(molar_plan, V, F, scan=molar["scan"], original=molar["unprepared"], neighbours=molar["neighbours"])
    if verdict.safe:
        text = tp.urscript(molar_plan, verdict)
        assert text.startswith("def toothprep_path():") and text.count("movep(") == len(molar_plan) - 1
        assert "NOMINAL" in text
    # A verdict that fails (no scan: nothing outside the tooth is known) gets no program.
    bare = tp.check_plan(molar_plan, V, F)
    assert not bare.safe
    with pytest.raises(tp.InputError, match="safety gate"):
        tp.urscript(molar_plan, bare)


def test_deviation_map_on_the_design(molar, molar_plan):
    V, F = molar["prepared"]
    sim = tp.simulate(molar_plan, *molar["unprepared"], resolution_mm=0.08, threads=1)
    m = tp.deviation_map(V, F, sim["V"], sim["F"], range_mm=0.3)
    assert m["vertex_mm"].shape == (V.shape[0],)
    assert m["colours"].shape == (V.shape[0], 3) and m["colours"].dtype == np.uint8
    assert len(m["legend"]) >= 3 and m["legend"][0][0] == pytest.approx(-0.3)
    # Where the map says material is left (> range) the colour is the red end, where over-reduced the blue end.
    hi = m["vertex_mm"] > 0.3
    if hi.any():
        assert np.all(m["colours"][hi] == [180, 4, 38])
    assert isinstance(sim["removal_rate_mm3_s"], np.ndarray) and sim["removal_rate_mm3_s"].shape == (len(molar_plan),)
    with pytest.raises(tp.InputError):
        tp.deviation_map(V, F, sim["V"], sim["F"], range_mm=0.0)
