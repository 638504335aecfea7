#!/usr/bin/env bash
# Validation runs of the fluid alone (CFD1–3), two chains of one thread each, results in
# $OUT/<case>_dx<dx>/ (summary.json, probes.csv, log.txt). Usage:
#   cargo build --release -p fluid-sph && OUT=/tmp/val bash fluid-sph/docs/run_validation.sh
# The acoustic Courant number is set to 0.6 (the kick-drift-kick limit used by SPHinXsys; the
# case files' default 0.25 is conservative).
set -u
BIN=${BIN:-target/release/fluid-sph}
OUT=${OUT:-/tmp/val}
mkdir -p "$OUT"
run() { # case dx end_time
  local name="$1_dx$2"
  rm -rf "$OUT/$name"
  /usr/bin/time -v "$BIN" run "cases/$1.toml" --out "$OUT/$name" --threads 1 --no-vtk --quiet \
    --set fluid.dx="$2" --set fluid.cfl=0.6 --set run.end_time="$3" \
    > "$OUT/$name.stdout" 2> "$OUT/$name.stderr"
  echo "$(date -u +%FT%TZ) $name rc=$?" >> "$OUT/progress.txt"
}
( run cfd1 0.01 10; run cfd3 0.01 10; run cfd2 0.005 10 ) &
( run cfd2 0.01 10; run cfd1 0.005 10; run cfd3 0.005 6 ) &
wait
