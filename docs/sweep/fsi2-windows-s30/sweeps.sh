#!/bin/bash
# Session 30: FSI2 coupling over window sizes from the developed Δx 0.01 state at t = 14 s.
P=/work/val/s30/parent-fsi2
F=/work/val/s30/bin/fsi
common="$P/case.toml --from $P --threads 1 --set run.end_time=15.2 --reference $P --baseline $P"
W=coupling.window=0.00025,0.0005,0.001,0.002,0.004
case "$1" in
A) $F sweep $common --out /work/val/s30/sweepA --grid coupling.scheme=aitken,constant --grid $W ;;
B) $F sweep $common --out /work/val/s30/sweepB --grid coupling.scheme=constant --grid coupling.omega=0.5 --grid $W
   $F sweep $common --out /work/val/s30/sweepB --grid coupling.scheme=explicit --grid $W ;;
esac
