#!/bin/sh
# Regenerates the committed HCS results loaded by notebooks/dsmc.ipynb.
# Run from the repository root after `cargo build --release`; takes ~20 CPU minutes.
set -e
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/dsmc
mkdir -p $D
for d in 2 3; do
  for a in 0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9 1.0; do
    $B dsmc hcs --dim $d --alpha $a --particles 200000 --collisions 400 --burn-in 50 --seed 1 --json > $D/hcs_d${d}_a${a}.json
  done
done
# The vibrated-gas runs of the notebook are the scan of notebooks/data/make_vibrated_scan.sh
# (notebooks/data/vibrated_scan/, each point with its command).
