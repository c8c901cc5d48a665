#!/bin/sh
# The vibrated-gas scan of notebooks/dsmc.ipynb (issue 18): d = 2, 3; alpha = 0.95, 0.9, 0.8, 0.7;
# Nz from 1 to the onset of the collapsed layer; thermal and sawtooth walls; the grid and step
# halved at one point per dimension. Each point writes its JSON and its command (the first line
# of index.txt per point) under notebooks/data/vibrated_scan/. Run from the repository root
# after `cargo build --release --bin sonine`. Every run uses 4 independent replicas of 2000
# particles (error bars from the jackknife over blocks of all replicas). CPU time per point is
# printed to stderr; the whole scan took about 30 CPU minutes on the development machine.
# Usage: make_vibrated_scan.sh [FILTER] runs only the points whose name contains FILTER.
set -e
B=${SONINE_BIN:-target/release/sonine}
D=notebooks/data/vibrated_scan
mkdir -p $D
COMMON="--particles 2000 --replicas 4 --time 100 --burn-in 60 --seed 1 --json --quiet"
run() {
  name=$1; shift
  case "$name" in *"${FILTER}"*) ;; *) return 0 ;; esac
  start=$(date +%s)
  RAYON_NUM_THREADS=1 nice -n 10 $B dsmc vibrated "$@" $COMMON > $D/$name.json
  echo "$name: $(( $(date +%s) - start )) s" >&2
  echo "$name sonine dsmc vibrated $* $COMMON" >> $D/index.txt
}
FILTER=${1:-}
[ -z "$FILTER" ] && : > $D/index.txt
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
for a in 0.9 0.8; do
  for nz in 2 4 7; do
    run d2_a${a}_nz${nz}_sawtooth --dim 2 --alpha $a --nz $nz --wall sawtooth
  done
  for nz in 2 4; do
    run d3_a${a}_nz${nz}_sawtooth --dim 3 --alpha $a --nz $nz --wall sawtooth
  done
done
# grid and step halved from the automatic values of the same point (read from its JSON)
half() {
  src=$D/$1.json; name=$1_half; shift
  dz=$(python3 -c "import json,sys; g=json.load(open('$src'))['grid']; print(g['dz']/2)")
  dt=$(python3 -c "import json,sys; g=json.load(open('$src'))['grid']; print(g['dt']/2)")
  run $name "$@" --dz $dz --dt $dt
}
half d2_a0.9_nz4_thermal --dim 2 --alpha 0.9 --nz 4 --wall thermal
half d3_a0.9_nz2_thermal --dim 3 --alpha 0.9 --nz 2 --wall thermal
