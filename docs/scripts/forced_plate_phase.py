#!/usr/bin/env python3
"""Harmonics of the plate's lift in a `forced_plate` run, against the prescribed tip motion.

Reads PREFIX.windows.csv (fluid-sph/examples/forced_plate.rs) and fits over [T0, T1], at the
frequency F of the motion, u_y(A)(t) and the plate's lift F_y(t) (and the whole obstacle's,
`obstacle_fy`) by a0 + sum_{k=1..3} (c_k cos k w t + s_k sin k w t). It prints the first
harmonic of u_y(A), U1, and of each lift, F1, with the lift's phase lead over the tip
displacement, and splits F1 into the part in phase with the displacement (F1 cos(phase):
negative is a restoring, stiffness-like force; the added-mass force of an accelerating plate
shows up here too) and the part in phase with the velocity (F1 sin(phase): positive does
work on the plate). T0 and T1 should span whole periods.

usage: python3 forced_plate_phase.py PREFIX T0 T1 F"""
import csv
import math
import sys

from fourier_lsq import fit


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    prefix, t0, t1, freq = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    w = 2 * math.pi * freq
    cols = {'t': [], 'tip_uy': [], 'plate_fy': [], 'obstacle_fy': []}
    for r in csv.DictReader(open(prefix + '.windows.csv')):
        t = float(r['t'])
        if t0 <= t <= t1:
            for k in cols:
                cols[k].append(float(r[k]))
    if len(cols['t']) < 20:
        sys.exit('too few windows in [%g, %g] s' % (t0, t1))
    u = fit(cols['t'], cols['tip_uy'], w)
    u1 = math.hypot(u[1], u[2])
    phase_u = math.atan2(u[1], u[2])  # u = U1 sin(w t + phase_u)
    print('%s, %.4f-%.4f s, f = %.4f Hz: u_y(A) first harmonic %.2f mm, mean %.2f mm'
          % (prefix, t0, t1, freq, u1 * 1e3, u[0] * 1e3))
    for name in ('plate_fy', 'obstacle_fy'):
        c = fit(cols['t'], cols[name], w)
        f1 = math.hypot(c[1], c[2])
        lead = math.atan2(c[1], c[2]) - phase_u
        lead = (lead + math.pi) % (2 * math.pi) - math.pi
        print('  %-12s mean %8.2f N, F1 %8.2f N, phase lead %7.2f deg: with displacement %8.2f N, '
              'with velocity %7.2f N; F3 %6.2f N'
              % (name, c[0], f1, math.degrees(lead), f1 * math.cos(lead), f1 * math.sin(lead),
                 math.hypot(c[5], c[6])))


if __name__ == '__main__':
    main()
