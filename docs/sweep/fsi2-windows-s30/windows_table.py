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
        it, solves, err = "", "", ""
        outcome = r["status"].split(":")[0] + ": " + r["diagnosis"][:160]
    print(f"| {label(r)} | {w * 1e3:g} | {per} | {it} | {solves} | {err} | {lift_sd(r):.0f} | {outcome} |")
