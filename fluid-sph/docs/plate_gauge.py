#!/usr/bin/env python3
"""The gauge part of the pressure force on the plate of a coupled run, per fluid snapshot (plain
Python 3): the plate's unit-pressure closure S = sum_i q_i (see wall_quadrature.py; wall
accelerations left out of p_ik), its |q|-weighted surface-mean pressure p_g, the pressure lift
sum_i q_i,y p_i, the gauge part p_g S_y, and u_y(A) from probes.csv; then their means, RMS and
correlations over the snapshots in [T0, T1].

Usage: plate_gauge.py RUN_DIR DX RHO0 T0 T1 [BODY]   (BODY: the plate's `body` index, default 2)
"""
import math, os, re, sys, csv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_quadrature import read_vtp  # noqa: E402


def main():
    run, dx, rho0, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    body = int(sys.argv[6]) if len(sys.argv) > 6 else 2
    h = 1.3 * dx
    sup = 2 * h
    a7 = 7.0 / (4 * math.pi * h * h)
    mass = rho0 * dx * dx

    def gfac(r):
        q = r / h
        return a7 * (-5 * q) * (1 - q / 2) ** 3 / h / r if 0 < q < 2 else 0.0

    pvd = open(os.path.join(run, 'vtk', 'fluid.pvd')).read()
    snaps = [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)]
    rows = list(csv.reader(open(os.path.join(run, 'probes.csv'))))
    iy = rows[0].index('uy_A')
    probe = [(float(r[0]), float(r[iy])) for r in rows[1:] if r[iy]]
    out = []
    for t, f in snaps:
        if not t0 <= t <= t1:
            continue
        n, a = read_vtp(os.path.join(run, 'vtk', f))
        _, w = read_vtp(os.path.join(run, 'vtk', f.replace('fluid', 'walls')))
        pos, rho, kind, p = a['points'], a['density'], a['kind'], a['pressure']
        pts = [(x[0], x[1], -1, i) for i, x in enumerate(pos)]
        pts += [(x[0], x[1], bb, -1) for x, bb in zip(w['points'], w['body'])]
        cell = {}
        for idx, pt in enumerate(pts):
            cell.setdefault((int(pt[0] // sup), int(pt[1] // sup)), []).append(idx)
        near = set((int(x[0] // sup), int(x[1] // sup)) for x, bb in zip(w['points'], w['body']) if bb == body)
        s = [0.0, 0.0]
        lift = qa_sum = qa_p = 0.0
        for i in range(n):
            if kind[i] != 0:
                continue
            x, y = pos[i][0], pos[i][1]
            kx, ky = int(x // sup), int(y // sup)
            if not any((kx + ox, ky + oy) in near for ox in (-1, 0, 1) for oy in (-1, 0, 1)):
                continue
            m1, wx, wy, hit = 0.0, 0.0, 0.0, False
            for ox in (-1, 0, 1):
                for oy in (-1, 0, 1):
                    for j in cell.get((kx + ox, ky + oy), []):
                        pt = pts[j]
                        ddx, ddy = x - pt[0], y - pt[1]
                        r2 = ddx * ddx + ddy * ddy
                        if r2 >= sup * sup or r2 == 0:
                            continue
                        g = gfac(math.sqrt(r2))
                        vj = mass / rho[pt[3]] if pt[2] < 0 else dx * dx
                        m1 += vj * g * r2
                        if pt[2] == body:
                            wx += vj * g * ddx
                            wy += vj * g * ddy
                            hit = True
            if not hit:
                continue
            bi = min(max(-2 / m1, 0.5), 2.0)
            vi = mass / rho[i]
            qx, qy = 2 * vi * bi * wx, 2 * vi * bi * wy
            qa = math.hypot(qx, qy)
            s[0] += qx
            s[1] += qy
            lift += qy * p[i]
            qa_sum += qa
            qa_p += qa * p[i]
        pg = qa_p / qa_sum
        uy = min(probe, key=lambda z: abs(z[0] - t))[1]
        out.append((t, uy, s[0], s[1], pg, lift, pg * s[1]))
        print(f't = {t:.3f} s: u_y(A) {uy * 1e3:8.3f} mm, S = ({s[0]:.4g}, {s[1]:.4g}) m, p_g {pg:9.4g} Pa, '
              f'pressure lift {lift:9.4g} N/m, gauge part {pg * s[1]:8.4g} N/m', flush=True)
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
    for name, c in [('u_y(A) [m]', 1), ('S_x [m]', 2), ('S_y [m]', 3), ('p_g [Pa]', 4),
                    ('pressure lift [N/m]', 5), ('gauge part of the lift [N/m]', 6)]:
        m, sd = stats(c)
        print(f'  {name}: mean {m:.4g}, RMS {sd:.4g}')
    print(f'  correlation with u_y(A): pressure lift {corr(5, 1):+.2f}, gauge part {corr(6, 1):+.2f}')


if __name__ == '__main__':
    main()
