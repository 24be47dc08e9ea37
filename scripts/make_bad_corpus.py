#!/usr/bin/python3
"""Writes the bad-file corpus tests/data/bad/: malformed STL, PLY and OBJ files, one defect each.

Standard library only, deterministic (seeded junk). The files are committed; rerun this script
after changing it:  /usr/bin/python3 scripts/make_bad_corpus.py
tests/io/bad_corpus_test.cpp asserts each file's IoError message (file, place and problem).
"""
import os
import random
import struct
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "bad")

# A unit tetrahedron, outward-facing triangles.
TV = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TF = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]

FILES = {}  # name -> (bytes, what is wrong)


def add(name, data, what):
    if isinstance(data, str):
        data = data.encode("ascii")
    FILES[name] = (data, what)


# ---- STL ------------------------------------------------------------------------------------

def stl_tri(a, b, c, fmt="<3f"):
    out = struct.pack("<3f", 0.0, 0.0, 0.0)
    for p in (a, b, c):
        out += struct.pack(fmt, *p)
    return out + struct.pack("<H", 0)


def binary_stl(tris, count=None, header=b"binary STL for the toothprep bad-file corpus"):
    header = header.ljust(80, b" ")[:80]
    n = len(tris) if count is None else count
    return header + struct.pack("<I", n) + b"".join(stl_tri(*t) for t in tris)


def tet_tris():
    return [tuple(TV[i] for i in f) for f in TF]


def ascii_facet(a, b, c, n=(0, 0, 0)):
    return ("facet normal %s %s %s\n  outer loop\n" % n +
            "".join("    vertex %s %s %s\n" % p for p in (a, b, c)) + "  endloop\nendfacet\n")


tris = tet_tris()
add("stl_empty.stl", b"", "empty file")
add("stl_truncated.stl", binary_stl((tris * 3)[:12], count=1000), "binary STL declaring 1000 triangles, holding 12")
add("stl_claims_2pow31.stl",
    binary_stl([tris[i % 4] for i in range(18)], count=2 ** 31) + b"\0" * 40,
    "1 kB binary STL claiming 2^31 triangles")
assert len(FILES["stl_claims_2pow31.stl"][0]) == 1024
add("stl_count_mismatch.stl", binary_stl(tris[:3], count=2), "binary STL declaring 2 triangles, holding 3")
add("stl_solid_header_truncated.stl",
    binary_stl(tris[:1], count=4, header=b"solid exported by a CAD system"),
    "binary STL whose header begins with 'solid', truncated")
nan_tris = [list(t) for t in tris]
nan_tris[1][2] = (0.0, float("nan"), 1.0)
add("stl_nan.stl", binary_stl([tuple(t) for t in nan_tris]), "binary STL with a NaN coordinate")
inf_tris = [list(t) for t in tris]
inf_tris[3][0] = (float("inf"), 0.0, 0.0)
add("stl_inf.stl", binary_stl([tuple(t) for t in inf_tris]), "binary STL with an infinite coordinate")


def ascii_stl(body, end="endsolid tet\n"):
    return "solid tet\n" + body + end


good_ascii = "".join(ascii_facet(*t) for t in tris)
add("stl_ascii_nan.stl", ascii_stl(ascii_facet((0, 0, 0), ("nan", 0, 0), (0, 1, 0))), "ASCII STL with a NaN coordinate")
add("stl_ascii_inf.stl", ascii_stl(ascii_facet((0, 0, 0), (1, 0, 0), (0, "-inf", 0))), "ASCII STL with -inf")
add("stl_ascii_missing_endloop.stl", ascii_stl(ascii_facet(*tris[0]).replace("  endloop\n", "")),
    "ASCII STL facet without endloop")
add("stl_ascii_missing_endfacet.stl",
    ascii_stl(ascii_facet(*tris[0]).replace("endfacet\n", "") + ascii_facet(*tris[1])),
    "ASCII STL facet without endfacet")
add("stl_ascii_bad_number.stl", ascii_stl(ascii_facet(("1.0.0", 0, 0), (1, 0, 0), (0, 1, 0))),
    "ASCII STL with a malformed number")
add("stl_ascii_four_vertices.stl",
    ascii_stl(ascii_facet(*tris[0]).replace("  endloop", "    vertex 1 1 1\n  endloop")),
    "ASCII STL facet with 4 vertices")
add("stl_ascii_truncated.stl",
    "solid tet\n" + "".join(ascii_facet(*t) for t in tris[:3]) + "facet normal 0 0 0\n  outer loop\n    vertex 0 0 0\n    vertex 1 0",
    "ASCII STL cut inside a vertex line")
add("stl_ascii_no_endsolid.stl", ascii_stl(good_ascii, end=""), "ASCII STL without endsolid")
add("stl_ascii_garbage_keyword.stl", "solid tet\n" + ascii_facet(*tris[0]) + "hello world\nendsolid tet\n",
    "ASCII STL with an unknown keyword")
rng = random.Random(20261213)
junk = bytes(rng.randrange(256) for _ in range(1000))
add("stl_binary_junk.stl", junk, "1000 bytes of random junk")
add("stl_short_junk.stl", bytes(rng.randrange(256) for _ in range(40)), "40 bytes of junk")

# ---- PLY ------------------------------------------------------------------------------------


def ply_header(fmt, nv, nf, vprops="property float x\nproperty float y\nproperty float z\n",
               fprops="property list uchar int vertex_indices\n", extra=""):
    return ("ply\nformat %s 1.0\ncomment toothprep bad-file corpus\nelement vertex %d\n%selement face %d\n%s%send_header\n"
            % (fmt, nv, vprops, nf, fprops, extra))


def ply_ascii_body(verts=TV, faces=TF):
    return "".join(" ".join(str(x) for x in v) + "\n" for v in verts) + "".join(
        "%d %s\n" % (len(f), " ".join(str(i) for i in f)) for f in faces)


def ply_binary_body(verts=TV, faces=TF, endian="<"):
    out = b"".join(struct.pack(endian + "3f", *v) for v in verts)
    for f in faces:
        out += struct.pack(endian + "B%di" % len(f), len(f), *f)
    return out


add("ply_empty.ply", b"", "empty file")
add("ply_not_ply.ply", "plx\nformat ascii 1.0\nend_header\n", "wrong magic line")
add("ply_no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n",
    "header without end_header")
add("ply_unknown_format.ply", ply_header("binary_middle_endian", 4, 4).encode() + ply_binary_body(),
    "unknown format/endianness tag")
add("ply_wrong_endianness.ply", ply_header("binary_little_endian", 4, 4).encode() + ply_binary_body(endian=">"),
    "big-endian body under a binary_little_endian tag")
add("ply_bad_version.ply", ply_header("ascii", 4, 4).replace("1.0", "2.0", 1) + ply_ascii_body(), "format version 2.0")
add("ply_missing_property.ply",
    ply_header("ascii", 4, 4, vprops="property float x\nproperty float y\n") + "".join("%s %s\n" % v[:2] for v in TV) +
    "".join("3 %d %d %d\n" % f for f in TF), "vertex element without z")
add("ply_missing_face_list.ply", ply_header("ascii", 4, 4, fprops="property uchar flags\n") + "".join(
    "%s %s %s\n" % v for v in TV) + "0\n0\n0\n0\n", "face element without vertex_indices")
add("ply_unknown_type.ply", ply_header("ascii", 4, 4, vprops="property float128 x\nproperty float y\nproperty float z\n")
    + ply_ascii_body(), "unknown property type")
add("ply_float_indices.ply", ply_header("ascii", 4, 4, fprops="property list uchar float vertex_indices\n")
    + ply_ascii_body(), "face indices of type float")
body = ply_binary_body()
add("ply_truncated_binary.ply", ply_header("binary_little_endian", 4, 4).encode() + body[: 48 + 13 + 5],
    "binary body cut inside face 1")
add("ply_huge_count.ply", ply_header("binary_little_endian", 1000000000, 4).encode() + body,
    "binary PLY declaring 1e9 vertices in a small file")
add("ply_ascii_truncated.ply", ply_header("ascii", 4, 4) + ply_ascii_body(faces=TF[:2]), "ASCII body missing 2 faces")
add("ply_nan.ply", ply_header("ascii", 4, 4) + ply_ascii_body(verts=[TV[0], TV[1], (0.0, "nan", 0.0), TV[3]]),
    "ASCII PLY with a NaN coordinate")
add("ply_inf_binary.ply", ply_header("binary_big_endian", 4, 4).encode() +
    ply_binary_body(verts=[TV[0], (1.0, 0.0, float("-inf")), TV[2], TV[3]], endian=">"), "big-endian PLY with -inf")
add("ply_index_out_of_range.ply", ply_header("ascii", 4, 4) + ply_ascii_body(faces=[TF[0], (0, 1, 7), TF[2], TF[3]]),
    "face index past the vertex count")
add("ply_negative_index.ply", ply_header("ascii", 4, 4) + ply_ascii_body(faces=[(0, -1, 1), TF[1], TF[2], TF[3]]),
    "negative face index")
add("ply_face_two_vertices.ply", ply_header("ascii", 4, 4) + ply_ascii_body(faces=[(0, 1), TF[1], TF[2], TF[3]]),
    "face with 2 vertices")
add("ply_bad_number.ply", ply_header("ascii", 4, 4) + ply_ascii_body(verts=[TV[0], (0.0, "abc", 1.0), TV[2], TV[3]]),
    "garbage number")
add("ply_extra_values.ply", ply_header("ascii", 4, 4) + ply_ascii_body(verts=[TV[0], TV[1], TV[2], (0.0, 0.0, 1.0, 5.0)]),
    "vertex line with 4 values for 3 properties")
add("ply_binary_junk.ply", bytes(rng.randrange(256) for _ in range(512)), "512 bytes of random junk")

# ---- OBJ ------------------------------------------------------------------------------------


def obj(verts=TV, faces=TF, face_lines=None):
    out = "# toothprep bad-file corpus\n" + "".join("v %s %s %s\n" % tuple(v) for v in verts)
    if face_lines is None:
        face_lines = ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return out + "".join(l + "\n" for l in face_lines)


add("obj_empty.obj", b"", "empty file")
add("obj_face_two_vertices.obj", obj(face_lines=["f 1 3 2", "f 1 2"]), "face with 2 vertices")
add("obj_garbage_number.obj", obj(verts=[TV[0], (1.0, "abc", 0.0), TV[2], TV[3]]), "garbage number")
add("obj_nan.obj", obj(verts=[TV[0], TV[1], ("nan", 1.0, 0.0), TV[3]]), "NaN coordinate")
add("obj_inf.obj", obj(verts=[TV[0], TV[1], TV[2], (0.0, 0.0, "inf")]), "infinite coordinate")
add("obj_index_out_of_range.obj", obj(face_lines=["f 1 3 2", "f 1 2 9"]), "index past the vertex count")
add("obj_negative_before_first.obj", obj(face_lines=["f -1 -2 -9"]), "relative index before the first vertex")
add("obj_index_zero.obj", obj(face_lines=["f 0 1 2"]), "index 0")
add("obj_vertex_two_coords.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", "vertex with 2 coordinates")
add("obj_bad_face_token.obj", obj(face_lines=["f 1/1/1/1 2 3"]), "face vertex with 4 slash-separated fields")
add("obj_binary_junk.obj", b"\x01\x02binary\x00junk" + bytes(rng.randrange(256) for _ in range(300)), "binary junk")

add("unknown_extension.xyz", "0 0 0\n1 0 0\n0 1 0\n", "a mesh file with an extension no reader knows")


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, (data, _) in sorted(FILES.items()):
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    with open(os.path.join(OUT, "README.md"), "w") as f:
        f.write("# Bad-file corpus\n\nGenerated by `scripts/make_bad_corpus.py` (do not edit by hand); each file has one "
                "defect and `tests/io/bad_corpus_test.cpp` asserts its IoError message.\n\n| file | defect |\n|---|---|\n")
        for name, (_, what) in sorted(FILES.items()):
            f.write("| `%s` | %s |\n" % (name, what))
    print("wrote %d files to %s" % (len(FILES), os.path.normpath(OUT)), file=sys.stderr)


if __name__ == "__main__":
    main()
