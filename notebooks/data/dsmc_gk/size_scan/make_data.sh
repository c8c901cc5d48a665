#!/bin/sh
# Replica-size scan of the Green-Kubo equal-time correlations and coefficients at weak and
# moderate dissipation (issue 16; docs/dsmc.md, "Pair correlations at weak dissipation").
# Run from the repository root after `cargo build --release`. Two parts:
#   scan:  d = 2, 3; 64 replicas x 4000 collisions per particle; n = 250, 1000, 4000
#          (d = 2 alpha = 0.5, 0.8 at n = 250, 4000 only); about 40 s per n = 4000 run on 2 cores
#   deep:  d = 2, alpha = 0.7 and 1; 512 replicas x 4000; n = 250, 1000, 4000 (about 15 min)
# Files: scan_dD_aA_nN.json, deep_dD_aA_nN.json (the JSON of `sonine dsmc green-kubo`).
set -u
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/dsmc_gk/size_scan
run() { # name d alpha n replicas
  f=$D/$1
  [ -s $f.json ] && return
  $B dsmc green-kubo --dim $2 --alpha $3 --particles $4 --replicas $5 --time 4000 --seed 1 --quiet --json > $f.json
}
for d in 2 3; do
  for a in 0.7 1.0 0.9; do
    for n in 250 1000 4000; do run scan_d${d}_a${a}_n${n} $d $a $n 64; done
  done
done
for a in 0.8 0.5; do
  for n in 250 4000; do run scan_d2_a${a}_n${n} 2 $a $n 64; done
done
for a in 0.7 1.0; do
  for n in 250 1000 4000; do run deep_d2_a${a}_n${n} 2 $a $n 512; done
done
