#!/usr/bin/env python3
"""Periodic fit of a coupled run's FEM plate motion, for fluid-sph's `forced_plate` example.

Reads the plate snapshots RUN/vtk/plate_*.vtu with TimeValue in [T0, T1] (ASCII VTK written
by solid-fem: deformed Points, point arrays `displacement` and `velocity`) and fits, at every
node and for each displacement component, a Fourier series of the given frequency F,
    u(t) = a0 + sum_{k=1..K} ( c_k cos(k w t) + s_k sin(k w t) ),   w = 2 pi F,
by least squares on the displacements and on the velocities together
(du/dt = sum k w (-c_k sin + s_k cos); velocity rows are divided by w so that both kinds of
row weigh alike). The snapshots are a few per period (0.05 s apart at 1.9 Hz), but they fall
at different phases from period to period, so over several periods they sample the cycle.

Writes OUT.csv: a comment line `# frequency_hz=F harmonics=K nx=NX ny=NY t0=T0 t1=T1 rms=...`,
then one row per node in the mesh's own order (column-major: NY+1 nodes across at each of the
NX+1 stations along the plate): reference x, y, then a0, c1, s1, ..., cK, sK for u_x and for
u_y. Prints the fit's RMS residual over all nodes and samples, relative to the RMS motion.

usage: python3 plate_shape_fit.py RUN T0 T1 F OUT.csv [K=3]"""
import glob
import math
import os
import re
import sys

from fourier_lsq import derivative_row, normal_matrix, row, solve_normal


def arrays(path):
    """(time, reference points, displacements, velocities) of one plate snapshot."""
    s = open(path).read()
    t = float(re.search(r'Name="TimeValue"[^>]*>\s*([^<\s]+)', s).group(1))

    def vec(name):
        m = re.search(r'Name="%s"[^>]*>([^<]*)<' % name, s)
        v = [float(x) for x in m.group(1).split()]
        return [(v[i], v[i + 1]) for i in range(0, len(v), 3)]
    pts, u, v = vec('Points'), vec('displacement'), vec('velocity')
    ref = [(p[0] - d[0], p[1] - d[1]) for p, d in zip(pts, u)]
    return t, ref, u, v


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    run, t0, t1, freq, out = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
    harmonics = int(sys.argv[6]) if len(sys.argv) > 6 else 3
    snaps = []
    for f in sorted(glob.glob(os.path.join(run, 'vtk', 'plate_*.vtu'))):
        t, ref, u, v = arrays(f)
        if t0 <= t <= t1:
            snaps.append((t, ref, u, v))
    if len(snaps) < 2 * (2 * harmonics + 1):
        sys.exit('%d snapshots in [%g, %g] s: too few for %d harmonics' % (len(snaps), t0, t1, harmonics))
    w = 2 * math.pi * freq
    ref = snaps[0][1]
    # rows of the design matrix: displacement rows and velocity rows (/w)
    rows = [row(t, w, harmonics) for t, _, _, _ in snaps] + \
        [derivative_row(t, w, harmonics) for t, _, _, _ in snaps]
    ata = normal_matrix(rows)
    coeffs, res2, sig2 = [], 0.0, 0.0
    for node in range(len(ref)):
        per_node = []
        for comp in range(2):
            rhs_vals = [s[2][node][comp] for s in snaps] + [s[3][node][comp] / w for s in snaps]
            x = solve_normal(ata, rows, rhs_vals)
            for r, y in zip(rows, rhs_vals):
                res2 += (sum(a * b for a, b in zip(r, x)) - y) ** 2
            mean = sum(rhs_vals[:len(snaps)]) / len(snaps)
            sig2 += sum((y - mean) ** 2 for y in rhs_vals[:len(snaps)]) + sum(y ** 2 for y in rhs_vals[len(snaps):])
            per_node.append(x)
        coeffs.append(per_node)
    rms = math.sqrt(res2 / sig2) if sig2 > 0 else 0.0
    # the mesh: NY+1 nodes across per station (the first station is the clamp, on the cylinder)
    ny = 0
    while ny + 1 < len(ref) and abs(ref[ny + 1][0] - ref[0][0]) < 2e-3 and ref[ny + 1][1] > ref[ny][1]:
        ny += 1
    nx = len(ref) // (ny + 1) - 1
    with open(out, 'w') as f:
        f.write('# frequency_hz=%.6f harmonics=%d nx=%d ny=%d t0=%g t1=%g snapshots=%d rms=%.4f\n'
                % (freq, harmonics, nx, ny, t0, t1, len(snaps), rms))
        names = ['a0'] + ['%s%d' % (c, k) for k in range(1, harmonics + 1) for c in ('c', 's')]
        f.write('x,y,' + ','.join('ux_' + n for n in names) + ',' + ','.join('uy_' + n for n in names) + '\n')
        for (x, y), (cx, cy) in zip(ref, coeffs):
            f.write('%.9e,%.9e,' % (x, y) + ','.join('%.9e' % c for c in cx + cy) + '\n')
    tip = max(range(len(ref)), key=lambda i: (ref[i][0], -abs(ref[i][1] - 0.2)))
    cy = coeffs[tip][1]
    print('%d snapshots in [%g, %g] s, %d nodes (%d x %d elements), relative RMS residual %.4f'
          % (len(snaps), t0, t1, len(ref), nx, ny, rms))
    print('tip node (%.4f, %.4f): u_y mean %.2f mm, first harmonic %.2f mm, third %.2f mm'
          % (ref[tip][0], ref[tip][1], cy[0] * 1e3, math.hypot(cy[1], cy[2]) * 1e3,
             math.hypot(cy[5], cy[6]) * 1e3 if harmonics >= 3 else 0.0))
    # 1/2 w^2 int |U1|^2 dx along the mid-line (trapezoidal over the stations); times rho_s h it
    # is the largest kinetic energy per metre of depth of the first harmonic's u_y
    mid = [coeffs[i * (ny + 1) + ny // 2][1] for i in range(nx + 1)]
    xs = [ref[i * (ny + 1) + ny // 2][0] for i in range(nx + 1)]
    u1 = [math.hypot(c[1], c[2]) ** 2 for c in mid]
    integral = sum(0.5 * (u1[i] + u1[i + 1]) * (xs[i + 1] - xs[i]) for i in range(nx))
    print('first harmonic of u_y on the mid-line: w^2/2 int |U1|^2 dx = %.5f m^3/s^2 '
          '(times rho_s h: the kinetic energy per metre of depth)' % (0.5 * w * w * integral))


if __name__ == '__main__':
    main()
