#!/bin/sh
# Regenerates the committed DSMC linear-response results (issue 29; README "DSMC linear response").
# Run from the repository root after `cargo build --release`. Each run is one
# `sonine dsmc response` (1024 replicas x 2000 particles from a pool of 100000, eps = 0.05,
# default window), one thread; the wall time is in NAME.log. A run that fails leaves its
# one-line error in NAME.err.
set -u
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/dsmc_response
mkdir -p $D
for d in 3 2; do
  for a in 1.0 0.9 0.7 0.5 0.3 0.2 0.1; do
    f=$D/resp_d${d}_a${a}
    if RAYON_NUM_THREADS=${THREADS:-1} $B dsmc response --dim $d --alpha $a --particles 2000 --replicas 1024 --seed 1 --json > $f.json 2> $f.log; then
      rm -f $f.err
    else
      mv $f.log $f.err
      rm -f $f.json
    fi
  done
done
