#!/bin/sh
# Regenerates the committed Green-Kubo DSMC results loaded by notebooks/dsmc_green_kubo.ipynb.
# Run from the repository root after `cargo build --release`. Each run is one
# `sonine dsmc green-kubo` (32 replicas x 1000 particles, 4000 collisions per particle each);
# a run that fails (for example no spectral plateau) leaves its one-line error in NAME.err.
set -u
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/dsmc_gk
mkdir -p $D
for a in 1.0 0.5 0.9 0.7 0.3 0.2 0.1; do
  for d in 3 2; do
    f=$D/gk_d${d}_a${a}
    if $B dsmc green-kubo --dim $d --alpha $a --particles 1000 --replicas 32 --time 4000 --seed 1 --quiet --json > $f.json 2> $f.err; then
      rm -f $f.err
    else
      rm -f $f.json
    fi
  done
done
