#!/bin/bash
# Session 31: FSI3 coupling over window sizes from the developed dx 0.01 state at t = 4 s.
# Parent: fsi run cases/fsi3.toml --out $P --threads 1 --set run.end_time=4.01 --set run.output_interval=1
P=/work/val/s31/parent-fsi3
F=/work/val/s31/bin/fsi
S=/work/val/s31
common="$P/case.toml --from $P --threads 1 --set run.end_time=4.5 --set run.output_interval=10"
W=coupling.window=0.0005,0.001,0.002,0.004
case "$1" in
A) $F sweep $common --out $S/sweep3A --grid coupling.scheme=aitken --grid $W
   $F sweep $common --out $S/sweep3A --grid coupling.scheme=explicit --grid $W ;;
B) $F sweep $common --out $S/sweep3B --grid coupling.scheme=constant --grid coupling.omega=0.5 --grid $W ;;
C) $F sweep $common --out $S/sweep3C --grid coupling.scheme=constant --grid coupling.omega=1.0 --grid $W ;;
# The explicit 0.5 ms point continued to 5.5 s (a copy; it restarts from its only checkpoint, t = 4 s):
D) cp -r $S/sweep3A/points/scheme-explicit_window-0.0005 $S/explicit05-long
   $F run --resume $S/explicit05-long --threads 1 --set run.end_time=5.5 ;;
# Aitken at 2 and 4 ms with the plate cut into 0.5 ms steps (binary of the next commit, which
# makes solid.time_step forkable), the two side by side:
E) for w in 0.002 0.004; do
     $S/bin2/fsi run --fork-from $P $P/case.toml --out $S/substep-aitken-$w --threads 1 --set run.end_time=4.5 \
       --set run.output_interval=10 --set coupling.window=$w --set solid.time_step=0.0005 &
   done; wait ;;
esac
