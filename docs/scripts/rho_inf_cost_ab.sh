#!/bin/bash
# paired cost of FSI2 at D/10 with rho_inf 1 (default) and 0.5: forks of the default run from t = 14 s to 15 s, two fluid threads
# usage: rho_inf_cost_ab.sh FSI_BINARY PARENT_RUN OUT_DIR   (PARENT_RUN: the FSI2 default run with a checkpoint at t = 14 s)
B=$1; P=$2; D=$3; mkdir -p $D; cd $D
for i in 1 2; do
  for r in 1.0 0.5; do
    o=$D/cost-rho$r-$i; rm -rf $o
    $B run $P/case.toml --fork-from $P --out $o --threads 2 --set solid.rho_inf=$r --set run.end_time=15 --set run.output_interval=1 > $o.log 2>&1
    python3 -c "
import json; s=json.load(open('$o/summary.json')); t=s['timing']; c=s['coupling']
print('$r', $i, c['iterations_mean'], round(t['loop_s'],2), round(t['fluid_busy_s'],2), round(t['solid_busy_s'],2), round(t['transport_s'],2))" >> cost_ab.txt
  done
done
