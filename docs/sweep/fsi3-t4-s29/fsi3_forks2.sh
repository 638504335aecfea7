#!/bin/bash
B=/work/val/s29/fsi-new/fsi
P=/work/val/s29/fsi3-dx01
fork() { name=$1; shift; [ -f fsi3-forks/$name/summary.json ] && return; $B run --fork-from $P --out fsi3-forks/$name --threads 1 --set run.end_time=4.5 --set run.output_interval=10 "$@" > fsi3-forks/$name.log 2>&1; echo "$name rc $?" >> fsi3_forks.done; }
fork iqn-ils-0.1ms --set coupling.scheme=iqn-ils --set coupling.omega=1.0 --set coupling.window=0.0001 &
fork omega1-0.25ms --set coupling.omega=1.0 --set coupling.window=0.00025
wait
fork omega0.5-0.25ms --set coupling.window=0.00025
