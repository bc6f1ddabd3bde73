#!/usr/bin/env bash
# chuteflow against LIGGGHTS 3.8 (and LAMMPS) on the paper's chute scene, in one invocation,
# regime by regime.
#
# The scene: 8000 spheres (diameters uniform in 0.95-1.05 d, rho = 2500 kg/m^3, d = 1 mm) on a
# 20 d x 20 d periodic base of fixed 2 d spheres (square lattice), Hertz-Mindlin with history,
# E = 1e7 Pa, nu = 0.3, e_n = 0.5 (LIGGGHTS damping law), mu = 0.5, dt = tau/3120, skin 0.5 d.
# Regimes (regimes.tsv): early (the settled bed tilted to 26 deg: grains barely move, lists
# live long), steady26 (after 200 tau at 26 deg), rapid34 and rapid38 (after 100 tau at 34 and
# 38 deg: dilute, fast, rebuilding every few tens of steps). Each regime's state is a chuteflow
# state written as a LIGGGHTS/LAMMPS data file, made once and cached by make_states.sh (the
# command is printed), and EVERY code starts from that file: the same positions, velocities and
# spins, no contact history. Each code runs the same number of steps at the regime's theta,
# timed over the step loop only; runs alternate between the codes
# (repeats x regimes x [1, 2 processes] x [chuteflow, LIGGGHTS, LAMMPS]) so that load swings
# hit all.
#
# Per run it records: particle-steps/s (flowing particles x steps / loop seconds), neighbour
# list rebuilds, peak RSS of the largest process and the user + system CPU seconds of the whole
# process tree (GNU time), host steal (delta of /proc/stat's steal column over the run as a %
# of all CPU time elapsed) and the 1-minute load average at the start. On a host shared with
# other work the wall-clock loop time measures the CPU share as much as the code; the CPU
# seconds of a one-thread run (setup included) do not, so the summary gives particle-steps per
# CPU-second beside it. Where the time goes: the reference codes' own timing breakdown, and for
# chuteflow (which has no timers in its loop) with --profile one more, untimed run per regime
# under `perf record` (phases.py).
# The last lines are `speedup_vs_liggghts[REGIME]: X`, chuteflow / LIGGGHTS median
# particle-steps per CPU-second on one thread / one rank.
# One-process runs are pinned (taskset): every code of a repeat on the same core, the core
# taking turns between repeats. The cores of a VM need not be equal: on the 2-core AMD VM of
# 2026-12-21 one ran chuteflow 33 % and LIGGGHTS 8 % slower than the other, and unpinned runs
# landed on either, so a pair of runs could compare two cores instead of two codes.
# Larger scenes show the cost's growth with N: --particles 16000 (a 40 d layer on the same base)
# or --particles 36000 --box 30 (early regime: their settled beds only).
#
# Usage: bench/vs-liggghts/run.sh [--regimes early|all|steady26,rapid38,...] [--build DIR]
#          [--work DIR] [--steps N] [--theta DEG] [--repeats R] [--particles N] [--box L]
#          [--no-lammps] [--procs "1 2"] [--no-pin] [--profile]
# (--theta sets the early regime's inclination; --procs "1" or "2" runs one process count
# only; results go to WORK/results_procs<P>.tsv.)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "${here}/../.." && pwd)
reference="${root}/bench/reference"

build="${CHUTEFLOW_BUILD:-${root}/build-bench}"
work="/tmp/chuteflow-vs-liggghts"
steps=9360
theta=26
repeats=3
particles=8000
box=20
settle_tau=25
with_lammps=1
pin=1
profile=0
regimes_arg=early
procs_list=(1 2)
while [[ $# -gt 0 ]]; do
  case "$1" in
    --regimes) regimes_arg="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --theta) theta="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --box) box="$2"; shift 2 ;;
    --settle-tau) settle_tau="$2"; shift 2 ;;
    --no-lammps) with_lammps=0; shift ;;
    --no-pin) pin=0; shift ;;
    --profile) profile=1; shift ;;
    --procs) read -r -a procs_list <<< "$2"; shift 2 ;;
    -h|--help) sed -n '2,42p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

known_regimes=$(awk '!/^#/ && NF {print $1}' "${here}/regimes.tsv" | paste -sd, -)
[[ ${regimes_arg} == all ]] && regimes_arg=${known_regimes}
IFS=, read -r -a regimes <<< "${regimes_arg}"
for regime in "${regimes[@]}"; do
  [[ ",${known_regimes}," == *",${regime},"* ]] || {
    echo "run.sh: unknown regime '${regime}' (regimes.tsv has ${known_regimes}, or give all)" >&2; exit 2; }
done
regime_theta() {  # REGIME: the timed run's inclination (--theta for early)
  if [[ $1 == early ]]; then echo "${theta}"; return; fi
  awk -v r="$1" '!/^#/ && $1 == r {print $2}' "${here}/regimes.tsv"
}

mkdir -p "${work}"
results="${work}/results_procs$(IFS=_; echo "${procs_list[*]}").tsv"
chuteflow_bench="${build}/bin/chuteflow_flow_bench"
# The host's cores (nproc alone would count OMP_NUM_THREADS, which chuteflow_run sets).
host_cores=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
mpirun_flags=(-np 2 --bind-to none)
[[ $(id -u) -eq 0 ]] && mpirun_flags+=(--allow-run-as-root)

# steal and total CPU jiffies of the whole host, from the aggregate line of /proc/stat
cpu_jiffies() { awk '/^cpu /{print $9, $2+$3+$4+$5+$6+$7+$8+$9; exit}' /proc/stat; }

# The core a one-process run of repeat r is pinned to ("all": not pinned).
run_core() {  # PROCS
  if [[ ${pin} -eq 1 && $1 -eq 1 ]]; then echo $(( (r - 1) % host_cores )); else echo all; fi
}

# timed_run CODE PROCS LOG CMD... : runs CMD (pinned to run_core), appends one row to results
timed_run() {
  local code=$1 procs=$2 log=$3; shift 3
  local core
  core=$(run_core "${procs}")
  [[ ${core} == all ]] || set -- taskset -c "${core}" "$@"
  local load steal0 total0 steal1 total1
  load=$(cut -d' ' -f1 /proc/loadavg)
  read -r steal0 total0 < <(cpu_jiffies)
  /usr/bin/time -f "%M %U %S" -o "${log}.rss" "$@" > "${log}" 2>&1 || {
    echo "run.sh: ${code} (${procs} proc) failed, see ${log}" >&2; tail -5 "${log}" >&2; return 1; }
  read -r steal1 total1 < <(cpu_jiffies)
  local loop rebuilds phases
  if [[ ${code} == chuteflow ]]; then
    loop=$(awk '/^loop_seconds:/{print $2}' "${log}")
    rebuilds=$(awk '/^neighbor_rebuilds:/{print $2}' "${log}")
    phases=-
  else
    loop=$(awk '/^Loop time of/{print $4}' "${log}" | tail -1)
    rebuilds=$(awk '/^Neighbor list builds =/{print $5}' "${log}" | tail -1)
    phases=$(python3 "${here}/phases.py" "${code}" "${log}" | sed 's/^phases: //')
  fi
  local steal_pct
  steal_pct=$(awk -v s=$((steal1 - steal0)) -v t=$((total1 - total0)) 'BEGIN{printf "%.1f", (t > 0 ? 100 * s / t : 0)}')
  local rss cpu
  read -r rss cpu < <(awk 'END{print $1, $2 + $3}' "${log}.rss")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${regime}" "${code}" "${procs}" \
    "${loop}" "$(awk -v n="${particles}" -v s="${steps}" -v l="${loop}" 'BEGIN{printf "%.0f", n * s / l}')" \
    "${rss}" "${cpu}" "${steal_pct}" "${load}" "${core}" "${rebuilds}" "${steps}" "${phases}" >> "${results}"
  tail -1 "${results}" | awk -F'\t' '{printf "  %-9s %-9s %s proc: %9.0f particle-steps/s  loop %6.2f s  CPU %6.2f s  peak RSS %6.1f MB  rebuilds %s  steal %4s %%  load %s  core %s\n", $1, $2, $3, $5, $4, $7, $6/1024, $11, $8, $9, $10}'
}

# --- the start states, shared by every code -------------------------------------------------
tag="n${particles}_box${box}"
have_chuteflow=0
[[ -x "${chuteflow_bench}" ]] && have_chuteflow=1
state_data() { echo "${work}/states/$1_${tag}.data"; }
for regime in "${regimes[@]}"; do
  data=$(state_data "${regime}")
  [[ -s "${data}" ]] && continue
  if [[ ${have_chuteflow} -eq 1 ]]; then
    echo "making the ${regime} state (once): ${here}/make_states.sh --build ${build} --work ${work} --particles ${particles} --box ${box} ${regime}"
    "${here}/make_states.sh" --build "${build}" --work "${work}" --particles "${particles}" \
      --box "${box}" "${regime}"
  elif [[ ${regime} == early ]]; then
    echo "chuteflow_flow_bench not built in ${build}: settling the bed in LIGGGHTS (${settle_tau} tau)"
    mkdir -p "${work}/states"
    "${reference}/settle_bed.sh" "${particles}" "${box}" "${settle_tau}" "${data}"
  else
    echo "run.sh: the ${regime} state needs chuteflow_flow_bench (make_states.sh)" >&2; exit 1
  fi
done

# --- the timed flow runs -------------------------------------------------------------------
reference_run() {  # CODE BINARY PROCS: LIGGGHTS or LAMMPS on bench/reference/CODE/flow.in
  local code=$1 binary=$2 px=$3
  local cmd=("${binary}" -echo none -log none -var scene_dir "${reference}/${code}"
             -var data "$(state_data "${regime}")" -var px "${px}" -var theta "$(regime_theta "${regime}")"
             -var nsteps "${steps}" -var dump_every 0 -var dump none -in "${reference}/${code}/flow.in")
  [[ ${px} -eq 2 ]] && cmd=(mpirun "${mpirun_flags[@]}" "${cmd[@]}")
  timed_run "${code}" "${px}" "${work}/${regime}_${code}_np${px}_r${r}.log" "${cmd[@]}"
}
chuteflow_command() {  # THREADS
  echo "${chuteflow_bench}" flow --data "$(state_data "${regime}")" --theta "$(regime_theta "${regime}")" \
    --steps "${steps}" --threads "$1"
}
chuteflow_run() {  # THREADS
  [[ ${have_chuteflow} -eq 1 ]] || return 0
  # shellcheck disable=SC2046 # the command's words
  OMP_NUM_THREADS=$1 timed_run chuteflow "$1" "${work}/${regime}_chuteflow_t$1_r${r}.log" \
    $(chuteflow_command "$1")
}

echo "host: ${host_cores} cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u '+%F %T UTC')"
echo "scene: ${particles} particles, ${box} d x ${box} d base, ${steps} flow steps per run; regimes ${regimes_arg}"
[[ ${have_chuteflow} -eq 1 ]] || echo "chuteflow: no ${chuteflow_bench} (build target chuteflow_flow_bench); timing the references only"
rm -f "${results%.tsv}_phases.tsv"
printf 'regime\tcode\tprocs\tloop_s\tparticle_steps_per_s\tpeak_rss_kb\tcpu_s\tsteal_pct\tload1\tcore\trebuilds\tsteps\tphases\n' > "${results}"
for ((r = 1; r <= repeats; ++r)); do
  echo "repeat ${r}/${repeats}"
  for regime in "${regimes[@]}"; do
    for p in "${procs_list[@]}"; do
      chuteflow_run "${p}"
      reference_run liggghts liggghts "${p}"
      if [[ ${with_lammps} -eq 1 ]]; then reference_run lammps lmp "${p}"; fi
    done
  done
done

# Where chuteflow's time goes: one more run per regime, one thread, under perf (not timed).
if [[ ${profile} -eq 1 && ${have_chuteflow} -eq 1 ]]; then
  r=1
  for regime in "${regimes[@]}"; do
    # shellcheck disable=SC2046
    perf record -q -F 499 -o "${work}/${regime}_perf.data" -- taskset -c 0 $(chuteflow_command 1) > /dev/null 2>&1
    perf report -q -i "${work}/${regime}_perf.data" --sort symbol --stdio 2>/dev/null > "${work}/${regime}_perf.txt"
    printf '%s\tchuteflow\t%s\n' "${regime}" "$(python3 "${here}/phases.py" chuteflow "${work}/${regime}_perf.txt" | sed 's/^phases: //')" >> "${results%.tsv}_phases.tsv"
  done
fi

python3 "${here}/summarize.py" "${results}"
# Both process counts from separate invocations: summarize.py WORK/results_procs1.tsv WORK/results_procs2.tsv
