#!/usr/bin/env python3
"""Fourier amplitude of one probes.csv column over a time window, at a fixed frequency step.

    python3 docs/scripts/lift_spectrum.py RUN_DIR/probes.csv [COLUMN] [T0] [T1] [DF] [FMAX]

COLUMN defaults to lift, T0/T1 to the last 3 s, DF (bin width) to 0.25 Hz, FMAX to 20 Hz.
Prints the amplitude A(f) = 2/N |sum x_k e^{-2 pi i f t_k}| of the mean-removed samples (a
sinusoid of amplitude a gives A = a at its own frequency) for every bin, then the three
largest peaks. Pure Python, no numpy; the samples are used as written (probe_interval).
"""
import cmath
import csv
import sys


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    path = args[0]
    col = args[1] if len(args) > 1 else "lift"
    rows = [r for r in csv.DictReader(open(path)) if r.get(col) not in (None, "")]
    t_all = [float(r["t"]) for r in rows]
    t1 = float(args[3]) if len(args) > 3 else t_all[-1]
    t0 = float(args[2]) if len(args) > 2 else t1 - 3.0
    df = float(args[4]) if len(args) > 4 else 0.25
    fmax = float(args[5]) if len(args) > 5 else 20.0
    sel = [(float(r["t"]), float(r[col])) for r in rows if t0 <= float(r["t"]) <= t1]
    if len(sel) < 10:
        sys.exit(f"{path}: only {len(sel)} samples of {col} in [{t0}, {t1}] s")
    mean = sum(x for _, x in sel) / len(sel)
    spectrum = []
    k = 1
    while k * df <= fmax:
        f = k * df
        s = sum((x - mean) * cmath.exp(-2j * cmath.pi * f * t) for t, x in sel)
        spectrum.append((f, 2.0 * abs(s) / len(sel)))
        k += 1
    print(f"# {path}: {col} over {sel[0][0]:.3f}-{sel[-1][0]:.3f} s, {len(sel)} samples, mean {mean:.3f}")
    for f, a in spectrum:
        print(f"{f:7.2f} Hz  {a:10.3f}")
    peaks = sorted(
        (p for i, p in enumerate(spectrum)
         if (i == 0 or p[1] >= spectrum[i - 1][1]) and (i + 1 == len(spectrum) or p[1] >= spectrum[i + 1][1])),
        key=lambda p: -p[1],
    )[:3]
    print("# largest peaks: " + ", ".join(f"{a:.1f} at {f:.2f} Hz" for f, a in peaks))


if __name__ == "__main__":
    main()
