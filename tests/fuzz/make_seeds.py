#!/usr/bin/python3
"""Writes the fuzzers' seed corpora tests/fuzz/corpus/<harness>/ from the repository's data.

Mesh seeds are a small patch of the real FDI 36 crown (tests/data/real/sjtu-case0-lower-molar36, MIT)
written in every encoding the readers take; the malformed files of tests/data/bad/ are passed to the
mesh fuzzers beside these (see tests/fuzz/run_fuzzer.sh), not copied. The handpiece seeds are
data/handpiece/default.json and variants of it; the registration and toolpath seeds are small files in
the documented formats (docs/pose.md, docs/toolpath-format.md). Seeds are kept small (a few KB) so
that the fuzzers mutate quickly.

Standard library only, deterministic. The files are committed (the regress-* files beside them are
inputs that once broke a reader, kept by hand); rerun after changing this script:
    /usr/bin/python3 tests/fuzz/make_seeds.py
"""
import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(HERE, "corpus")
CROWN = os.path.join(ROOT, "tests", "data", "real", "sjtu-case0-lower-molar36", "Ref_Mesh_Tag=0_FDI=36.obj")
HANDPIECE = os.path.join(ROOT, "data", "handpiece", "default.json")

FILES = {}  # (harness, name) -> bytes


def add(harness, name, data):
    if isinstance(data, str):
        data = data.encode("ascii")
    FILES[(harness, name)] = data


# ---- a patch of a real crown ----------------------------------------------------------------------

def crown_patch(max_faces=24):
    """The first faces of the crown whose vertices are among its first 40, reindexed from 0."""
    verts, faces = [], []
    with open(CROWN) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                faces.append(tuple(int(x.split("/")[0]) - 1 for x in t[1:4]))
    keep = [fc for fc in faces if max(fc) < 40][:max_faces]
    used = sorted({i for fc in keep for i in fc})
    remap = {old: new for new, old in enumerate(used)}
    return [verts[i] for i in used], [tuple(remap[i] for i in fc) for fc in keep]


V, F = crown_patch()


def fmt(x):
    return repr(float(x))


# ---- STL --------------------------------------------------------------------------------------------

def stl_binary(verts, faces, header=b"binary STL seed: FDI 36 patch (mm)"):
    out = header.ljust(80, b" ")[:80] + struct.pack("<I", len(faces))
    for fc in faces:
        out += struct.pack("<3f", 0, 0, 0)
        for i in fc:
            out += struct.pack("<3f", *verts[i])
        out += struct.pack("<H", 0)
    return out


def stl_ascii(verts, faces, name="patch", upper=False, crlf=False):
    kw = (lambda s: s.upper()) if upper else (lambda s: s)
    nl = "\r\n" if crlf else "\n"
    out = kw("solid") + " " + name + nl
    for fc in faces:
        out += "  " + kw("facet normal") + " 0 0 0" + nl + "    " + kw("outer loop") + nl
        for i in fc:
            out += "      " + kw("vertex") + " " + " ".join(fmt(x) for x in verts[i]) + nl
        out += "    " + kw("endloop") + nl + "  " + kw("endfacet") + nl
    return out + kw("endsolid") + " " + name + nl


add("stl", "patch_binary.stl", stl_binary(V, F))
add("stl", "patch_binary_solid_header.stl", stl_binary(V, F[:6], header=b"solid exported with a solid header"))
add("stl", "patch_ascii.stl", stl_ascii(V, F[:8]))
add("stl", "patch_ascii_upper_crlf_two_solids.stl",
    stl_ascii(V, F[:3], "a", upper=True, crlf=True) + stl_ascii(V, F[3:5], "b"))
add("stl", "empty_solid.stl", "solid empty\nendsolid empty\n")
add("stl", "empty_binary.stl", stl_binary(V, []))

# ---- PLY --------------------------------------------------------------------------------------------

def ply_header(fmt_name, nv, nf, vtype="float", colours=False, extra=""):
    h = "ply\nformat %s 1.0\ncomment seed: FDI 36 patch (mm)\n%selement vertex %d\n" % (fmt_name, extra, nv)
    h += "".join("property %s %s\n" % (vtype, c) for c in "xyz")
    if colours:
        h += "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    return h + "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % nf


def colour(i):
    return (37 * i % 256, 91 * i % 256, 17 * i % 256)


def ply_ascii(verts, faces, colours=False):
    out = ply_header("ascii", len(verts), len(faces), colours=colours)
    for i, v in enumerate(verts):
        out += " ".join(fmt(struct.unpack("<f", struct.pack("<f", x))[0]) for x in v)
        out += (" %d %d %d" % colour(i)) if colours else ""
        out += "\n"
    return out + "".join("3 %d %d %d\n" % fc for fc in faces)


def ply_binary(verts, faces, endian, vtype, colours=False, quad=False):
    name = "binary_little_endian" if endian == "<" else "binary_big_endian"
    code = {"float": "f", "double": "d"}[vtype]
    polys = [faces[0] + (faces[1][2],)] + list(faces[2:]) if quad else list(faces)
    extra = "element camera 1\nproperty float view\nproperty list uchar uchar junk\n" if quad else ""
    out = ply_header(name, len(verts), len(polys), vtype, colours, extra).encode()
    if quad:
        out += struct.pack(endian + "f", 1.5) + bytes([2, 7, 9])
    for i, v in enumerate(verts):
        out += struct.pack(endian + "3" + code, *v)
        if colours:
            out += bytes(colour(i))
    for p in polys:
        out += struct.pack(endian + "B", len(p)) + struct.pack(endian + "%di" % len(p), *p)
    return out


add("ply", "patch_ascii.ply", ply_ascii(V, F[:10]))
add("ply", "patch_ascii_colours.ply", ply_ascii(V[:12], [fc for fc in F if max(fc) < 12], colours=True))
add("ply", "patch_binary_le_float.ply", ply_binary(V, F, "<", "float"))
add("ply", "patch_binary_be_double_colours.ply", ply_binary(V, F[:10], ">", "double", colours=True))
add("ply", "patch_binary_le_quad_extra_element.ply", ply_binary(V, F[:8], "<", "float", quad=True))
add("ply", "point_cloud.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n0 0 0\n1 1 1\n")

# ---- OBJ --------------------------------------------------------------------------------------------

def obj_text(verts, faces):
    return "".join("v %s\n" % " ".join(fmt(x) for x in v) for v in verts) + "".join(
        "f %d %d %d\n" % tuple(i + 1 for i in fc) for fc in faces)


add("obj", "patch.obj", "# FDI 36 patch (mm)\n" + obj_text(V, F))
add("obj", "patch_all_face_forms.obj",
    "mtllib a.mtl\no patch\ng part\n" + "".join("v %s\n" % " ".join(fmt(x) for x in v) for v in V[:8]) +
    "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nusemtl m\ns off\n"
    "f 1/1 2/2 3/3 4/1\nf -8//1 -1//1 -4//1\nf 2/2/1 5/1/1 3/3/1\nf 6 7 8\nl 1 2 3\n")
add("obj", "forward_references.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")

# ---- handpiece JSON ---------------------------------------------------------------------------------

with open(HANDPIECE) as f:
    default = json.load(f)
add("handpiece", "default.json", open(HANDPIECE).read())
variant = json.loads(json.dumps(default))
variant["bur"]["tip"] = "taper_round:d=0.8,l=6,angle=3"
variant["neck"] = {"shape": "box", "width_mm": 8, "height_mm": 6, "from_mm": [0, 0, 15.5], "to_mm": [0, 25, 19.9]}
variant.pop("X_HF")
c, s = math.cos(math.radians(100)), math.sin(math.radians(100))
# X_FH = X_HF^-1 for X_HF = (Rx(100°), t = (0, 113, 35.4)).
t = (0.0, -(c * 113 + s * 35.4), -(-s * 113 + c * 35.4))
variant["X_FH"] = {"matrix": [1, 0, 0, t[0], 0, c, s, t[1], 0, -s, c, t[2], 0, 0, 0, 1]}
add("handpiece", "box_neck_taper_tip_X_FH_matrix.json", json.dumps(variant, indent=1))
minimal = {"bur": {"tip": "ball:d=1.2", "shank_diameter_mm": 1.6, "shank_exposed_length_mm": 0},
           "head": {"diameter_mm": 9, "height_mm": 12},
           "neck": {"radius_mm": 3, "from_mm": [0, 0, 14], "to_mm": [0, 20, 18]},
           "body": {"radius_mm": 6, "from_mm": [0, 20, 18], "to_mm": [0, 90, 30]},
           "X_FH": {"translation_mm": [0, 0, 120], "rpy_deg": [0, 0, 90]}}
add("handpiece", "minimal_ball_tip_X_FH_rpy.json", json.dumps(minimal))

# ---- registration -----------------------------------------------------------------------------------

c, s = math.cos(0.3), math.sin(0.3)
R = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
T = [250.5, -120.25, 80.0]
rows = [R[i] + [T[i]] for i in range(3)] + [[0, 0, 0, 1]]
add("registration", "numpy_savetxt_mm.txt",
    "# X_BS from the tracker\n# units: mm\n" + "".join(" ".join("%.18e" % x for x in r) + "\n" for r in rows))
add("registration", "python_list_metres.txt",
    "# units: m\n[" + ",\n ".join("[" + ", ".join(repr(x / 1000 if j == 3 and i < 3 else x) for j, x in enumerate(r)) + "]"
                                  for i, r in enumerate(rows)) + "]\n")
add("registration", "matlab_semicolons.txt", "; ".join(",".join(repr(x) for x in r) for r in rows) + "\n")

# ---- toolpath JSON and CSV --------------------------------------------------------------------------

def toolpath(points, cutter, X, protection):
    segs = ["entry", "prefinishing", "axial", "transition", "occlusal", "exit", "link"]
    return {"format": "toothprep.toolpath", "version": 1,
            "units": {"length": "mm", "time": "s", "feed": "mm/s", "angle": "rad"}, "frame": "tooth",
            "tooth": "molar", "cutter": cutter, "X_ST": X, "axis_T": [0.0, 0.0, 1.0], "safe_point_T": [0.0, 0.0, 12.0],
            "stages": [{"segment": g, "points": 0, "length_mm": 0.0, "time_s": 0.0, "feed_mm_s": 0.0} for g in segs],
            "total_length_mm": 0.0, "total_time_s": points[-1][8] if points else 0.0,
            "protection_points": protection,
            "point_columns": ["x", "y", "z", "yaw_x", "yaw_y", "yaw_z", "segment", "feed_mm_s", "time_s", "layer", "contact"],
            "points": points}


pts = [[0.0, 0.0, 12.0, 0.0, 1.0, 0.0, "entry", 2.0, 0.0, -1, False],
       [4.5, 0.0, 1.0, 0.0, 1.0, 0.0, "axial", 1.5, 7.5, 0, True],
       [0.0, 4.5, 1.1, -1.0, 0.0, 0.0, "axial", 1.5, 12.2, 0, True],
       [0.0, 0.0, 12.0, 0.0, 1.0, 0.0, "exit", 2.0, 18.0, -1, False]]
flat = {"kind": "flat", "radius_mm": 0.5, "flute_length_mm": 4.0, "corner_radius_mm": 0.0, "half_angle_rad": 0.0}
I4 = [[1.0, 0.0, 0.0, 10.0], [0.0, 1.0, 0.0, -5.0], [0.0, 0.0, 1.0, 2.5], [0.0, 0.0, 0.0, 1.0]]
add("toolpath_json", "four_points.json", json.dumps(toolpath(pts, flat, I4, [{"index": 1, "penetration_mm": 0.0123}]), indent=2))
taper = {"kind": "taper_round", "radius_mm": 0.4, "flute_length_mm": 6.0, "corner_radius_mm": 0.4, "half_angle_rad": 0.0523}
Xr = [[c, -s, 0.0, 1.0], [s, c, 0.0, 2.0], [0.0, 0.0, 1.0, 3.0], [0.0, 0.0, 0.0, 1.0]]
add("toolpath_json", "rotated_taper_no_protection.json", json.dumps(toolpath(pts[:2], taper, Xr, [])))
# Only what the reader reads, compact: small inputs mutate fastest.
required = ("format", "version", "tooth", "cutter", "X_ST", "safe_point_T", "points", "protection_points")
small = {k: v for k, v in toolpath(pts[1:3], flat, I4, [{"index": 1, "penetration_mm": 0.5}]).items() if k in required}
add("toolpath_json", "minimal.json", json.dumps(small, separators=(",", ":")))

header = "index,segment,x,y,z,axis_x,axis_y,axis_z,yaw_x,yaw_y,yaw_z,feed_mm_s,time_s\n"
csv_rows = "".join("%d,%s,%r,%r,%r,0,0,1,%r,%r,%r,%r,%r\n" % (i, p[6], p[0] + 10, p[1] - 5, p[2] + 2.5, p[3], p[4], p[5], p[7], p[8])
                   for i, p in enumerate(pts))
add("toolpath_csv", "four_points.csv", header + csv_rows)
add("toolpath_csv", "crlf_blank_line.csv", (header + csv_rows.splitlines(True)[0] + "\n").replace("\n", "\r\n"))


def main():
    for (harness, name), data in sorted(FILES.items()):
        d = os.path.join(OUT, harness)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
    print("wrote %d seed files to %s" % (len(FILES), os.path.relpath(OUT, ROOT)), file=sys.stderr)


if __name__ == "__main__":
    main()
