#!/usr/bin/env python3
"""High-frequency content of the FEM plate's velocity in plate_*.vtu snapshots.

usage: python3 docs/scripts/plate_ringing.py [--across N] RUN/vtk/plate_*.vtu

For each snapshot prints t, the rms over all nodes of v_x and v_y, and the rms of their
high-pass part: v minus its moving average over 17 node columns (±8 columns, 0.047 m for the
60 x 2 Q2 plate) along the plate, per row of nodes through the thickness. The flapping of the
plate is smooth along it and falls in the average; a ringing of the plate's high modes (bands
of a few elements) stays in the high-pass part.

Nodes are read in the writer's order: columns of N nodes through the thickness (N = 2 ny + 1
for ny Q2 elements across; default 5).
"""
import re
import sys


def read(path):
    s = open(path).read()

    def arr(name):
        m = re.search(r'Name="%s"[^>]*>(.*?)</DataArray>' % name, s, re.S)
        if m is None:
            sys.exit("%s: no DataArray %s" % (path, name))
        return [float(x) for x in m.group(1).split()]

    t = float(re.search(r'Name="TimeValue"[^>]*>([^<]*)<', s).group(1))
    return t, arr("velocity")


def high_pass(row, half=8):
    out = []
    for i in range(len(row)):
        lo, hi = max(0, i - half), min(len(row), i + half + 1)
        out.append(row[i] - sum(row[lo:hi]) / (hi - lo))
    return out


def rms(rows):
    n = sum(len(r) for r in rows)
    return (sum(x * x for r in rows for x in r) / n) ** 0.5


def main(argv):
    across = 5
    if len(argv) > 1 and argv[0] == "--across":
        across = int(argv[1])
        argv = argv[2:]
    if not argv:
        sys.exit(__doc__)
    print("t[s]      rms_vx  hp_vx   rms_vy  hp_vy   [m/s]")
    for path in argv:
        t, v = read(path)
        nodes = len(v) // 3
        if nodes % across:
            sys.exit("%s: %d nodes is not a multiple of %d across" % (path, nodes, across))
        cols = nodes // across
        vx = [[v[3 * (across * c + k)] for c in range(cols)] for k in range(across)]
        vy = [[v[3 * (across * c + k) + 1] for c in range(cols)] for k in range(across)]
        print("%-9.4f %-7.3f %-7.3f %-7.3f %-7.3f" % (
            t, rms(vx), rms([high_pass(r) for r in vx]), rms(vy), rms([high_pass(r) for r in vy])))


if __name__ == "__main__":
    main(sys.argv[1:])
