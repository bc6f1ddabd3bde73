#!/usr/bin/env bash
# chuteflow against LIGGGHTS 3.8 (and LAMMPS) on the paper's chute scene, in one invocation.
#
# The scene: 8000 spheres (diameters uniform in 0.95-1.05 d, rho = 2500 kg/m^3, d = 1 mm) on a
# 20 d x 20 d periodic base of fixed 2 d spheres (square lattice), Hertz-Mindlin with history,
# E = 1e7 Pa, nu = 0.3, e_n = 0.5 (LIGGGHTS damping law), mu = 0.5, dt = tau/3120, skin 0.5 d.
# One settled bed is shared: chuteflow settles it and exports it as a LIGGGHTS data file (or,
# without chuteflow, LIGGGHTS settles it). Every code then tilts it to theta and runs the same
# number of flow steps, timed over the step loop only; runs alternate between the codes
# (repeats x [chuteflow, LIGGGHTS, LAMMPS] x [1, 2 processes]) so that load swings hit all.
#
# Per run it records: particle-steps/s (flowing particles x steps / loop seconds), peak RSS of
# the largest process and the user + system CPU seconds of the whole process tree (GNU time),
# host steal (delta of /proc/stat's steal column over the run as a % of all CPU time elapsed)
# and the 1-minute load average at the start. On a host shared with other work the wall-clock
# loop time measures the CPU share as much as the code; the CPU seconds of a one-thread run
# (setup included) do not, so the summary gives particle-steps per CPU-second beside it.
# The last line is `speedup_vs_liggghts: X`, chuteflow / LIGGGHTS median particle-steps per
# CPU-second on one thread / one rank (the wall-clock ratio is printed on the line before).
# One-process runs are pinned (taskset): every code of a repeat on the same core, the core
# taking turns between repeats. The cores of a VM need not be equal: on the 2-core AMD VM of
# 2026-12-21 one ran chuteflow 33 % and LIGGGHTS 8 % slower than the other, and unpinned runs
# landed on either, so a pair of runs could compare two cores instead of two codes.
#
# Usage: bench/vs-liggghts/run.sh [--build DIR] [--work DIR] [--steps N] [--theta DEG]
#          [--repeats R] [--particles N] [--box L] [--settle-tau T] [--no-lammps] [--procs "1 2"]
#          [--no-pin]
# (--procs "1" or "2" runs one process count only; results go to WORK/results_procs<P>.tsv.)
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
procs_list=(1 2)
while [[ $# -gt 0 ]]; do
  case "$1" in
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
    --procs) read -r -a procs_list <<< "$2"; shift 2 ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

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

# timed_run CODE PROCS LOG CMD... : runs CMD (pinned to run_core), appends one row to results.tsv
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
  local loop
  if [[ ${code} == chuteflow ]]; then
    loop=$(awk '/^loop_seconds:/{print $2}' "${log}")
  else
    loop=$(awk '/^Loop time of/{print $4}' "${log}" | tail -1)
  fi
  local steal_pct
  steal_pct=$(awk -v s=$((steal1 - steal0)) -v t=$((total1 - total0)) 'BEGIN{printf "%.1f", (t > 0 ? 100 * s / t : 0)}')
  local rss cpu
  read -r rss cpu < <(awk 'END{print $1, $2 + $3}' "${log}.rss")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "${code}" "${procs}" "${loop}" \
    "$(awk -v n="${particles}" -v s="${steps}" -v l="${loop}" 'BEGIN{printf "%.0f", n * s / l}')" \
    "${rss}" "${cpu}" "${steal_pct}" "${load}" "${core}" >> "${results}"
  tail -1 "${results}" | awk -F'\t' '{printf "  %-9s %s proc: %9.0f particle-steps/s  loop %6.2f s  CPU %6.2f s  peak RSS %6.1f MB  steal %4s %%  load %s  core %s\n", $1, $2, $4, $3, $6, $5/1024, $7, $8, $9}'
}

# --- the settled bed, shared by every code -------------------------------------------------
tag="n${particles}_box${box}"
data="${work}/settled_${tag}.data"
have_chuteflow=0
[[ -x "${chuteflow_bench}" ]] && have_chuteflow=1
if [[ ! -s "${data}" ]]; then
  if [[ ${have_chuteflow} -eq 1 ]]; then
    echo "settling the bed in chuteflow (${particles} particles, ${box} d x ${box} d)"
    "${chuteflow_bench}" settle --particles "${particles}" --box "${box}" \
      --state "${work}/settled_${tag}.state" --liggghts-data "${data}"
  else
    echo "chuteflow_flow_bench not built in ${build}: settling the bed in LIGGGHTS (${settle_tau} tau)"
    "${reference}/settle_bed.sh" "${particles}" "${box}" "${settle_tau}" "${data}"
  fi
fi

# --- the timed flow runs -------------------------------------------------------------------
reference_run() {  # CODE BINARY PROCS: LIGGGHTS or LAMMPS on bench/reference/CODE/flow.in
  local code=$1 binary=$2 px=$3
  local cmd=("${binary}" -echo none -log none -var scene_dir "${reference}/${code}" -var data "${data}"
             -var px "${px}" -var theta "${theta}" -var nsteps "${steps}" -var dump_every 0
             -var dump none -in "${reference}/${code}/flow.in")
  [[ ${px} -eq 2 ]] && cmd=(mpirun "${mpirun_flags[@]}" "${cmd[@]}")
  timed_run "${code}" "${px}" "${work}/${code}_np${px}_r${r}.log" "${cmd[@]}"
}
chuteflow_run() {  # THREADS
  [[ ${have_chuteflow} -eq 1 ]] || return 0
  OMP_NUM_THREADS=$1 timed_run chuteflow "$1" "${work}/chuteflow_t$1_r${r}.log" \
    "${chuteflow_bench}" flow --state "${work}/settled_${tag}.state" --theta "${theta}" \
    --steps "${steps}" --threads "$1"
}

echo "host: ${host_cores} cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u '+%F %T UTC')"
echo "scene: ${particles} particles, ${box} d x ${box} d base, theta = ${theta} deg, ${steps} flow steps, bed ${data}"
[[ ${have_chuteflow} -eq 1 ]] || echo "chuteflow: no ${chuteflow_bench} (build target chuteflow_flow_bench); timing the references only"
printf 'code\tprocs\tloop_s\tparticle_steps_per_s\tpeak_rss_kb\tcpu_s\tsteal_pct\tload1\tcore\n' > "${results}"
for ((r = 1; r <= repeats; ++r)); do
  echo "repeat ${r}/${repeats}"
  for p in "${procs_list[@]}"; do
    chuteflow_run "${p}"
    reference_run liggghts liggghts "${p}"
    if [[ ${with_lammps} -eq 1 ]]; then reference_run lammps lmp "${p}"; fi
  done
done

python3 "${here}/summarize.py" "${results}"
# Both process counts from separate invocations: summarize.py WORK/results_procs1.tsv WORK/results_procs2.tsv
