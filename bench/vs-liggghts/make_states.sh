#!/usr/bin/env bash
# Makes (once) the start states of bench/vs-liggghts' regimes as LIGGGHTS/LAMMPS data files
# (SI, atom_style granular/sphere), so that every code of a regime starts from one state.
#
# A regime's state (regimes.tsv): chuteflow settles the bed (chuteflow_flow_bench settle), flows
# it at theta_deg for prior_tau tau from the tilt, and exports the final state; prior_tau 0 is
# the settled bed. Files: WORK/states/REGIME_nN_boxL.data (plus the .state it came from). An
# existing file is kept: delete it to remake it. On one free core the 8000-grain states take
# about 1 min (settle) + 3 min per 100 tau; the threads do not change the result.
#
# Usage: bench/vs-liggghts/make_states.sh [--build DIR] [--work DIR] [--particles N] [--box L]
#          [--threads T] REGIME...
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "${here}/../.." && pwd)
build="${CHUTEFLOW_BUILD:-${root}/build-bench}"
work="/tmp/chuteflow-vs-liggghts"
particles=8000
box=20
threads=2
regimes=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --box) box="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    -*) echo "make_states.sh: unknown option $1" >&2; exit 2 ;;
    *) regimes+=("$1"); shift ;;
  esac
done
bench="${build}/bin/chuteflow_flow_bench"
[[ -x "${bench}" ]] || { echo "make_states.sh: no ${bench} (build target chuteflow_flow_bench)" >&2; exit 1; }
states="${work}/states"
mkdir -p "${states}"
tag="n${particles}_box${box}"
settled="${states}/settled_${tag}.state"
steps_per_tau=3120  # dt = tau/3120 (dem::kLiggghtsComparisonStepsPerTau)

for regime in "${regimes[@]}"; do
  read -r theta prior < <(awk -v r="${regime}" '!/^#/ && $1 == r {print $2, $3}' "${here}/regimes.tsv")
  [[ -n "${theta:-}" ]] || { echo "make_states.sh: no regime ${regime} in regimes.tsv" >&2; exit 2; }
  data="${states}/${regime}_${tag}.data"
  [[ -s "${data}" ]] && continue
  if [[ ! -s "${settled}" ]]; then
    echo "settling the bed in chuteflow (${particles} particles, ${box} d x ${box} d)"
    "${bench}" settle --particles "${particles}" --box "${box}" --threads "${threads}" \
      --state "${settled}" > "${states}/settle_${tag}.log"
  fi
  if [[ ${prior} == 0 ]]; then
    "${bench}" export --state "${settled}" --data "${data}"
  else
    echo "making ${regime}: ${prior} tau at ${theta} deg from the settled bed ($(date -u +%T) UTC)"
    "${bench}" flow --state "${settled}" --theta "${theta}" --threads "${threads}" \
      --steps $((prior * steps_per_tau)) --state-out "${states}/${regime}_${tag}.state" \
      > "${states}/${regime}_${tag}.log"
    "${bench}" export --state "${states}/${regime}_${tag}.state" --data "${data}"
  fi
  echo "wrote ${data}"
done
