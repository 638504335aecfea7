#!/usr/bin/env python3
"""The quadrature of the pairwise wall pressure force on a circular body, from the snapshots of a
`fluid-sph run` (plain Python 3, no packages).

The pressure part of the force on body b is the reciprocal of the fluid-wall pair forces,
    F_b = sum_i q_i p_i  (symmetric pairs, p_ik = p_i without gravity or wall acceleration),
    q_i = 2 V_i b_i sum_{k in b} V_k g_ik r_ik,   V_i = m/rho_i,  V_k = dx^2,
with b_i the first-moment normalisation of fluid particle i. For a circle of radius R the exact
surface integral of p n has the weights q_i summing to zero (a uniform pressure exerts no force)
and, projected on the outward normal, to the perimeter 2 pi R. Per snapshot in [T0, T1] this
prints
  * the normal weight over the perimeter, -sum_i q_i.n_i / (2 pi R)  (1 for an exact quadrature),
  * the unit-pressure closure S = sum_i q_i  [m]  (0 for an exact quadrature): a uniform
    pressure p_g adds p_g S to the force,
  * the |q|-weighted mean surface pressure p_g and the mean distance of the first fluid layer
    from the surface (particles within 0.75 dx of it), in dx,
and their means with standard errors over the snapshots.

Usage: wall_quadrature.py RUN_DIR DX RHO0 BODY CX CY R T0 T1 [H_OVER_DX]
(BODY: the `body` index of the walls .vtp; the cylinder is 1 in the Turek-Hron and 2D-1 cases.)
"""
import math, os, re, struct, sys


def read_vtp(path):
    """Point arrays of a .vtp written by fluid-sph (appended raw binary, UInt64 headers)."""
    b = open(path, 'rb').read()
    tag = b'<AppendedData encoding="raw">\n_'
    i = b.index(tag) + len(tag)
    head = b[:i].decode()
    n = int(re.search(r'NumberOfPoints="(\d+)"', head).group(1))
    arrays = {}
    pat = r'<DataArray type="(\w+)"(?: Name="(\w+)")? NumberOfComponents="(\d+)" format="appended" offset="(\d+)"'
    for m in re.finditer(pat, head):
        ty, name, comps, off = m.group(1), m.group(2) or 'points', int(m.group(3)), int(m.group(4))
        length = struct.unpack_from('<Q', b, i + off)[0]
        fmt = {'Float64': 'd', 'Int32': 'i'}[ty]
        vals = struct.unpack_from('<%d%s' % (length // struct.calcsize(fmt), fmt), b, i + off + 8)
        arrays[name] = [vals[k * comps:(k + 1) * comps] for k in range(n)] if comps > 1 else list(vals)
    return n, arrays


def snapshots(run, t0, t1):
    """(t, fluid arrays, wall arrays) of every snapshot of RUN in [t0, t1] s, from its .pvd."""
    pvd = open(os.path.join(run, 'vtk', 'fluid.pvd')).read()
    for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd):
        t = float(t)
        if t0 <= t <= t1:
            _, fluid = read_vtp(os.path.join(run, 'vtk', f))
            _, walls = read_vtp(os.path.join(run, 'vtk', f.replace('fluid', 'walls')))
            yield t, fluid, walls


def pressure_weights(fluid, walls, bodies, dx, rho0, h_over_dx=1.3):
    """The weights q_i (one vector per body in `bodies`) of every fluid particle beside those
    bodies: yields (i, body, qx, qy), q_i = 2 V_i b_i sum_{k in body} V_k g_ik r_ik."""
    h = h_over_dx * dx
    sup = 2 * h
    a7 = 7.0 / (4 * math.pi * h * h)  # Wendland C2 in 2D
    mass = rho0 * dx * dx

    def gfac(r):  # W'(r)/r
        q = r / h
        return a7 * (-5 * q) * (1 - q / 2) ** 3 / h / r if 0 < q < 2 else 0.0

    pos, rho, kind = fluid['points'], fluid['density'], fluid['kind']
    pts = [(x[0], x[1], -1, i) for i, x in enumerate(pos)]
    pts += [(x[0], x[1], bb, -1) for x, bb in zip(walls['points'], walls['body'])]
    cell = {}
    for idx, pt in enumerate(pts):
        cell.setdefault((int(pt[0] // sup), int(pt[1] // sup)), []).append(idx)
    near = set((int(x[0] // sup), int(x[1] // sup))
               for x, bb in zip(walls['points'], walls['body']) if bb in bodies)
    for i in range(len(pos)):
        if kind[i] != 0:
            continue
        x, y = pos[i][0], pos[i][1]
        kx, ky = int(x // sup), int(y // sup)
        if not any((kx + ox, ky + oy) in near for ox in (-1, 0, 1) for oy in (-1, 0, 1)):
            continue
        m1 = 0.0
        w = {}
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
                    if pt[2] in bodies:
                        wb = w.setdefault(pt[2], [0.0, 0.0])
                        wb[0] += vj * g * ddx
                        wb[1] += vj * g * ddy
        if not w:
            continue
        bi = min(max(-2 / m1, 0.5), 2.0)
        vi = mass / rho[i]
        for body, (wx, wy) in w.items():
            yield i, body, 2 * vi * bi * wx, 2 * vi * bi * wy


def main():
    run, dx, rho0, body = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    cx, cy, rc, t0, t1 = (float(x) for x in sys.argv[5:10])
    h_over_dx = float(sys.argv[10]) if len(sys.argv) > 10 else 1.3
    rows = []
    for t, fluid, walls in snapshots(run, t0, t1):
        pos, p, kind = fluid['points'], fluid['pressure'], fluid['kind']
        gaps = [(math.hypot(x[0] - cx, x[1] - cy) - rc) / dx for x, k in zip(pos, kind)
                if k == 0 and math.hypot(x[0] - cx, x[1] - cy) < rc + 0.75 * dx]
        normal = s_x = s_y = qa_sum = qa_p = 0.0
        for i, _, qx, qy in pressure_weights(fluid, walls, {body}, dx, rho0, h_over_dx):
            x, y = pos[i][0], pos[i][1]
            d = math.hypot(x - cx, y - cy)
            qa = math.hypot(qx, qy)
            normal += -(qx * (x - cx) + qy * (y - cy)) / d
            s_x += qx
            s_y += qy
            qa_sum += qa
            qa_p += qa * p[i]
        row = (normal / (2 * math.pi * rc), s_x, s_y, qa_p / qa_sum, sum(gaps) / len(gaps))
        rows.append(row)
        print(f't = {t:.3f} s: normal weight/perimeter {row[0]:.4f}, S = ({s_x:.4g}, {s_y:.4g}) m, '
              f'surface-mean p {row[3]:.5g} Pa, first-layer distance {row[4]:.4f} dx', flush=True)
    k = len(rows)
    if k == 0:
        sys.exit(f'no snapshot of {run} in [{t0}, {t1}] s')
    mean = [sum(r[c] for r in rows) / k for c in range(5)]
    se = [math.sqrt(sum((r[c] - mean[c]) ** 2 for r in rows) / max(k - 1, 1) / k) for c in range(5)]
    print(f'mean over {k} snapshots in [{t0}, {t1}] s: normal weight/perimeter {mean[0]:.4f} ± {se[0]:.4f}, '
          f'S_x {mean[1]:.4g} ± {se[1]:.2g} m, S_y {mean[2]:.4g} ± {se[2]:.2g} m, surface-mean p {mean[3]:.5g} Pa, '
          f'gauge part p_g S_x {mean[3] * mean[1]:.4g} N/m, first-layer distance {mean[4]:.4f} ± {se[4]:.4f} dx')


if __name__ == '__main__':
    main()
