#!/usr/bin/env python3
"""Per-cycle u_y(A) statistics of a run's probes.csv (used in docs/fsi.md, FSI3 at dx 0.005).

Cycles run between upward crossings (linearly interpolated) of one mid-level,
(max + min)/2 of u_y(A) over [T0, T1]. For each cycle it prints the u_y(A) mean (max + min)/2,
amplitude (max - min)/2, frequency 1/period and the raw drag mean; then the mean, sample
standard deviation, min and max of each over all cycles.
usage: python3 cycles.py probes.csv T0 [T1]"""
import sys, csv
f = sys.argv[1]; t0 = float(sys.argv[2]); t1 = float(sys.argv[3]) if len(sys.argv) > 3 else 1e9
T, Y, D, L = [], [], [], []
for r in csv.DictReader(open(f)):
    t = float(r['t'])
    if t0 <= t <= t1:
        T.append(t); Y.append(float(r['uy_A'])); D.append(float(r['drag'])); L.append(float(r['lift']))
if len(T) < 10:
    sys.exit('too few samples')
lvl = (max(Y) + min(Y)) / 2
ups = [T[i] + (lvl - Y[i]) * (T[i+1] - T[i]) / (Y[i+1] - Y[i])
       for i in range(len(T) - 1) if Y[i] < lvl <= Y[i+1]]
rows = []
for a, b in zip(ups, ups[1:]):
    idx = [i for i in range(len(T)) if a <= T[i] < b]
    ys = [Y[i] for i in idx]
    dm = sum(D[i] for i in idx) / len(idx)
    rows.append((a, b, (max(ys) + min(ys)) / 2 * 1e3, (max(ys) - min(ys)) / 2 * 1e3, 1 / (b - a), dm))
print('start      end        mean[mm]  amp[mm]  f[Hz]  drag-mean[N]')
for r in rows:
    print('%8.4f  %8.4f  %8.3f  %8.3f  %6.3f  %8.1f' % r)
n = len(rows)
if n:
    for j, name in ((2, 'mean'), (3, 'amp'), (4, 'freq'), (5, 'drag')):
        v = [r[j] for r in rows]; m = sum(v) / n
        sd = (sum((x - m) ** 2 for x in v) / max(n - 1, 1)) ** 0.5
        print('%-5s over %d cycles: %.3f  (sd %.3f, min %.3f, max %.3f)' % (name, n, m, sd, min(v), max(v)))
