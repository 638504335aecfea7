#!/usr/bin/env python3
"""Replays the coupler's staggering watch (coupler/src/acceleration/staggering.rs) on the
coupling.csv of explicit runs, for calibrating `coupling.staggering_limit` (docs/stability.md,
"The staggering residual of explicit coupling").

For each run: the first 50-window median of the staggering residual (coupling.csv `residual`
= ||x~ - x||_2 / ||x~||_2 of the window's only pass), the lowest median and when, the largest
rise of a median over the lowest before it, the last median, and whether (and where) the watch
trips: median > max(LIMIT, 10 * lowest).

    LIMIT=3e-2 python3 docs/scripts/staggering_watch.py RUN1/coupling.csv RUN2/coupling.csv ...
"""
import csv
import os
import statistics
import sys

SPAN, GROWTH = 50, 10.0
LIMIT = float(os.environ.get("LIMIT", "3e-2"))

print("| run | t end [s] | first median | lowest median | largest rise | last median | watch |")
print("|---|---|---|---|---|---|---|")
for path in sys.argv[1:]:
    rows = list(csv.DictReader(open(path)))
    r = [float(x["residual"]) for x in rows]
    t = [float(x["t"]) for x in rows]
    lowest, first, worst, trip, m = float("inf"), None, (0.0, 0.0, 0.0), None, float("nan")
    for n in range(SPAN - 1, len(r)):
        m = statistics.median(r[n - SPAN + 1 : n + 1])
        first = m if first is None else first
        if m < lowest:
            lowest, t_lowest = m, t[n]
        if m / lowest > worst[0]:
            worst = (m / lowest, m, t[n])
        if trip is None and m > max(LIMIT, GROWTH * lowest):
            trip = (n, t[n], m)
    if first is None:
        print(f"| {path} | fewer than {SPAN} windows |")
        continue
    name = os.path.basename(os.path.dirname(os.path.abspath(path)))
    verdict = f"trips at window {trip[0]}, t = {trip[1]:.4f} s (median {trip[2]:.3g})" if trip else "quiet"
    print(
        f"| {name} | {t[-1]:.2f} | {first:.2g} | {lowest:.2g} (t = {t_lowest:.2f} s) | "
        f"{worst[0]:.1f} × (to {worst[1]:.2g} at {worst[2]:.2f} s) | {m:.2g} | {verdict} |"
    )
