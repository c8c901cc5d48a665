#!/bin/sh
# Regenerates the committed DSMC results loaded by notebooks/dsmc.ipynb.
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
for d in 2 3; do
  for a in 0.7 0.8 0.9; do
    for nz in 4 7; do
      $B dsmc vibrated --dim $d --alpha $a --nz $nz --particles 4000 --replicas 4 --time 150 --burn-in 80 --seed 1 --json > $D/vib_d${d}_a${a}_nz${nz}.json
    done
  done
done
# grid check: the d = 2, alpha = 0.9, Nz = 7 run with dz and dt halved from the automatic values
$B dsmc vibrated --dim 2 --alpha 0.9 --nz 7 --particles 4000 --replicas 4 --time 150 --burn-in 80 --seed 1 --dz 0.00327 --dt 0.001175 --json > $D/vib_d2_a0.9_nz7_half_dz_dt.json
