#!/usr/bin/env python3
"""Where the first fluid layer sits around a circular body, and how the wall pressure quadrature
weights a drag-like and a lift-like pressure distribution, from the snapshots of a
`fluid-sph run` (plain Python 3, no packages; the weights q_i are those of wall_quadrature.py).

For each snapshot in [T0, T1]:
  * drag-mode weight  sum_i q_i,x cos(phi_i) / (-int cos^2 phi R dphi),
  * lift-mode weight  sum_i q_i,y sin(phi_i) / (-int sin^2 phi R dphi),
the force the quadrature gives for the pressure fields p = cos(phi) and p = sin(phi) (phi the
polar angle of the particle about the centre) over the exact surface integral of the same field
on the arc that the fluid touches (1 for an exact quadrature; with a plate of thickness T
attached at the back, the chord |y - c_y| < T/2 is left out of the arc). Then, over all
snapshots, per 30-degree sector (0 = downstream, 180 = the front stagnation point): the mean
distance of the first fluid layer from the surface (particles within 0.75 dx of it) in dx, the
particles per snapshot in that layer, the normal weight of the sector over its arc length and
the layer's mean pressure.

Usage: wall_layer.py RUN_DIR DX RHO0 BODY CX CY R T0 T1 [PLATE_T] [H_OVER_DX]
"""
import math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_quadrature import pressure_weights, snapshots  # noqa: E402

SECTORS = 12


def main():
    run, dx, rho0, body = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    cx, cy, rc, t0, t1 = (float(x) for x in sys.argv[5:10])
    plate = float(sys.argv[10]) if len(sys.argv) > 10 else 0.0
    h_over_dx = float(sys.argv[11]) if len(sys.argv) > 11 else 1.3

    def exposed(phi):
        return not (math.cos(phi) > 0 and abs(rc * math.sin(phi)) < 0.5 * plate)

    m = 20000
    arcs = [(k + 0.5) * 2 * math.pi / m for k in range(m)]
    ds = rc * 2 * math.pi / m
    exact_x = -sum(math.cos(p) ** 2 for p in arcs if exposed(p)) * ds
    exact_y = -sum(math.sin(p) ** 2 for p in arcs if exposed(p)) * ds
    gap = [[] for _ in range(SECTORS)]
    press = [[] for _ in range(SECTORS)]
    normal = [0.0] * SECTORS
    modes = []
    for t, fluid, walls in snapshots(run, t0, t1):
        pos, p, kind = fluid['points'], fluid['pressure'], fluid['kind']
        for i, x in enumerate(pos):
            d = math.hypot(x[0] - cx, x[1] - cy)
            if kind[i] == 0 and d < rc + 0.75 * dx:
                k = int((math.atan2(x[1] - cy, x[0] - cx) % (2 * math.pi)) / (2 * math.pi) * SECTORS)
                gap[k].append((d - rc) / dx)
                press[k].append(p[i])
        sx = sy = 0.0
        for i, _, qx, qy in pressure_weights(fluid, walls, {body}, dx, rho0, h_over_dx):
            x, y = pos[i][0] - cx, pos[i][1] - cy
            phi = math.atan2(y, x)
            sx += qx * math.cos(phi)
            sy += qy * math.sin(phi)
            k = int((phi % (2 * math.pi)) / (2 * math.pi) * SECTORS)
            normal[k] += -(qx * x + qy * y) / math.hypot(x, y)
        modes.append((sx / exact_x, sy / exact_y))
        print(f't = {t:.3f} s: drag-mode weight {modes[-1][0]:.4f}, lift-mode weight {modes[-1][1]:.4f}',
              flush=True)
    n = len(modes)
    if n == 0:
        sys.exit(f'no snapshot of {run} in [{t0}, {t1}] s')
    for c, name in enumerate(('drag', 'lift')):
        mean = sum(r[c] for r in modes) / n
        se = math.sqrt(sum((r[c] - mean) ** 2 for r in modes) / max(n - 1, 1) / n)
        print(f'{name}-mode weight over {n} snapshots: {mean:.4f} ± {se:.4f}')
    arc = 2 * math.pi * rc / SECTORS
    print('sector [deg]  first-layer distance [dx]  particles  normal weight / arc  layer pressure [Pa]')
    for k in range(SECTORS):
        g = gap[k]
        mean_gap = sum(g) / len(g) if g else float('nan')
        mean_p = sum(press[k]) / len(press[k]) if press[k] else float('nan')
        print(f'{k * 360 // SECTORS:4d}-{(k + 1) * 360 // SECTORS:<4d} {mean_gap:14.3f} {len(g) / n:16.1f} '
              f'{normal[k] / n / arc:15.4f} {mean_p:18.5g}')


if __name__ == '__main__':
    main()
