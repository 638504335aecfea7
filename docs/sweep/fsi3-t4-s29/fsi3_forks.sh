#!/bin/bash
# FSI3 at dx 0.01 from its developed state at t = 4 s: Aitken omega_init 1.0 against the case's 0.5 (session 29).
while pgrep -f "fsi3-dx01 --threads" > /dev/null; do sleep 10; done
B=/work/val/s29/fsi-new/fsi
P=/work/val/s29/fsi3-dx01
fork() { name=$1; shift; [ -f fsi3-forks/$name/summary.json ] && return; $B run --fork-from $P --out fsi3-forks/$name --threads 1 --set run.end_time=4.5 --set run.output_interval=10 "$@" > fsi3-forks/$name.log 2>&1; echo "$name rc $?" >> fsi3_forks.done; }
mkdir -p fsi3-forks
fork omega1-0.5ms --set coupling.omega=1.0 &
fork omega1-0.1ms --set coupling.omega=1.0 --set coupling.window=0.0001
wait
fork omega0.5-0.1ms --set coupling.window=0.0001
