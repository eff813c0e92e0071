#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses (tests/fuzz/corpus/<target>/, docs/fuzzing.md).

Small valid files, one per variant of each format the readers take, deterministic (run again,
same bytes). The TSPLIB seeds are copied from tests/data/tsplib and benchmarks/instances; the
scenario seeds from datasets/. Usage: tests/fuzz/make_corpus.py  (from anywhere)
"""
import math
import os
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = os.path.join(HERE, "corpus")

# A few points of a small scene: a floor patch, a wall, a box.
POINTS = [(0.05 * i, 0.1 * (i % 3), 0.0) for i in range(6)] + \
         [(1.0, 0.1 * i, 0.2 * i) for i in range(4)] + [(0.5, 0.5, 0.5), (0.55, 0.5, 0.5)]


def write(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---- PCD --------------------------------------------------------------------------------------

def pcd_header(fields, sizes, types, counts, width, height, data):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\n"
            f"TYPE {' '.join(types)}\nCOUNT {' '.join(map(str, counts))}\n"
            f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\n"
            f"POINTS {width * height}\nDATA {data}\n").encode()


def lzf_literal(raw):
    """LZF as literal runs only (control byte n - 1 < 32, then n bytes): valid for any reader."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_seeds():
    n = len(POINTS)
    rows = "".join(f"{x:g} {y:g} {z:g}\n" for x, y, z in POINTS)
    write("pcd", "ascii_xyz.pcd", pcd_header("x y z".split(), [4] * 3, "FFF", [1] * 3, n, 1, "ascii")
          + rows.encode())
    rows = "".join(f"{x:g} {y:g} {z:g} {i * 10}\n" for i, (x, y, z) in enumerate(POINTS))
    write("pcd", "ascii_f8_u1.pcd",
          pcd_header("x y z intensity".split(), [8, 8, 8, 1], "FFFU", [1] * 4, n, 1, "ascii")
          + rows.encode())
    body = b"".join(struct.pack("<fffI", x, y, z, 0x00ff8040) for x, y, z in POINTS)
    write("pcd", "binary_rgb.pcd",
          pcd_header("x y z rgb".split(), [4] * 4, "FFFU", [1] * 4, n, 1, "binary") + body)
    # Organized 2 x 3 with a NaN point and int16 coordinates in a second file.
    pts = POINTS[:5] + [(math.nan, math.nan, math.nan)]
    body = b"".join(struct.pack("<fff", *p) for p in pts)
    write("pcd", "binary_organized.pcd",
          pcd_header("x y z".split(), [4] * 3, "FFF", [1] * 3, 3, 2, "binary") + body)
    body = b"".join(struct.pack("<hhh", int(x * 100), int(y * 100), int(z * 100))
                    for x, y, z in POINTS)
    write("pcd", "binary_i2.pcd",
          pcd_header("x y z".split(), [2] * 3, "III", [1] * 3, n, 1, "binary") + body)
    # binary_compressed: the fields one after the other (x of all points, then y, ...).
    soa = b"".join(struct.pack(f"<{n}f", *[p[a] for p in POINTS]) for a in range(3))
    soa += struct.pack(f"<{n}f", *[float(i) for i in range(n)])
    comp = lzf_literal(soa)
    write("pcd", "binary_compressed.pcd",
          pcd_header("x y z intensity".split(), [4] * 4, "FFFF", [1] * 4, n, 1,
                     "binary_compressed") + struct.pack("<II", len(comp), len(soa)) + comp)
    # A field with COUNT 2 before the coordinates.
    rows = "".join(f"7 8 {x:g} {y:g} {z:g}\n" for x, y, z in POINTS[:4])
    write("pcd", "ascii_count2.pcd",
          pcd_header("pair x y z".split(), [4] * 4, "FFFF", [2, 1, 1, 1], 4, 1, "ascii")
          + rows.encode())


# ---- PLY --------------------------------------------------------------------------------------

def ply_seeds():
    n = len(POINTS)
    head = ("ply\nformat ascii 1.0\ncomment scantour fuzz seed\nelement vertex %d\n"
            "property float x\nproperty float y\nproperty float z\n"
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n" % n)
    body = "".join(f"{x:g} {y:g} {z:g}\n" for x, y, z in POINTS) + "3 0 1 2\n4 3 4 5 6\n"
    write("ply", "ascii_faces.ply", head + body)
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n" % n)
    body = b"".join(struct.pack("<fffBBB", x, y, z, 200, 100, 50) for x, y, z in POINTS)
    write("ply", "binary_le_rgb.ply", head.encode() + body)
    head = ("ply\nformat binary_big_endian 1.0\nelement vertex %d\n"
            "property double x\nproperty double y\nproperty double z\n"
            "element face 1\nproperty list uchar uint vertex_indices\nend_header\n" % n)
    body = b"".join(struct.pack(">ddd", x + 500000.0, y + 5400000.0, z) for x, y, z in POINTS)
    body += struct.pack(">BIII", 3, 0, 1, 2)
    write("ply", "binary_be_double_utm.ply", head.encode() + body)
    head = ("ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty int16 x\r\n"
            "property int16 y\r\nproperty int16 z\r\nproperty float32 intensity\r\nend_header\r\n")
    write("ply", "ascii_crlf_int.ply", head + "1 2 3 0.5\r\n4 5 6 0.25\r\n7 8 9 1\r\n")


# ---- LAS --------------------------------------------------------------------------------------

def las_file(minor, fmt, points, scale=0.001, offset=(0.0, 0.0, 0.0), vlr=b""):
    rec_len = {0: 20, 1: 28, 2: 26, 3: 34, 6: 30, 7: 36}[fmt]
    header_size = {2: 227, 3: 235, 4: 375}[minor]
    nvlr = 1 if vlr else 0
    offset_to_points = header_size + len(vlr)
    n = len(points)
    xs, ys, zs = zip(*points)
    h = bytearray()
    h += b"LASF" + struct.pack("<HH", 0, 0) + bytes(16)
    h += struct.pack("<BB", 1, minor)
    h += b"scantour fuzz".ljust(32, b"\0") + b"make_corpus.py".ljust(32, b"\0")
    h += struct.pack("<HHHIIBH", 1, 2026, header_size, offset_to_points, nvlr, fmt, rec_len)
    legacy = n if fmt < 6 else 0
    h += struct.pack("<I", legacy) + struct.pack("<5I", legacy, 0, 0, 0, 0)
    h += struct.pack("<3d", scale, scale, scale) + struct.pack("<3d", *offset)
    h += struct.pack("<6d", max(xs), min(xs), max(ys), min(ys), max(zs), min(zs))
    if minor >= 3:
        h += struct.pack("<Q", 0)
    if minor >= 4:
        h += struct.pack("<QIQ", 0, 0, n) + struct.pack("<15Q", n, *([0] * 14))
    assert len(h) == header_size, (len(h), header_size)
    body = bytearray()
    for i, (x, y, z) in enumerate(points):
        X, Y, Z = (int(round((v - o) / scale)) for v, o in zip((x, y, z), offset))
        if fmt < 6:
            rec = struct.pack("<iiiHBBbBH", X, Y, Z, 100 + i, 0x09, 2, 0, 0, 1)
            if fmt in (1, 3):
                rec += struct.pack("<d", 1000.0 + i)
            if fmt in (2, 3):
                rec += struct.pack("<HHH", 65535, 32768, 0)
        else:
            rec = struct.pack("<iiiHBBBBhHd", X, Y, Z, 100 + i, 0x11, 0, 2, 0, 0, 1, 1000.0 + i)
            if fmt == 7:
                rec += struct.pack("<HHH", 1, 2, 3)
        assert len(rec) == rec_len
        body += rec
    return bytes(h) + vlr + bytes(body)


def las_seeds():
    write("las", "las12_fmt0.las", las_file(2, 0, POINTS))
    write("las", "las12_fmt3.las", las_file(2, 3, POINTS[:5]))
    utm = [(x + 500000.0, y + 5400000.0, z + 100.0) for x, y, z in POINTS[:6]]
    vlr = struct.pack("<H", 0) + b"LASF_Projection".ljust(16, b"\0") + struct.pack("<HH", 34735, 8) \
        + b"GeoKeyDirectoryTag".ljust(32, b"\0") + struct.pack("<4H", 1, 1, 0, 0)
    write("las", "las13_fmt1_vlr_utm.las",
          las_file(3, 1, utm, scale=0.01, offset=(500000.0, 5400000.0, 0.0), vlr=vlr))
    write("las", "las14_fmt6.las", las_file(4, 6, POINTS))
    write("las", "las14_fmt7.las", las_file(4, 7, POINTS[:3]))


# ---- text, KITTI ------------------------------------------------------------------------------

def text_seeds():
    write("text", "plain.xyz", "".join(f"{x:g} {y:g} {z:g}\n" for x, y, z in POINTS))
    write("text", "header.csv",
          "x,y,z,intensity\n" + "".join(f"{x:g},{y:g},{z:g},{i}\n" for i, (x, y, z) in enumerate(POINTS)))
    write("text", "count.pts", f"{len(POINTS)}\n" +
          "".join(f"{x:.3f} {y:.3f} {z:.3f} -1200 10 20 30\n" for x, y, z in POINTS))
    write("text", "comments_semicolon_crlf.txt",
          "# exported\r\n// by hand\r\n% three columns\r\n"
          + "".join(f"{x:g};{y:g};{z:g}\r\n" for x, y, z in POINTS[:5]))
    write("text", "named_columns_tabs.asc",
          "intensity\tZ\tY\tX\n" + "".join(f"{i}\t{z:g}\t{y:g}\t{x:g}\n" for i, (x, y, z) in enumerate(POINTS[:5])))
    write("text", "special_values.xyz", "1 2 3\nnan 0 0\n-inf 1 1\n1e3 -2.5e-2 +7\n0 0 0\n")


def kitti_seeds():
    write("kitti", "sweep.bin", b"".join(struct.pack("<ffff", x, y, z, 0.5) for x, y, z in POINTS))
    write("kitti", "one.bin", struct.pack("<ffff", 10.0, -2.0, 0.5, 0.0))


# ---- OctoMap .bt ------------------------------------------------------------------------------

def bt_file(occupied, free, res):
    """An OcTree of depth 16 holding the given voxels (integer indices) as full-depth leaves,
    written as OctoMap's writeBinary writes it (2 bits per child: 01 occupied leaf, 10 free
    leaf, 11 inner node; two bytes per inner node, depth first)."""
    root = {}

    def insert(v, state):
        key = [c + 32768 for c in v]
        node = root
        for depth in range(16):
            b = 15 - depth
            idx = ((key[0] >> b) & 1) | (((key[1] >> b) & 1) << 1) | (((key[2] >> b) & 1) << 2)
            if depth == 15:
                node[idx] = state
            else:
                node = node.setdefault(idx, {})

    for v in free:
        insert(v, "free")
    for v in occupied:
        insert(v, "occ")
    out = bytearray()
    count = [1]

    def emit(node):
        bits = 0
        for i in range(8):
            c = node.get(i)
            if c is None:
                continue
            count[0] += 1
            code = 3 if isinstance(c, dict) else (2 if c == "occ" else 1)
            bits |= code << (2 * i)
        out.append(bits & 0xFF)
        out.append(bits >> 8)
        for i in range(8):
            if isinstance(node.get(i), dict):
                emit(node[i])

    emit(root)
    head = ("# Octomap OcTree binary file\n"
            "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
            f"id OcTree\nsize {count[0]}\nres {res:g}\ndata\n")
    return head.encode() + bytes(out)


def bt_seeds():
    write("bt", "one_voxel.bt", bt_file([(0, 0, 0)], [], 0.1))
    occ = [(i, j, 0) for i in range(3) for j in range(2)] + [(2, 2, 3), (-1, -1, 1)]
    free = [(0, 0, 1), (1, 0, 1), (5, 5, 5)]
    write("bt", "floor_free.bt", bt_file(occ, free, 0.05))
    write("bt", "far_apart.bt", bt_file([(1000, -2000, 3), (-3000, 40, -7)], [(1000, -2000, 4)], 0.2))


# ---- scenario, instances ----------------------------------------------------------------------

FULL_SCENARIO = """format: scantour-scenario/1
name: fuzz-seed
epsg: 25832
start: {x: 1.5, y: 0.5, yaw: 0.25}
vehicle:
  length: 1.2
  width: 0.8
  height: 1.6
  min_turning_radius: 1.5
  can_reverse: true
  speed: 3.0
sensor:
  height: 1.2
  max_range: 30.0
  min_elevation: -0.5
  max_elevation: 0.5
  sample_spacing: 1.0
  max_incidence: 1.2
  max_point_spacing: 0.05
  angular_resolution: 0.0035
  line_rate: 10.0
observe: drive
map:
  resolution: 0.1
  max_ground_slope: 0.26
  max_step: 0.1
  fill_radius: 0.25
  ground: sweep
  sensor_origin: [0, 0, 1.8]
  beam_spacing: 0.01745
  max_gap: 6.0
  self_radius: 2.5
zones:
  - {name: lawn, utility: 0.0, polygon: [[10, 0], [20, 0], [20, 8], [10, 8]]}
  - name: slow
    utility: 0.5
    polygon:
      - [0, 0]
      - [2, 0]
      - [2, 2]
pois:
  - {id: SW, x: 7.5, y: 7.5, z: 0.8}
  - {id: F1, x: 3.0, y: 9.9, z: 1.5, normal: [0, -1, 0]}
"""

MINIMAL_SCENARIO = "start: {x: 0, y: 0, yaw: 0}\npois:\n  - {id: a, x: 1, y: 2, z: 0.5}\n"


def scenario_seeds():
    for f in sorted(os.listdir(os.path.join(ROOT, "datasets"))):
        if f.endswith(".scenario.yaml"):
            shutil.copy(os.path.join(ROOT, "datasets", f), os.path.join(OUT, "scenario", f))
    write("scenario", "full.yaml", FULL_SCENARIO)
    write("scenario", "minimal.yaml", MINIMAL_SCENARIO)
    write("scenario", "json_style.yaml",
          '{"start": {"x": 0.5, "y": 1, "yaw": -3.1}, "observe": "stops", '
          '"pois": [{"id": "p1", "x": 1, "y": 1, "z": 1}, {"id": 2, "x": 3, "y": 1, "z": 0}]}\n')


def tsplib_seeds():
    src = os.path.join(ROOT, "tests", "data", "tsplib")
    for dirpath, _, files in os.walk(src):
        for f in sorted(files):
            shutil.copy(os.path.join(dirpath, f), os.path.join(OUT, "tsplib", f))
    bench = os.path.join(ROOT, "benchmarks", "instances")
    for f in ("tsplib/burma14.tsp", "tsplib/ulysses16.tsp", "atsp/br17.atsp"):
        if os.path.exists(os.path.join(bench, f)):
            shutil.copy(os.path.join(bench, f), os.path.join(OUT, "tsplib", os.path.basename(f)))


def coverage_seeds():
    write("coverage", "tiny.json",
          '{"format": "scantour-coverage/1", "name": "tiny",\n'
          ' "nodes": [{"x": 0, "y": 0}, {"x": 3, "y": 0}, {"x": 3, "y": 4}, {"x": 0, "y": 4}],\n'
          ' "costs": [[0, 3, 5, 4], [3, 0, 4, 5], [5, 4, 0, 3], [4, 5, 3, 0]],\n'
          ' "pois": 3,\n "visibility": [[0], [0, 1], [2]]}\n')
    write("coverage", "no_costs.json",
          '{"format": "scantour-coverage/1", "nodes": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, '
          '{"x": 1, "y": 1}], "pois": 2, "visibility": [[0, 1], [1]]}')
    write("coverage", "null_arcs.json",
          '{"format": "scantour-coverage/1", "name": "one-way",\n'
          ' "nodes": [{"x": 0, "y": 0}, {"x": 2, "y": 0}, {"x": 2, "y": 2}],\n'
          ' "costs": [[0, 2, null], [null, 0, 2], [2.5, null, 0]],\n'
          ' "pois": 2, "visibility": [[0], [1]]}\n')


def main():
    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    for t in ("pcd", "ply", "las", "text", "kitti", "bt", "scenario", "tsplib", "coverage"):
        os.makedirs(os.path.join(OUT, t), exist_ok=True)
    pcd_seeds()
    ply_seeds()
    las_seeds()
    text_seeds()
    kitti_seeds()
    bt_seeds()
    scenario_seeds()
    tsplib_seeds()
    coverage_seeds()
    total = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(OUT) for f in fs)
    print(f"{OUT}: {total} bytes")


if __name__ == "__main__":
    main()
