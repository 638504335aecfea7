#!/usr/bin/env python3
"""The window-size table of docs/sweep.md ("FSI2: windows from one fluid step to 4 ms in the
developed state", session 30) from the sweeps' sweep.csv files.

usage: windows_table.py [--lift-from T] SWEEP_DIR... (each with a sweep.csv written by `fsi sweep`)

--lift-from T: the lift column's start time [s] (default 14.1, FSI2's forks from t = 14 s;
docs/sweep/fsi3-windows-s31/ uses 4.1 for FSI3's forks from t = 4 s).

Fluid solves = the fork's fluid steps x mean iterations per window (each sub-iteration
repeats the window's fluid steps). A failed point shows its status instead."""
import csv
import os
import re
import statistics
import sys

args = sys.argv[1:]
lift_from = 14.1
if args[:1] == ["--lift-from"]:
    lift_from = float(args[1])
    args = args[2:]
rows = []
for d in args:
    for r in csv.DictReader(open(f"{d}/sweep.csv")):
        if r["kind"].startswith("fork"):
            r["dir"] = d
            rows.append(r)


def lift_sd(r):
    """Standard deviation of the raw plate-and-cylinder lift [N/m] over t >= lift_from (probes.csv)."""
    path = os.path.join(r["dir"], "points", r["name"], "probes.csv")
    lift = [float(x["lift"]) for x in csv.DictReader(open(path)) if float(x["t"]) >= lift_from]
    return statistics.pstdev(lift) if len(lift) > 1 else float("nan")


def short_failure(r):
    """`window N, iteration k: fluid blow-up at t = T s at (x, y) m` from a failed point's status;
    the first 160 characters of its diagnosis where the status has another form."""
    text = r["status"] + " " + r["diagnosis"]
    head = re.search(r"window (\d+) \(t = [^)]*\), iteration (\d+)", text)
    blow = re.search(r"fluid blow-up at t = ([0-9.]+) s", text)
    where = re.search(r"at particle (\([^)]*\) m)", text)
    if head and blow and where:
        return (f"window {head.group(1)}, iteration {head.group(2)}: fluid blow-up at "
                f"t = {blow.group(1)} s at {where.group(1)}")
    return r["diagnosis"][:160]


def label(r):
    if r["scheme"] == "constant":
        return f"constant ω = {float(r['omega']):g}"
    if r["scheme"] == "aitken":
        return f"Aitken, ω_init {float(r['omega']):g}"
    return r["scheme"]


order = {"aitken": 0, "constant": 1, "explicit": 2}
rows.sort(key=lambda r: (order.get(r["scheme"], 9), -float(r["omega"] or 0), float(r["window_s"])))
print(f"| scheme | window [ms] | fluid steps (per window) | it/window mean (max) | fluid solves | u_y(A) amplitude / frequency error, last full period | lift sd from {lift_from:g} s [N/m] | outcome |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    w = float(r["window_s"])
    steps = int(r["fluid_steps"]) if r["fluid_steps"] else None
    windows = int(r["windows"]) if r["windows"] else None
    per = f"{steps} ({steps / windows:.0f})" if steps and windows else ""
    if r["status"] == "ok":
        it = f"{float(r['it_mean']):.2f} ({r['it_max']})"
        solves = f"{steps * float(r['it_mean']):,.0f}".replace(",", " ")
        err = f"{100 * float(r['err_uy_amp']):+.2f} % / {100 * float(r['err_freq']):+.2f} %"
        outcome = "ok"
        if r["staggering_residual"]:
            outcome += f"; staggering residual {float(r['staggering_residual']):.1e}"
    else:
        # A failed point: its iterations up to the failure, and the failure in short.
        done = int(r["windows"] or 0)
        it = f"{float(r['it_mean']):.2f} ({r['it_max']}) over {done} windows" if done else "no window completed"
        solves, err = "", ""
        outcome = r["status"].split(":")[0] + ": " + short_failure(r)
    sd = lift_sd(r)
    sd = f"{sd:.0f}" if sd == sd else ""
    print(f"| {label(r)} | {w * 1e3:g} | {per} | {it} | {solves} | {err} | {sd} | {outcome} |")
