#!/bin/sh
# Regenerates the committed DSMC linear-response results (issue 29; docs/dsmc.md "DSMC linear response").
# Run from the repository root after `cargo build --release`. Each run is one
# `sonine dsmc response` (REPLICAS replicas x 2000 particles from a pool of 100000, eps = 0.05,
# default window), THREADS threads (default 1); the wall time is in NAME.log. A run that fails
# leaves its one-line error in NAME.err. At d = 3, alpha = 0.1 and d = 2, alpha = 0.3 the pool's
# fastest particles (|c| up to 6) make eps = 0.05 fold velocity space: those points were run with
#   AMPLITUDE=0.035 POINTS="3:0.1 2:0.3" sh notebooks/data/dsmc_response/make_data.sh
#   sh notebooks/data/dsmc_response/make_data.sh                      # 1024 replicas, this directory
#   REPLICAS=4096 OUT=notebooks/data/dsmc_response/r4096 POINTS="2:0.7 3:0.5" sh notebooks/data/dsmc_response/make_data.sh
#   SCAN=1 sh notebooks/data/dsmc_response/make_data.sh               # cost scan: n x R at fixed cost, d = 3, alpha = 0.5
set -u
B=${SONINE_BIN:-target/release/sonine}
R=${REPLICAS:-1024}
A=${AMPLITUDE:-0.05}
D=${OUT:-notebooks/data/dsmc_response}
P=${POINTS:-"3:1.0 3:0.9 3:0.7 3:0.5 3:0.3 3:0.2 3:0.1 2:1.0 2:0.9 2:0.7 2:0.5 2:0.3 2:0.2 2:0.1"}
mkdir -p $D
run() { # file, args...
  f=$1; shift
  if RAYON_NUM_THREADS=${THREADS:-1} $B dsmc response "$@" --seed 1 --json > $f.json 2> $f.log; then
    rm -f $f.err
  else
    mv $f.log $f.err
    rm -f $f.json
  fi
}
if [ "${SCAN:-0}" = 1 ]; then
  mkdir -p $D/scan
  for nr in 1000:2048 4000:512 2000:256; do
    n=${nr%:*}; r=${nr#*:}
    run $D/scan/resp_d3_a0.5_n${n}_r${r} --dim 3 --alpha 0.5 --particles $n --replicas $r --no-default-reference
  done
  # finite size at fixed pool epochs: n = 8000 x 1024 and n = 500 x 8192 from a pool of 400000
  for nr in 8000:1024 500:8192; do
    n=${nr%:*}; r=${nr#*:}
    run $D/scan/resp_d3_a0.5_n${n}_r${r} --dim 3 --alpha 0.5 --particles $n --replicas $r --pool 400000 --no-default-reference
  done
  exit 0
fi
for p in $P; do
  d=${p%:*}; a=${p#*:}
  run $D/resp_d${d}_a${a} --dim $d --alpha $a --particles 2000 --replicas $R --amplitude $A
done
