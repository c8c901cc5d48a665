#!/bin/sh
# The vibrated-gas scan of notebooks/dsmc.ipynb (issue 18). Run from the repository root after
# `cargo build --release --bin sonine`; each point writes notebooks/data/vibrated_scan/NAME.json
# and its command line to index.txt there. Points whose JSON exists are kept (delete a file to
# rerun it; SCAN_FORCE=1 reruns everything). Every point: 4 independent replicas of 2000
# particles, 100 time units after 60 of burn-in, the automatic grid (cells of l/4, collision
# probability 0.1 per step) unless dz and dt are given; one thread, nice.
# Covered: 40 distinct (d, alpha, Nz, wall) points and 2 resolution repeats:
#   d = 2 thermal: alpha 0.95, 0.9, 0.8, 0.7 x Nz 1, 2, 4, 7
#   d = 3 thermal: alpha 0.95, 0.9, 0.8, 0.7 x Nz 1, 2, 4, 7 (Nz = 7: the collapsed layer)
#   sawtooth: d = 2 alpha 0.9, 0.8 Nz 4, 7 and alpha 0.7 Nz 4; d = 3 alpha 0.9 Nz 2, 4 and
#   alpha 0.8 Nz 2
#   grid and step halved: d = 2 alpha 0.9 Nz 4; d = 3 alpha 0.9 Nz 2
# Each point's wall time is printed on stderr (the costs are in docs/dsmc.md); the whole scan
# is about half an hour of one core, the d = 3 Nz = 7 points the dearest.
set -e
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/vibrated_scan
mkdir -p $D
touch $D/index.txt
COMMON="--particles 2000 --replicas 4 --time 100 --burn-in 60 --seed 1 --json --quiet"
run() {
  name=$1; shift
  if [ -s $D/$name.json ] && [ -z "$SCAN_FORCE" ]; then return 0; fi
  start=$(date +%s)
  RAYON_NUM_THREADS=1 nice -n 10 $B dsmc vibrated "$@" $COMMON > $D/$name.json.tmp
  mv $D/$name.json.tmp $D/$name.json
  echo "$name: $(( $(date +%s) - start )) s wall" >&2
  grep -v "^$name " $D/index.txt > $D/index.tmp || true
  echo "$name sonine dsmc vibrated $* $COMMON" >> $D/index.tmp
  sort $D/index.tmp > $D/index.txt && rm $D/index.tmp
}
for a in 0.95 0.9 0.8 0.7; do
  for nz in 1 2 4 7; do
    run d2_a${a}_nz${nz}_thermal --dim 2 --alpha $a --nz $nz --wall thermal
  done
done
for a in 0.95 0.9 0.8 0.7; do
  for nz in 1 2 4; do
    run d3_a${a}_nz${nz}_thermal --dim 3 --alpha $a --nz $nz --wall thermal
  done
done
# d = 3 at Nz = 7: the collapsed layer (Kn at the minimum far above the Navier-Stokes threshold,
# flagged by the verdict)
for a in 0.95 0.9 0.8 0.7; do
  run d3_a${a}_nz7_thermal --dim 3 --alpha $a --nz 7 --wall thermal
done
run d2_a0.9_nz4_sawtooth --dim 2 --alpha 0.9 --nz 4 --wall sawtooth
run d2_a0.9_nz7_sawtooth --dim 2 --alpha 0.9 --nz 7 --wall sawtooth
run d2_a0.8_nz4_sawtooth --dim 2 --alpha 0.8 --nz 4 --wall sawtooth
run d2_a0.8_nz7_sawtooth --dim 2 --alpha 0.8 --nz 7 --wall sawtooth
run d3_a0.9_nz2_sawtooth --dim 3 --alpha 0.9 --nz 2 --wall sawtooth
run d2_a0.7_nz4_sawtooth --dim 2 --alpha 0.7 --nz 4 --wall sawtooth
run d3_a0.9_nz4_sawtooth --dim 3 --alpha 0.9 --nz 4 --wall sawtooth
run d3_a0.8_nz2_sawtooth --dim 3 --alpha 0.8 --nz 2 --wall sawtooth
# grid and step halved from the automatic values of the same point (read from its JSON)
half() {
  src=$D/$1.json; name=$1_half; shift
  dz=$(python3 -c "import json; print(json.load(open('$src'))['grid']['dz'] / 2)")
  dt=$(python3 -c "import json; print(json.load(open('$src'))['grid']['dt'] / 2)")
  run $name "$@" --dz $dz --dt $dt
}
half d3_a0.9_nz2_thermal --dim 3 --alpha 0.9 --nz 2 --wall thermal
half d2_a0.9_nz4_thermal --dim 2 --alpha 0.9 --nz 4 --wall thermal
