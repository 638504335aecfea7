#!/usr/bin/env python3
"""Richardson extrapolation of the Featflow table over its mesh levels (docs/fsi.md, session 22).

For one case and time step of reference/data/turek_hron_reference_values.csv it takes the
featflow_fsi_tests_table rows of three successive mesh levels (each level halves the mesh size)
and, per quantity, for the mean and for the amplitude: the ratio of successive differences
r = (q4 - q3) / (q3 - q2), the observed order p = -log2 r, and the extrapolated limit
q_inf = q4 + (q4 - q3) r / (1 - r), with its change against the finest level, and the range of
q_inf over every perturbation of the three table values by half a unit of their last printed
digit (the table's rounding). A quantity whose differences do not shrink monotonically
(r outside 0 .. 0.9) is not in the asymptotic range and gets no limit.
usage: python3 richardson.py CSV CASE DT"""
import sys, csv, math, itertools

args = sys.argv[1:]
if len(args) < 3:
    sys.exit(__doc__)
path, case, dt = args[0], args[1], float(args[2])
rows = [r for r in csv.reader(l for l in open(path) if not l.startswith('#'))
        if len(r) >= 8 and r[0] == case and r[1] == 'featflow_fsi_tests_table'
        and math.isclose(float(r[3]), dt)]
levels = sorted({r[2] for r in rows})
if len(levels) < 3:
    sys.exit(f'{path}: {case} at dt {dt} has {len(levels)} mesh levels ({levels}); need 3')
levels = levels[-3:]


def extrapolate(q):
    d1, d2 = q[1] - q[0], q[2] - q[1]
    if d1 == 0:
        return float('nan'), float('nan'), float('nan')
    r = d2 / d1
    if not 0 < r < 0.9:  # not converging monotonically, or too slowly to extrapolate
        return r, float('nan'), float('nan')
    return r, -math.log2(r), q[2] + d2 * r / (1 - r)


print(f'{case}, dt {dt}, levels {", ".join(levels)}')
print('quantity        values (coarse -> fine)          ratio  order  limit      vs finest  range with rounding')
for name in sorted({r[4] for r in rows}):
    for col, label in ((5, 'mean'), (6, 'amplitude')):
        text = [next(r for r in rows if r[2] == lv and r[4] == name)[col] for lv in levels]
        q = [float(t) for t in text]
        half_unit = [0.5 * 10.0 ** -(len(t.split('.')[1]) if '.' in t else 0) for t in text]
        r, p, lim = extrapolate(q)
        span = ''
        if not math.isnan(lim):
            lims = [extrapolate([a + s * e for a, s, e in zip(q, signs, half_unit)])[2]
                    for signs in itertools.product((-1, 1), repeat=3)]
            if any(math.isnan(v) for v in lims):
                span = 'not monotone within the rounding'
            else:
                span = f'{min(lims):.6g} .. {max(lims):.6g}'
        rel = f'{100 * (lim / q[2] - 1):+.1f} %' if not math.isnan(lim) and q[2] != 0 else 'n/a'
        vals = ', '.join(f'{v:.6g}' for v in q)
        print(f'{name + " " + label:15s} {vals:32s} {r:6.3f} {p:6.2f}  {lim:<10.6g} {rel:10s} {span}')
