#!/usr/bin/env python3
"""Cycle-by-cycle u_y(A) amplitude and frequency of a coupled run, and their mean.

Usage: python3 docs/scripts/cycle_amplitudes.py RUN/probes.csv T0 [REF_MM [REF_HZ]]

Reads the run's probes.csv (columns t, uy_A in m), keeps t >= T0, splits it into cycles at
the upward crossings of the midline (max + min)/2 of that span, and prints for each whole
cycle the half-range (max - min)/2 [mm] and 1/period [Hz], then the mean amplitude and
frequency over the cycles with the sample standard deviation of the amplitude. The benchmark's
own definition uses the last full period only (`fsi report`); this mean says how far one
period is from the run's typical cycle. Over the same whole cycles it also fits the lift's
first harmonic at the mean frequency (amplitude, and the RMS of what is left about it, the
force noise) and prints the drag mean. REF_MM / REF_HZ default to Featflow's FSI2 values,
81.66 mm and 1.93 Hz (Turek & Hron 2006).
"""
import csv
import math
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    path, t0 = sys.argv[1], float(sys.argv[2])
    ref_mm = float(sys.argv[3]) if len(sys.argv) > 3 else 81.66
    ref_hz = float(sys.argv[4]) if len(sys.argv) > 4 else 1.93
    t, y, lift, drag = [], [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            if float(row["t"]) >= t0:
                t.append(float(row["t"]))
                y.append(1e3 * float(row["uy_A"]))
                lift.append(float(row["lift"]))
                drag.append(float(row["drag"]))
    if len(y) < 3:
        sys.exit(f"{path}: fewer than 3 samples after t = {t0} s")
    mid = 0.5 * (max(y) + min(y))
    ups = [i for i in range(1, len(y)) if y[i - 1] < mid <= y[i]]
    cycles = []
    for a, b in zip(ups, ups[1:]):
        seg = y[a:b]
        cycles.append((0.5 * (max(seg) - min(seg)), 1.0 / (t[b] - t[a])))
    if len(cycles) < 2:
        sys.exit(f"{path}: fewer than two whole cycles after t = {t0} s")
    for amp, freq in cycles:
        print(f"{amp:.2f} mm {freq:.4f} Hz")
    n = len(cycles)
    mean_a = sum(a for a, _ in cycles) / n
    mean_f = sum(f for _, f in cycles) / n
    sd = (sum((a - mean_a) ** 2 for a, _ in cycles) / (n - 1)) ** 0.5
    print(
        f"n={n} mean amp {mean_a:.2f} mm ({100 * (mean_a / ref_mm - 1):+.1f} %), sd {sd:.2f}, "
        f"mean f {mean_f:.4f} ({100 * (mean_f / ref_hz - 1):+.2f} %)"
    )
    span = range(ups[0], ups[-1])
    m = len(span)
    w = 2 * math.pi * mean_f
    lift_mean = sum(lift[i] for i in span) / m
    c = 2 / m * sum((lift[i] - lift_mean) * math.cos(w * t[i]) for i in span)
    s = 2 / m * sum((lift[i] - lift_mean) * math.sin(w * t[i]) for i in span)
    rest = [lift[i] - lift_mean - c * math.cos(w * t[i]) - s * math.sin(w * t[i]) for i in span]
    rms = (sum(r * r for r in rest) / m) ** 0.5
    drag_mean = sum(drag[i] for i in span) / m
    print(
        f"over {t[ups[0]]:.3f}-{t[ups[-1]]:.3f} s: lift 1st harmonic {math.hypot(c, s):.1f} N "
        f"(residual RMS {rms:.1f} N), drag mean {drag_mean:.1f} N"
    )


if __name__ == "__main__":
    main()
