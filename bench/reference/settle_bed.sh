#!/usr/bin/env bash
# Settles a chute bed in LIGGGHTS 3.8 and writes it as a data file for LIGGGHTS, LAMMPS and
# chuteflow: make_scene.py initial -> liggghts settle.in (vertical gravity) -> make_scene.py
# from-dump. Intermediate files go beside OUT.
# Usage: bench/reference/settle_bed.sh PARTICLES BOX SETTLE_TAU OUT [SEED]
set -euo pipefail
reference=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
particles=$1 box=$2 settle_tau=$3 out=$4 seed=${5:-1}
stem="${out%.data}"
python3 "${reference}/make_scene.py" initial --n "${particles}" --lx "${box}" --lz "${box}" --seed "${seed}" \
  --out "${stem}.initial.data"
liggghts -echo none -log "${stem}.settle.log" -var scene_dir "${reference}/liggghts" \
  -var data "${stem}.initial.data" -var px 1 -var settle_tau "${settle_tau}" \
  -var out "${stem}.settle.dump" -in "${reference}/liggghts/settle.in" > /dev/null
python3 "${reference}/make_scene.py" from-dump --dump "${stem}.settle.dump" --out "${out}"
