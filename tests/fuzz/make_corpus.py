#!/usr/bin/env python3
"""Writes the hand-written seed inputs of tests/fuzz/corpus/<harness>/ (deterministic; run from
anywhere: `python3 tests/fuzz/make_corpus.py`). Seeds taken from data/ are cut to a few KB so
that the committed corpus stays small and libFuzzer's default input length stays short.
Cache-entry seeds are cut from a real cache: `python3 tests/fuzz/make_corpus.py --cache DIR`
takes every entry of DIR up to 24 KB (what a run of graphs/shape.yaml on data/bunny_small.obj
leaves), without its header and checksum (the cache harness adds those). The JPEG seeds were
written with oiiotool (`--pattern checker 16x8 3`, a progressive fill, and the first 400
bytes of the checker)."""
import os
import struct
import sys
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def put(harness, name, data):
    d = os.path.join(CORPUS, harness)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
          (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
QUAD_F = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def ply_header(fmt, nv, nf, vprops, fprops, extra=""):
    s = "ply\nformat %s 1.0\ncomment seed\nelement vertex %d\n" % (fmt, nv)
    s += "".join("property %s\n" % p for p in vprops)
    s += "element face %d\n" % nf
    s += "".join("property %s\n" % p for p in fprops)
    return s + extra + "end_header\n"


def ply_seeds():
    h = ply_header("ascii", 8, 12, ["float x", "float y", "float z", "uchar red", "uchar green", "uchar blue"],
                   ["list uchar int vertex_indices"])
    body = "".join("%g %g %g %d %d %d\n" % (v + (40 * i, 255 - 30 * i, 7 * i)) for i, v in enumerate(CUBE_V))
    body += "".join("3 %d %d %d\n" % f for f in CUBE_F)
    put("ply", "cube_ascii_colors.ply", h + body)
    put("ply", "cube_ascii_quads.ply",
        ply_header("ascii", 8, 6, ["float x", "float y", "float z"], ["list uchar int vertex_indices"]) +
        "".join("%g %g %g\n" % v for v in CUBE_V) + "".join("4 %d %d %d %d\n" % f for f in QUAD_F))
    put("ply", "cube_ascii_uv.ply",
        ply_header("ascii", 8, 12, ["float x", "float y", "float z", "float u", "float v"],
                   ["list uchar int vertex_indices"]) +
        "".join("%g %g %g %g %g\n" % (v + (v[0] * 0.5, v[1] * 0.5)) for v in CUBE_V) +
        "".join("3 %d %d %d\n" % f for f in CUBE_F))
    put("ply", "cube_ascii_texcoord.ply",
        ply_header("ascii", 8, 12, ["float x", "float y", "float z"],
                   ["list uchar int vertex_indices", "list uchar float texcoord"],
                   "element edge 1\nproperty int vertex1\nproperty int vertex2\n") +
        "".join("%g %g %g\n" % v for v in CUBE_V) +
        "".join("3 %d %d %d 6 0 0 1 0 1 1\n" % f for f in CUBE_F) + "0 1\n")
    for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
        h = ply_header(fmt, 8, 12, ["float x", "float y", "float z", "uchar red", "uchar green", "uchar blue"],
                       ["list uchar int vertex_indices"])
        b = b"".join(struct.pack(e + "fffBBB", *v, 10 * i, 20 * i, 30 * i) for i, v in enumerate(CUBE_V))
        b += b"".join(struct.pack(e + "Biii", 3, *f) for f in CUBE_F)
        put("ply", "cube_%s.ply" % fmt, h.encode() + b)
    h = ply_header("binary_little_endian", 8, 12, ["double x", "double y", "double z", "float nx", "float ny",
                                                   "float nz", "float s", "float t", "int custom"],
                   ["list uint8 uint vertex_indices", "int flags"])
    b = b"".join(struct.pack("<dddfffffi", *v, 0, 0, 1, 0.5, 0.5, i) for i, v in enumerate(CUBE_V))
    b += b"".join(struct.pack("<BIIIi", 3, *f, 0) for f in CUBE_F)
    put("ply", "cube_binary_double_normals.ply", h.encode() + b)
    # the broken-file classes the reader must refuse
    put("ply", "no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
    put("ply", "cut_header.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty flo")
    full = (ply_header("binary_little_endian", 8, 12, ["float x", "float y", "float z"],
                       ["list uchar int vertex_indices"]).encode() +
            b"".join(struct.pack("<fff", *v) for v in CUBE_V) + b"".join(struct.pack("<Biii", 3, *f) for f in CUBE_F))
    put("ply", "short_binary_body.ply", full[:len(full) - 30])
    put("ply", "huge_count.ply",
        ply_header("binary_little_endian", 4000000000, 12, ["float x", "float y", "float z"],
                   ["list uchar int vertex_indices"]).encode() + full[-200:])
    with open(os.path.join(ROOT, "data", "bun_zipper.ply"), "rb") as f:
        bun = f.read(3000)
    put("ply", "bun_zipper_head.ply", bun)


def obj_seeds():
    v = "".join("v %g %g %g\n" % p for p in CUBE_V)
    vt = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    vn = "vn 0 0 1\n"
    f = "".join("f %d/%d/1 %d/%d/1 %d/%d/1\n" % (a + 1, a % 4 + 1, b + 1, b % 4 + 1, c + 1, c % 4 + 1)
                for a, b, c in CUBE_F)
    mtl = "newmtl skin\nKa 1 1 1\nKd 0.8 0.7 0.6\nKs 0 0 0\nNs 10\nd 1\nillum 2\nmap_Kd tex.png\n"
    put("obj", "cube_mtl.obj", "mtllib m.mtl\no cube\n" + v + vt + vn + "usemtl skin\ns off\n" + f + "\n#@mtl\n" + mtl)
    put("obj", "cube_quads.obj", v + "".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in QUAD_F))
    put("obj", "cube_negative.obj", v + "".join("f %d %d %d\n" % tuple(i - 8 for i in t) for t in CUBE_F))
    put("obj", "cube_colors.obj", "".join("v %g %g %g 0.5 0.25 1\n" % p for p in CUBE_V) +
        "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in CUBE_F))
    put("obj", "garbage_mtl.obj", "mtllib m.mtl\n" + v + "usemtl x\n" + "f 1 2 3\nf 1 3 4\n" +
        "\n#@mtl\nnewmtl\nKd nan inf\nmap_Kd\nmap_Kd -o 1 1 a b c.png\n\x00\x01")
    with open(os.path.join(ROOT, "data", "bunny_small.obj"), "rb") as fh:
        put("obj", "bunny_small_head.obj", fh.read(3000))


def off_seeds():
    put("off", "cube.off", "OFF\n8 12 0\n" + "".join("%g %g %g\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d\n" % t for t in CUBE_F))
    put("off", "cube_quads.off", "OFF\n8 6 12\n" + "".join("%g %g %g\n" % p for p in CUBE_V) +
        "".join("4 %d %d %d %d\n" % q for q in QUAD_F))
    put("off", "cube_colors.off", "COFF\n8 12 0\n" + "".join("%g %g %g 255 128 0 255\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d 0.5 0.5 0.5\n" % t for t in CUBE_F))
    put("off", "cube_normals.off", "NOFF\n8 12 0\n" + "".join("%g %g %g 0 0 1\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d\n" % t for t in CUBE_F))
    put("off", "cube_st.off", "STOFF\n8 12 0\n" + "".join("%g %g %g 0.5 0.5\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d\n" % t for t in CUBE_F))
    b = b"OFF BINARY\n" + struct.pack("<III", 8, 12, 0) + b"".join(struct.pack("<fff", *p) for p in CUBE_V)
    b += b"".join(struct.pack("<IIII", 3, *t) for t in CUBE_F)
    put("off", "cube_binary.off", b)
    put("off", "huge_face_count.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")


def stl_seeds():
    def facet(t):
        return "facet normal 0 0 1\n outer loop\n" + "".join("  vertex %g %g %g\n" % CUBE_V[i] for i in t) + \
               " endloop\nendfacet\n"
    put("stl", "cube_ascii.stl", "solid cube\n" + "".join(facet(t) for t in CUBE_F) + "endsolid cube\n")
    for name, head in (("cube_binary.stl", b"binary cube"), ("cube_binary_solid_header.stl", b"solid but binary")):
        b = head.ljust(80, b" ") + struct.pack("<I", 12)
        for t in CUBE_F:
            b += struct.pack("<fff", 0, 0, 1) + b"".join(struct.pack("<fff", *CUBE_V[i]) for i in t) + b"\0\0"
        put("stl", name, b)
    put("stl", "huge_count.stl", b"x" * 80 + struct.pack("<I", 0xFFFFFFFF) + b"\0" * 100)


def graph_seeds():
    for g in sorted(os.listdir(os.path.join(ROOT, "graphs"))):
        with open(os.path.join(ROOT, "graphs", g), "rb") as fh:
            text = fh.read().replace(b"../data/", b"")
        put("graph", g, text)
    put("graph", "overrides.yaml",
        "inputs:\n  mesh: mesh.ply\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
        "  normals: {type: smooth-normals, in: {mesh: load.mesh}, params: {iterations: 10}}\n"
        "outputs:\n  n.ply: load.mesh\n#@overrides\nset normals.iterations=3\nset load.repair=true\n"
        "input mesh=mesh.ply\nset normals.iterations=1e999\nset nope.x=1\n")
    put("graph", "cycle.yaml", "nodes:\n  a: {type: smooth-normals, in: {mesh: b.mesh}}\n"
        "  b: {type: smooth-normals, in: {mesh: a.normals}}\n")
    put("graph", "nan.yaml", "inputs: {mesh: mesh.ply}\nnodes:\n  load: {type: load-mesh, in: {path: inputs.mesh}}\n"
        "  f: {type: detect-features, in: {mesh: load.mesh}, params: {angle_deg: .nan}}\n")
    put("graph", "anchors.yaml", "a: &a [1, 2, *a]\nnodes: {x: &n {type: load-mesh, in: *n}}\n")


def constraints_seeds():
    put("constraints", "vertices.json", '{"curves": [{"vertices": [0, 5, 10, 15]}, {"vertices": [3, 6], "closed": false}]}')
    put("constraints", "points.json", '{"curves": [{"points": [[0, 0, 0], [3, 3, 0.9]], "closed": true}]}')
    put("constraints", "components.json", '{"curves": [{"vertices": [0, 17]}]}')
    put("constraints", "bad.json", '{"curves": [{"vertices": [1.5, -1, 99999999999999999999]}], "x": [')


def pmr_seeds():
    def vec(fmt, items):
        b = struct.pack("<Q", len(items))
        for it in items:
            b += struct.pack("<" + fmt, *it)
        return b
    # level 0: the cube's 6 quads; level 1: the same points (a valid, if unrefined, hierarchy file)
    pts = [tuple(float(c) for c in p) for p in CUBE_V]
    quads = list(QUAD_F)
    for fmt in (1, 2, 3):
        b = b"PATINAMR" + struct.pack("<I", fmt) + struct.pack("<Q", 1) + vec("ddd", pts) + vec("iiii", quads)
        b += struct.pack("<Q", 1) + vec("ddd", [])          # details[0] is empty
        b += vec("ii", [(0, 1), (1, 2)])                    # creases
        b += vec("ddd", [(0.5, 0.5, 0.5)] * 8)              # finest colors
        b += struct.pack("<Q", 1) + vec("ddd", [(0.5, 0.5, 0.5)] * 8)
        if fmt >= 2:
            b += struct.pack("<Q", 1) + vec("dd", [(0.0, 1.0)] * 8)
        if fmt >= 3:
            b += vec("B", [(0,), (1,), (0,), (1,), (0,), (1,)])
        put("pmr", "cube_format%d.pmr" % fmt, b)
    put("pmr", "bad_magic.pmr", b"PATINAMX" + b"\0" * 40)


def png(w, h, color_type, depth, rows):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def image_seeds():
    put("image", "rgb_4x4.png", png(4, 4, 2, 8, [b"".join(bytes([x * 60, y * 60, 128]) for x in range(4))
                                                 for y in range(4)]))
    put("image", "grey_3x2.png", png(3, 2, 0, 8, [b"\x00\x80\xff", b"\x10\x20\x30"]))
    put("image", "rgba16_2x2.png", png(2, 2, 6, 16, [b"\xff\xff\0\0\0\0\xff\xff" * 2] * 2))
    put("image", "huge_ihdr.png", png(4, 4, 2, 8, [b"\0" * 12] * 4).replace(
        struct.pack(">II", 4, 4), struct.pack(">II", 100000, 100000), 1))
    with open(os.path.join(ROOT, "data", "spot_texture.png"), "rb") as fh:
        put("image", "spot_texture_head.png", fh.read(2048))


def cache_seeds(cache_dir, limit=24 * 1024):
    for root, _, files in sorted(os.walk(cache_dir)):
        for f in sorted(files):
            if not f.endswith(".entry"):
                continue
            with open(os.path.join(root, f), "rb") as fh:
                b = fh.read()
            pos = 8 + 4 + 16
            node_type = b""
            for _ in range(2):  # node type, node id
                n = struct.unpack_from("<Q", b, pos)[0]
                node_type = node_type or b[pos + 8:pos + 8 + n]
                pos += 8 + n
            payload = b[pos:-8]
            if len(payload) <= limit:
                put("cache", "%s_%s" % (node_type.decode(), f[:8]), payload)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--cache":
        cache_seeds(sys.argv[2])
        sys.exit(0)
    ply_seeds()
    obj_seeds()
    off_seeds()
    stl_seeds()
    graph_seeds()
    constraints_seeds()
    pmr_seeds()
    image_seeds()
