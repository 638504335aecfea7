#!/bin/bash
# per-cycle rows of every session-19 fork: run,dx,change,start,end,uy_mean_mm,uy_amp_mm,f_hz,drag_mean_raw_n
cd /work/main
out=docs/results/fsi2_forks_session19.csv
mkdir -p docs/results
echo "run,dx,parent,change,cycle_start_s,cycle_end_s,uy_mean_mm,uy_amp_mm,freq_hz,drag_cycle_mean_n" > $out
row() { # name dx parent change probes t0
  python3 docs/scripts/cycles.py $5 $6 | awk -v n="$1" -v d="$2" -v p="$3" -v c="$4" 'NF==6 && $1+0>0 {printf "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n",n,d,p,c,$1,$2,$3,$4,$5,$6}' >> $out
}
row parent-d20-mw 0.005 - "none (the parent run from rest)" /work/val/s18/fsi2-d20-mw/probes.csv 12
for r in d20-morris:viscous_form=morris d20-c30:sound_speed=30 d20-delta02:density_diffusion=0.2 d20-w05:coupling.window=0.0005 d20-tangential:shifting_at_walls=tangential d20-cfl025:cfl=0.25 d20-rhoinf05:solid.rho_inf=0.5; do
  n=${r%%:*}; c=${r#*:}; [ -f /work/val/s19/$n/probes.csv ] && row $n 0.005 fsi2-d20-mw@14s "$c" /work/val/s19/$n/probes.csv 14
done
row parent-d10 0.01 - "none (the parent run from rest)" /work/val/s17/parent/probes.csv 12
for r in d10-base:none d10-c30:sound_speed=30 d10-rhoinf05:solid.rho_inf=0.5; do
  n=${r%%:*}; c=${r#*:}; row $n 0.01 fsi2-default-d10@14s "$c" /work/val/s19/$n/probes.csv 14
done
wc -l $out
