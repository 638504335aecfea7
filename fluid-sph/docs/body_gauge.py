#!/usr/bin/env python3
"""The gauge part of the pressure force on a set of bodies, per fluid snapshot of a run (plain
Python 3). With the weights q_i of wall_quadrature.py (wall accelerations left out of p_ik):
the pressure force F = sum_i q_i p_i, the unit-pressure closure S = sum_i q_i, the |q|-weighted
surface-mean pressure p_g and the gauge part p_g S, for the set and for each body alone; with
u_y(A) from probes.csv where the run has it. Then means, RMS and, with u_y(A), the correlations
of the pressure lift and of its gauge part with it.

Usage: body_gauge.py RUN_DIR DX RHO0 BODIES T0 T1   (BODIES: `body` indices of the walls .vtp,
comma-separated; the cylinder is 1 and the plate 2 in the Turek-Hron cases)
"""
import csv, math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_quadrature import pressure_weights, snapshots  # noqa: E402


def main():
    run, dx, rho0 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    bodies = {int(b) for b in sys.argv[4].split(',')}
    t0, t1 = float(sys.argv[5]), float(sys.argv[6])
    rows = list(csv.reader(open(os.path.join(run, 'probes.csv'))))
    iy = rows[0].index('uy_A') if 'uy_A' in rows[0] else None
    probe = [(float(r[0]), float(r[iy])) for r in rows[1:] if iy is not None and r[iy]]
    out = []
    for t, fluid, walls in snapshots(run, t0, t1):
        p = fluid['pressure']
        per = {b: [0.0] * 6 for b in bodies}  # S_x, S_y, F_x, F_y, sum|q|, sum|q| p
        for i, b, qx, qy in pressure_weights(fluid, walls, bodies, dx, rho0):
            qa = math.hypot(qx, qy)
            for k, v in enumerate((qx, qy, qx * p[i], qy * p[i], qa, qa * p[i])):
                per[b][k] += v
        tot = [sum(per[b][k] for b in bodies) for k in range(6)]
        pg = tot[5] / tot[4]
        uy = min(probe, key=lambda z: abs(z[0] - t))[1] if probe else float('nan')
        out.append((t, uy, tot[0], tot[1], pg, tot[2], tot[3], pg * tot[0], pg * tot[1]))
        each = '; '.join(f'body {b}: S = ({v[0]:.4g}, {v[1]:.4g}) m, p_g {v[5] / v[4]:.4g} Pa, '
                         f'gauge part ({v[5] / v[4] * v[0]:.4g}, {v[5] / v[4] * v[1]:.4g}) N/m'
                         for b, v in sorted(per.items()) if v[4] > 0)
        print(f't = {t:.3f} s: u_y(A) {uy * 1e3:.3f} mm, S = ({tot[0]:.4g}, {tot[1]:.4g}) m, p_g {pg:.4g} Pa, '
              f'pressure force ({tot[2]:.4g}, {tot[3]:.4g}) N/m, gauge part ({pg * tot[0]:.4g}, {pg * tot[1]:.4g}) N/m'
              + (f' [{each}]' if len(bodies) > 1 else ''), flush=True)
    if not out:
        sys.exit(f'no snapshot of {run} in [{t0}, {t1}] s')

    def stats(c):
        v = [r[c] for r in out]
        m = sum(v) / len(v)
        return m, math.sqrt(sum((x - m) ** 2 for x in v) / len(v))

    def corr(c1, c2):
        (m1, s1), (m2, s2) = stats(c1), stats(c2)
        return sum((r[c1] - m1) * (r[c2] - m2) for r in out) / len(out) / (s1 * s2)

    print(f'{len(out)} snapshots in [{t0}, {t1}] s:')
    names = ['u_y(A) [m]', 'S_x [m]', 'S_y [m]', 'p_g [Pa]', 'pressure drag [N/m]', 'pressure lift [N/m]',
             'gauge part of the drag [N/m]', 'gauge part of the lift [N/m]']
    for c, name in enumerate(names, start=1):
        if c == 1 and not probe:
            continue
        m, sd = stats(c)
        print(f'  {name}: mean {m:.4g}, RMS {sd:.4g}')
    if probe and len(out) > 1:
        print(f'  correlation with u_y(A): pressure lift {corr(6, 1):+.2f}, gauge part {corr(8, 1):+.2f}')


if __name__ == '__main__':
    main()
