#!/usr/bin/env bash
# The study's second round (docs/accuracy.md): the base-size axis (10d..30d at h ~ 10d, 10
# particles per d^2), three realisations (--seed) of the reference and of the variants whose z
# was marginal, the stability scans (docs/stability.md), and the first round's cheap variants
# again on the current engine, each niced, at most two at a time (2 cores). Usage:
#   bench/accuracy/base_and_repeats.sh BUILD_DIR OUT_DIR
#   cp bench/accuracy/results/<first-round files not rerun>.json OUT_DIR
#   python3 bench/accuracy/combine.py OUT_DIR
# The order: the 30d base first (the longest: it holds one lane for most of the run, so the other
# runs the list in order), each seed's reference before the dt, skin and damping variants that
# start from its cached bed (OUT_DIR/reference-bed[-sN].bin).
set -uo pipefail
build=$1
out=$2
study="$build/bin/accuracy_study"
mkdir -p "$out"
jobs=(
  "--variant box-30.0"
  "--variant reference" "--variant reference --seed 2" "--variant reference --seed 3"
  "--variant E-3000000.0 --seed 2" "--variant E-3000000.0 --seed 3"
  "--variant dt-0.04 --seed 2" "--variant dt-0.04 --seed 3"
  "--scan dt-fail" "--scan angle" "--scan soft"
  "--variant box-16.0" "--variant box-20.0" "--variant box-10.0 --seed 2"
  "--variant box-16.0 --seed 2" "--variant box-16.0 --seed 3" "--variant box-10.0 --seed 3"
  "--variant dt-0.08" "--variant poly-0" "--variant skin-1.0" "--variant skin-0.2"
  "--variant damping-liggghts" "--variant box-8.0" "--variant dt-0.01"
  "--variant box-20.0 --seed 2" "--variant box-20.0 --seed 3"
)
lanes=2
for job in "${jobs[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$lanes" ]; do wait -n; done
  name=${job// /_}
  (
    # shellcheck disable=SC2086  # job holds the words of one command line
    nice -n 10 "$study" --target 0.03 --cap 400 --out "$out" $job > "$out/log-$name.txt" 2>&1
    echo "$(date -u +%T) $job rc=$?"
  ) &
done
wait
