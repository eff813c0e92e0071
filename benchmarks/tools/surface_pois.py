#!/usr/bin/env python3
"""POIs taken from a scan's own points, on walls, poles and kerbs, as a scantour scenario.

Usage: surface_pois.py SCAN.pcd RES BASE.scenario.yaml OUT.scenario.yaml [BINS] [START_X START_Y GROUND_Z]

SCAN.pcd must be a binary PCD whose first three fields are float x y z (with or without one more
float field, e.g. KITTI's intensity). A point qualifies when its voxel (edge RES) has an occupied
voxel above or below it (a vertical structure) and a free horizontal neighbour (a surface, not
inside a solid), lies 3 to 20 m from the start horizontally and 0.1 to 2.5 m above GROUND_Z.
Per azimuth bin (BINS around the start, default 50) the nearest qualifying point becomes a POI:
deterministic, spread around the start. The vehicle, sensor, map and start come from BASE.

Issue 13's before/after figures (KITTI 00):
  surface_pois.py ../shared/data/real/kitti00/frames0-5_merged_voxel10cm.pcd 0.3 \
      datasets/kitti00.scenario.yaml /tmp/kitti50.yaml
  scantour map ../shared/data/real/kitti00/frames0-5_merged_voxel10cm.pcd \
      --scenario /tmp/kitti50.yaml -o /tmp/k50   # then see /tmp/k50/viewpoints.json "unobserved"
"""
import math
import struct
import sys


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    path, res, base, out = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
    bins = int(sys.argv[5]) if len(sys.argv) > 5 else 50
    sx, sy, ground = (float(v) for v in sys.argv[6:9]) if len(sys.argv) > 8 else (8.0, 0.0, -1.73)
    data = open(path, 'rb').read()
    head_end = data.index(b'DATA binary\n') + len(b'DATA binary\n')
    fields = next(l for l in data[:head_end].split(b'\n') if l.startswith(b'FIELDS')).split()[1:]
    stride = len(fields)
    n = (len(data) - head_end) // (4 * stride)
    raw = struct.unpack('<%df' % (n * stride), data[head_end:head_end + 4 * n * stride])
    pts = [raw[k:k + 3] for k in range(0, len(raw), stride)]
    vox = set(tuple(math.floor(c / res) for c in p) for p in pts)
    best = {}
    for p in pts:
        r = math.hypot(p[0] - sx, p[1] - sy)
        h = p[2] - ground
        if r < 3 or r > 20 or h < 0.1 or h > 2.5:
            continue
        x, y, z = (math.floor(c / res) for c in p)
        vertical = (x, y, z + 1) in vox or (x, y, z - 1) in vox
        surface = any(q not in vox for q in [(x + 1, y, z), (x - 1, y, z), (x, y + 1, z), (x, y - 1, z)])
        if not (vertical and surface):
            continue
        b = int((math.atan2(p[1] - sy, p[0] - sx) + math.pi) / (2 * math.pi / bins))
        if b not in best or r < best[b][0]:
            best[b] = (r, p)
    text = open(base).read().split('\npois:')[0]
    with open(out, 'w') as f:
        f.write('# POIs from the points of %s (surface_pois.py, %d azimuth bins)\n' % (path, bins))
        f.write(text + '\npois:\n')
        for k, (_, (_, p)) in enumerate(sorted(best.items())):
            f.write('  - {id: S%02d, x: %.3f, y: %.3f, z: %.3f}\n' % (k + 1, p[0], p[1], p[2]))
    print('%d POIs written to %s' % (len(best), out))


if __name__ == '__main__':
    main()
