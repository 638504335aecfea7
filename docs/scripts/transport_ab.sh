#!/bin/bash
# Alternating A/B forks of a developed coupled run, for the transport cost (docs/fsi.md,
# "Transport cost"): transport_ab.sh PARENT_RUN OLD_FSI NEW_FSI PAIRS OUT_DIR
# Each fork runs from PARENT_RUN's checkpoint to t = 15 s with two fluid threads; one JSON line
# per run (loop, participants' busy times, transport, requests) is appended to OUT_DIR/ab.jsonl.
set -eu
parent=$1; old=$2; new=$3; pairs=$4; out=$5
mkdir -p "$out"
for i in $(seq 1 "$pairs"); do
  for v in old new; do
    exe=$old; [ "$v" = new ] && exe=$new
    d=$out/fork-$v-$i
    rm -rf "$d"
    "$exe" run --fork-from "$parent" --out "$d" --set run.end_time=15 \
      --set run.output_interval=1 --threads 2 > "$d.log" 2>&1
    python3 - "$d" "$v" "$i" >> "$out/ab.jsonl" <<'PY'
import json, sys
d, v, i = sys.argv[1:]
s = json.load(open(d + '/summary.json'))
t = s['timing']
print(json.dumps(dict(v=v, i=int(i), loop=t['loop_s'], fluid=t['fluid_busy_s'],
                      solid=t['solid_busy_s'], transport=t['transport_s'], calls=t['calls'],
                      share=t['transport_s'] / t['loop_s'],
                      per_call_us=1e6 * t['transport_s'] / t['calls'],
                      its=s['coupling']['iterations_mean'])))
PY
  done
done
