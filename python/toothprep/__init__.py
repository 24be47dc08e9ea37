"""toothprep: coverage planning for robotic full-crown tooth preparation.

A bur on a robot arm mills a real tooth down to a designed *prepared tooth*: this package reads and
writes meshes, analyses a design (tool axis, finishing line, tooth frame), designs a preparation from
an unprepared crown, plans the 6-DOF toolpath, gives its safety verdict, checks UR3e reachability,
writes the URScript program of a safe plan, simulates the material removal and measures the deviation.

Units: millimetres, seconds, radians (degrees only where a name says so). Meshes are (V, F) pairs of
numpy arrays: V (n, 3) float64 and F (m, 3) int32; every array result is a numpy array. Paths are str
or os.PathLike. Teeth are kinds ("molar", "premolar", "canine", "incisor") or FDI numbers (e.g. 36).
Burs are catalogue codes ("856-016", "SF-10") or descriptions ("flat:d=1.0,l=4.0").

Errors: InputError (a ValueError) for bad input, IoError (an OSError) for files, PlanInfeasible and
DesignInfeasible (both Infeasible, a RuntimeError) when valid input has no plan or no design.
"""

from ._toothprep import (
    __version__,
    ContactMesh,
    Cutter,
    DesignInfeasible,
    Infeasible,
    InputError,
    IoError,
    Plan,
    PlanInfeasible,
    PlanSafety,
    RestMaterial,
    SafetyCheck,
    SafetyLocation,
    analyse,
    boundary_loops,
    bur_catalogue,
    check_plan,
    design,
    deviation_map,
    drop_cutter,
    evaluate,
    phantom,
    plan,
    push_cutter,
    rest_material,
    reachability,
    read_mesh,
    read_toolpath,
    simulate,
    suggest_outward,
    urscript,
    validate,
    write_mesh,
)

__all__ = [
    "__version__",
    "ContactMesh",
    "Cutter",
    "DesignInfeasible",
    "Infeasible",
    "InputError",
    "IoError",
    "Plan",
    "PlanInfeasible",
    "PlanSafety",
    "RestMaterial",
    "SafetyCheck",
    "SafetyLocation",
    "analyse",
    "boundary_loops",
    "bur_catalogue",
    "check_plan",
    "design",
    "deviation_map",
    "drop_cutter",
    "evaluate",
    "phantom",
    "plan",
    "push_cutter",
    "rest_material",
    "reachability",
    "read_mesh",
    "read_toolpath",
    "simulate",
    "suggest_outward",
    "urscript",
    "validate",
    "write_mesh",
]
