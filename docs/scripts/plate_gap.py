#!/usr/bin/env python3
"""Closest approach of fluid particles to the plate in a run's ParaView snapshots.

usage: python3 docs/scripts/plate_gap.py RUN DX T0 T1

For every snapshot of RUN in [T0, T1] s prints how many fluid particles lie within DX of the
plate's bounding box, the three smallest distances from a fluid particle to a plate particle
(body 2 of walls_*.vtp) in units of DX, and how many are closer than 0.6 DX. With the plate's
outer dummy layer Δx/2 inside its surface, a fluid particle that stays outside the plate is at
least about 0.8 Δx from every plate particle; one that leaked into or through the plate comes
closer. Standard library only; the snapshots are read with fluid-sph/docs/wall_quadrature.py.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "fluid-sph", "docs"))
from wall_quadrature import snapshots  # noqa: E402

PLATE = 2  # `body` index of the plate in walls_*.vtp


def main():
    run, dx, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    for t, fluid, walls in snapshots(run, t0, t1):
        plate = [p[:2] for p, b in zip(walls["points"], walls["body"]) if b == PLATE]
        xs = [p[0] for p in plate]
        ys = [p[1] for p in plate]
        x0, x1, y0, y1 = min(xs) - dx, max(xs) + dx, min(ys) - dx, max(ys) + dx
        gaps = []
        for q, kind in zip(fluid["points"], fluid["kind"]):
            if kind != 0 or not (x0 < q[0] < x1 and y0 < q[1] < y1):
                continue
            gaps.append(min(math.hypot(q[0] - p[0], q[1] - p[1]) for p in plate) / dx)
        gaps.sort()
        close = sum(1 for g in gaps if g < 0.6)
        print(
            f"t = {t:.4f} s: {len(gaps)} fluid particles near the plate, closest "
            + " ".join(f"{g:.3f}" for g in gaps[:3])
            + f" dx, {close} closer than 0.6 dx"
        )


if __name__ == "__main__":
    main()
