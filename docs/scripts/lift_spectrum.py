#!/usr/bin/env python3
"""Single-frequency Fourier amplitude of a run's lift, scanned over a band.

Usage: python3 docs/scripts/lift_spectrum.py RUN/probes.csv T0 T1 [F_LO F_HI STEP]

Reads probes.csv (columns t, lift [N/m]), keeps T0 <= t < T1 and prints, for f from F_LO to
F_HI (default 2 to 8 Hz in steps of 0.01 Hz), the amplitude |(2/N) sum_k lift_k exp(-2 pi i f t_k)|
of the raw lift, then the frequency with the largest amplitude. Unlike FFT bins of width
1/(T1 - T0), the scan places the peak to the step; its width is still about 1/(T1 - T0).
"""
import csv
import math
import sys


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    path, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    lo, hi, step = (float(x) for x in sys.argv[4:7]) if len(sys.argv) >= 7 else (2.0, 8.0, 0.01)
    with open(path) as f:
        d = [(float(r["t"]), float(r["lift"])) for r in csv.DictReader(f) if t0 <= float(r["t"]) < t1]
    if len(d) < 10:
        sys.exit(f"{path}: fewer than 10 samples in [{t0}, {t1}) s")
    n = len(d)
    best = (0.0, -1.0)
    k = 0
    while lo + k * step <= hi + 1e-12:
        f = lo + k * step
        c = sum(y * math.cos(2 * math.pi * f * t) for t, y in d) * 2 / n
        s = sum(y * math.sin(2 * math.pi * f * t) for t, y in d) * 2 / n
        a = math.hypot(c, s)
        print(f"{f:.3f} Hz {a:.1f} N")
        if a > best[1]:
            best = (f, a)
        k += 1
    print(f"peak: {best[0]:.3f} Hz, {best[1]:.1f} N")


if __name__ == "__main__":
    main()
