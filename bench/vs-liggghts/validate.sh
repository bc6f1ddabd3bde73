#!/usr/bin/env bash
# Physics cross-check of chuteflow against LIGGGHTS 3.8 and LAMMPS: steady chute flow, the same
# scene in each code, compared in bulk solids fraction, surface velocity and kinetic energy per
# particle (observe.py; see docs/validation.md).
#
# Scene (smaller than the paper's so that it reaches steady state within the session): by
# default a 10 d x 10 d periodic base of 2 d spheres and 1000 spheres of 0.95-1.05 d (a settled
# layer ~10 d thick), the paper's contact law, dt = tau/3120, theta. For each seed a bed is
# settled, then each code flows for `duration` tau with a particle snapshot every tau.
#   --beds liggghts (default): LIGGGHTS settles the seed's bed (make_scene.py) for LIGGGHTS and
#     LAMMPS; chuteflow settles its own with the same N and seed.
#   --beds chuteflow: chuteflow settles the seed's bed once and every code starts from it (the
#     references from its data file, with zero tangential history).
# Several seeds make an ensemble: observe.py then reports each code's mean over the runs with
# the error from their spread. --label names chuteflow's runs (to compare engine versions:
# --chuteflow-bench another build's chuteflow_flow_bench --label chuteflow-old).
#
# Usage: bench/vs-liggghts/validate.sh [--build DIR] [--work DIR] [--theta DEG] [--box L]
#          [--particles N] [--duration T] [--steady-from T] [--blocks B] [--seeds "1 2 3"]
#          [--beds liggghts|chuteflow] [--codes "liggghts lammps chuteflow"]
#          [--chuteflow-bench PATH] [--label NAME] [--no-observe]
# Long: run it under `nice -n 10` on a shared host.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "${here}/../.." && pwd)
reference="${root}/bench/reference"
build="${CHUTEFLOW_BUILD:-${root}/build-bench}"
work="/tmp/chuteflow-validate"
theta=24
box=10
particles=1000
duration=300
steady_from=150
blocks=5
settle_tau=25
seeds=1
beds=liggghts
codes="liggghts lammps chuteflow"
bench=""
label=chuteflow
observe=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --theta) theta="$2"; shift 2 ;;
    --box) box="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --steady-from) steady_from="$2"; shift 2 ;;
    --blocks) blocks="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --beds) beds="$2"; shift 2 ;;
    --codes) codes="$2"; shift 2 ;;
    --chuteflow-bench) bench="$2"; shift 2 ;;
    --label) label="$2"; shift 2 ;;
    --no-observe) observe=0; shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "validate.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "${bench}" ]] || bench="${build}/bin/chuteflow_flow_bench"
[[ ${beds} == liggghts || ${beds} == chuteflow ]] || { echo "validate.sh: --beds liggghts|chuteflow" >&2; exit 2; }
mkdir -p "${work}"
steps=$(awk -v t="${duration}" 'BEGIN{printf "%d", t * 3120 + 0.5}')

need_bench() {
  [[ -x "${bench}" ]] || { echo "validate.sh: no ${bench} (build target chuteflow_flow_bench)" >&2; exit 2; }
}

dumps=()
for seed in ${seeds}; do
  tag="n${particles}_box${box}"
  [[ ${seed} == 1 ]] || tag="${tag}_seed${seed}"  # seed 1 keeps the single-run file names
  # The seed's beds: `data` for the references, `state` for chuteflow.
  if [[ ${beds} == chuteflow ]]; then
    tag="${tag}_cfbed"
    state="${work}/chuteflow_${tag}.state"
    data="${work}/chuteflow_settled_${tag}.data"
    if [[ ! -s "${data}" ]]; then
      need_bench
      echo "seed ${seed}: chuteflow settles the shared bed"
      "${bench}" settle --particles "${particles}" --box "${box}" --seed "${seed}" \
        --state "${state}" --liggghts-data "${data}"
    fi
  else
    state="${work}/chuteflow_${tag}.state"
    data="${work}/settled_${tag}.data"
  fi
  for code in ${codes}; do
    name=${code}; [[ ${code} == chuteflow ]] && name=${label}
    dump="${work}/${name}_${tag}_theta${theta}.dump"
    if [[ -e "${dump}.done" ]]; then dumps+=("${name}=${dump}"); continue; fi
    case "${code}" in
      liggghts|lammps)
        if [[ ! -s "${data}" ]]; then
          "${reference}/settle_bed.sh" "${particles}" "${box}" "${settle_tau}" "${data}" "${seed}"
        fi
        binary=liggghts; [[ ${code} == lammps ]] && binary=lmp
        echo "seed ${seed}: ${code} ${duration} tau at ${theta} deg (${steps} steps)"
        "${binary}" -echo none -log "${work}/${code}_${tag}_theta${theta}.log" \
          -var scene_dir "${reference}/${code}" -var data "${data}" -var px 1 -var theta "${theta}" \
          -var nsteps "${steps}" -var dump_every 3120 -var dump "${dump}" \
          -in "${reference}/${code}/flow.in" > /dev/null ;;
      chuteflow)
        need_bench
        if [[ ! -s "${state}" ]]; then
          echo "seed ${seed}: chuteflow settles its bed"
          "${bench}" settle --particles "${particles}" --box "${box}" --seed "${seed}" \
            --state "${state}" --liggghts-data "${work}/chuteflow_settled_${tag}.data"
        fi
        echo "seed ${seed}: ${name} ${duration} tau at ${theta} deg"
        "${bench}" flow --state "${state}" --theta "${theta}" --steps "${steps}" \
          --dump-every 3120 --dump "${dump}" --threads 1 ;;
      *) echo "validate.sh: unknown code ${code}" >&2; exit 2 ;;
    esac
    touch "${dump}.done"
    dumps+=("${name}=${dump}")
  done
done

if [[ ${observe} == 1 ]]; then
  python3 "${here}/observe.py" --steady-from "${steady_from}" --blocks "${blocks}" "${dumps[@]}"
fi
