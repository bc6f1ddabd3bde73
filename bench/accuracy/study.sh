#!/usr/bin/env bash
# Runs the accuracy study in two lanes (2 cores), then combines the results (docs/accuracy.md).
# Usage:
#   bench/accuracy/study.sh BUILD_DIR OUT_DIR [--full] [--scans]
# Lane 1 runs the reference first (it settles and caches the bed), then the variants that reuse
# its settled bed (dt, skin, damping), cheapest first; lane 2 the variants that settle their own
# bed, most telling first, the costliest last. --scans adds the stability scans
# (docs/stability.md). Extra arguments for accuracy_study (e.g. --target 0.03 --cap 400) go in
# STUDY_ARGS.
set -uo pipefail
build=$1
out=$2
shift 2
full=""
scans=0
for a in "$@"; do
  case $a in
    --full) full=--full ;;
    --scans) scans=1 ;;
  esac
done
study="$build/bin/accuracy_study"
[[ -x "$study" ]] || study="$build/bench/accuracy/accuracy_study"
mkdir -p "$out"
run() {
  "$study" $full ${STUDY_ARGS:-} --out "$out" "$@" > "$out/log-$2.txt" 2>&1
  echo "$(date -u +%T) $2 rc=$?"
}
variants=$("$study" $full --list)
lane1=$(grep -E '^(dt-0.08|dt-0.04|damping|skin-)' <<< "$variants"; grep -E '^dt-0.01' <<< "$variants")
lane2=$(grep -E '^(poly|E-|seed-2)' <<< "$variants"; grep -E '^(box|seed-[^2])' <<< "$variants")
(
  run --variant reference
  for v in $lane1; do run --variant "$v"; done
  [[ $scans == 1 ]] && run --scan angle
) &
(
  for v in $lane2; do run --variant "$v"; done
  [[ $scans == 1 ]] && { run --scan dt-fail; run --scan soft; }
) &
wait
python3 "$(dirname "$0")/combine.py" "$out"
