#!/usr/bin/env python3
"""Per-cycle lift statistics of a fluid run's probes.csv (used in fluid-sph/docs/validation.md,
CFD3 at dx 0.0025).

The lift and drag are first smoothed by a centred moving average of W seconds (default 0.02 s,
the standalone fluid's force filter: it removes the weakly compressible fluid's acoustic noise
above 50 Hz and attenuates a 4.4 Hz lift by about 1 %). Cycles run between upward crossings
(linearly interpolated) of one mid-level, (max + min)/2 of the smoothed lift over [T0, T1],
with a hysteresis of 10 % of the half range (the signal must fall below the level minus that
band before the next upward crossing counts). For each cycle it prints the lift mean
(max + min)/2, amplitude (max - min)/2, frequency 1/period and the smoothed drag mean over the
cycle; then the mean, sample standard deviation, min and max of each over all cycles.
usage: python3 lift_cycles.py probes.csv T0 T1 [W]"""
import csv
import sys

f = sys.argv[1]
t0, t1 = float(sys.argv[2]), float(sys.argv[3])
w = float(sys.argv[4]) if len(sys.argv) > 4 else 0.02
T, D, L = [], [], []
for r in csv.DictReader(open(f)):
    if r['lift'] == '' or r['drag'] == '':
        continue
    T.append(float(r['t'])); D.append(float(r['drag'])); L.append(float(r['lift']))


def smooth(t, y, width):
    """Centred moving average over [t - width/2, t + width/2] (two pointers, O(n))."""
    out, lo, hi, s = [], 0, 0, 0.0
    for i, ti in enumerate(t):
        while hi < len(t) and t[hi] <= ti + width / 2:
            s += y[hi]; hi += 1
        while t[lo] < ti - width / 2:
            s -= y[lo]; lo += 1
        out.append(s / (hi - lo))
    return out


Ls, Ds = smooth(T, L, w), smooth(T, D, w)
idx = [i for i in range(len(T)) if t0 <= T[i] <= t1]
if len(idx) < 10:
    sys.exit('too few samples in [T0, T1]')
lmax, lmin = max(Ls[i] for i in idx), min(Ls[i] for i in idx)
lvl, band = (lmax + lmin) / 2, 0.1 * (lmax - lmin) / 2
ups, armed = [], False
for a, b in zip(idx, idx[1:]):
    if Ls[a] < lvl - band:
        armed = True
    if armed and Ls[a] < lvl <= Ls[b]:
        ups.append(T[a] + (lvl - Ls[a]) * (T[b] - T[a]) / (Ls[b] - Ls[a]))
        armed = False
rows = []
for a, b in zip(ups, ups[1:]):
    c = [i for i in idx if a <= T[i] < b]
    ls = [Ls[i] for i in c]
    dm = sum(Ds[i] for i in c) / len(c)
    rows.append((a, b, (max(ls) + min(ls)) / 2, (max(ls) - min(ls)) / 2, 1 / (b - a), dm))
print('# lift smoothed over %g s; level %.1f N, hysteresis %.1f N' % (w, lvl, band))
print('start      end        mean[N]   amp[N]   f[Hz]  drag-mean[N]')
for r in rows:
    print('%8.4f  %8.4f  %8.1f  %8.1f  %6.3f  %8.1f' % r)
n = len(rows)
for j, name in ((2, 'mean'), (3, 'amp'), (4, 'freq'), (5, 'drag')):
    if n:
        v = [r[j] for r in rows]
        m = sum(v) / n
        sd = (sum((x - m) ** 2 for x in v) / max(n - 1, 1)) ** 0.5
        print('%-5s over %d cycles: %.3f  (sd %.3f, min %.3f, max %.3f)' % (name, n, m, sd, min(v), max(v)))
