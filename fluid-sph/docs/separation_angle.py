#!/usr/bin/env python3
"""Separation points on a circular body from the snapshots of a `fluid-sph run` (plain Python 3):
the mean tangential velocity of the fluid particles within BAND metres of the surface, in bins
of 2.5 degrees of the polar angle phi (0 = downstream axis; empty bins are skipped), averaged
over the snapshots in [T0, T1]; a separation point is where that velocity changes sign, between the front stagnation
point (phi = 180) and the rear, on the upper (0 < phi < 180) and the lower side, located by
linear interpolation between bin centres.

Usage: separation_angle.py RUN_DIR CX CY R BAND T0 T1
"""
import math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_quadrature import snapshots  # noqa: E402

BINS = 144


def main():
    run = sys.argv[1]
    cx, cy, rad, band, t0, t1 = (float(x) for x in sys.argv[2:8])
    acc = [[0.0, 0] for _ in range(BINS)]
    n = 0
    for _, fluid, _ in snapshots(run, t0, t1):
        n += 1
        for x, v, k in zip(fluid['points'], fluid['velocity'], fluid['kind']):
            rx, ry = x[0] - cx, x[1] - cy
            r = math.hypot(rx, ry)
            if k == 0 and r < rad + band:
                b = int((math.atan2(ry, rx) % (2 * math.pi)) / (2 * math.pi) * BINS)
                acc[b][0] += (-v[0] * ry + v[1] * rx) / r  # counter-clockwise
                acc[b][1] += 1
    if n == 0:
        sys.exit(f'no snapshot of {run} in [{t0}, {t1}] s')
    width = 360.0 / BINS
    u = [a / c if c else float('nan') for a, c in acc]
    centre = [(b + 0.5) * width for b in range(BINS)]
    # upper side: from the front (180) towards the rear (0) the flow runs clockwise (u < 0)
    # until it separates; lower side: from 180 to 360 counter-clockwise (u > 0)
    def crossing(order, attached_sign):
        order = [b for b in order if acc[b][1] > 0]  # bins that hold particles
        for a, b in zip(order, order[1:]):
            if u[a] * attached_sign > 0 and u[b] * attached_sign <= 0:
                return centre[a] + (centre[b] - centre[a]) * u[a] / (u[a] - u[b])
        return float('nan')
    upper = crossing(list(range(BINS // 2 - 1, -1, -1)), -1.0)
    lower = crossing(list(range(BINS // 2, BINS)), 1.0)
    print(f'{n} snapshots, band {band} m: separation at {upper:.1f} deg (upper side) and '
          f'{lower:.1f} deg (lower side), i.e. {180 - upper:.1f} and {lower - 180:.1f} deg from '
          f'the front stagnation point')


if __name__ == '__main__':
    main()
