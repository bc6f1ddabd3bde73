#!/usr/bin/env bash
# The SLURM executor against a REAL single-host SLURM: configures munged, slurmctld and slurmd
# in a temporary folder (free ports, 127.0.0.1, no systemd, nothing under /etc or /var), runs a
# tiny two-angle workflow through sbatch, and checks that
#   1. --dry-run prints the sbatch commands: the two flows one job array after the settle job,
#      the two samples an array following it task by task (aftercorr);
#   2. the catalog's bulk rows equal EXACTLY those of the same workflow run by the local executor,
#      and `chuteflow status` shows each stage's SLURM job state;
#   3. a flow task cancelled with scancel mid-run leaves the catalog as it was, is reported with
#      SLURM's state, its sample is cancelled by SLURM, and the rerun submits only those two;
#   4. a job that exceeds its time limit, and one that cannot start, are reported TIMEOUT and
#      FAILED with SLURM's reasons and merge nothing;
#   5. unstable flows (stage exit 4) are reported unstable, their samples still run and list the
#      angles as unstable, the run exits 4 and its rerun is up to date (exit 4 again);
#   6. the flows and samples of an unstable settle are skipped with the reason, none left queued.
# Every daemon runs under `timeout` and is stopped (by pid) on exit, after its jobs are cancelled.
# Exits 77 (ctest: skipped) where SLURM cannot run: not root, or slurm-wlm/munge not installed.
# Usage: slurm_test.sh BIN_DIR
set -euo pipefail
bin=$(realpath "$1")
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "the SLURM test starts slurmd, which needs root"
for tool in munged slurmctld slurmd sbatch squeue scancel; do
  command -v "$tool" >/dev/null || skip "$tool missing: install slurm-wlm and munge (scripts/deps.sh)"
done

limit=600  # seconds any daemon or runner may live: nothing outlives a hung test
work=$(mktemp -d /tmp/chuteflow-slurm.XXXXXX)
pids=()
cleanup() {
  local status=$?
  trap - EXIT INT TERM
  if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then
    for log in "$work"/*.db.runs/*/logs/*.log "$work"/slurm*.log "$work"/munged.out; do
      [ -f "$log" ] && { echo "== $log"; tail -n 20 "$log"; }
    done
  fi
  if [ -n "${SLURM_CONF:-}" ]; then
    jobs=$(timeout 10 squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ' || true)
    [ -z "$jobs" ] || timeout 10 scancel $jobs 2>/dev/null || true
    for _ in $(seq 20); do
      [ -z "$(timeout 5 squeue -h -t R,CG -o %A 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() { echo "FAIL: $*"; exit 1; }
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
pick_port() {
  local port
  for _ in $(seq 50); do
    port=$((20000 + RANDOM % 40000))
    if port_free "$port" && port_free "$((port + 1))"; then echo "$port"; return; fi
  done
  fail "no free port pair"
}

# munge: a private key and socket in the temp folder.
mkdir -p "$work/munge" "$work/munge-run" && chmod 700 "$work/munge" && chmod 755 "$work/munge-run"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
timeout -k 5 "$limit" munged --force --foreground --key-file="$work/munge/munge.key" \
  --socket="$work/munge-run/socket" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed" > "$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$work/munge-run/socket" ] && break; sleep 0.1; done
[ -S "$work/munge-run/socket" ] || fail "munged did not start"

node=$(uname -n | cut -d. -f1)
port=$(pick_port)
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=chuteflow-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge-run/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
timeout -k 5 "$limit" slurmctld -D -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
pids+=($!)
timeout -k 5 "$limit" slurmd -D -N "$node" -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  if timeout 5 sinfo -h -o %t 2>/dev/null | grep -q idle; then break; fi
  sleep 1
done
timeout 5 sinfo -h -o %t | grep -q idle || {
  cat "$work"/slurm*.log "$work"/slurm*.out
  fail "slurm did not come up"
}
echo "slurm up: node $node, ports $port/$((port + 1)), $SECONDS s"

# The tiny workflow: two angles, 500 particles, 40 t0 of flow. The test compares executors, not
# physics: the sample takes the last third of so short a run as steady (significance 1000,
# tolerance 0.9) so that both angles have bulk rows to compare.
cat > "$work/tiny.json" <<'JSON'
{
  "name": "tiny",
  "scene": {"box_x": 6, "box_z": 6, "particle_count": 500, "seed": 3,
            "contact": {"young_modulus_pa": 1.0e6, "restitution": 0.5, "friction": 0.5},
            "insertion": {"height": 40}, "settle": {"max_time": 100}},
  "flow": {"theta_deg": 24, "duration": 40, "output_interval": 0.1, "profile_interval": 0.5,
           "checkpoint_interval": 10},
  "sample": {"steady": {"significance": 1000, "relative_tolerance": 0.9}},
  "studies": [{"vary": {"flow.theta_deg": [22, 26]}}],
  "report": {"enabled": false}
}
JSON
cd "$work"
cf() { timeout -k 5 300 "$bin/chuteflow" "$@"; }
bulk_rows() {  # the rows without the header and the run ids, which depend on the merge order
  cf query bulk --catalog "$1" --format csv | tail -n +2 | cut -d, -f3- | sort
}
journal=slurm.db.runs/tiny/slurm/jobs.tsv
executions() { sqlite3 "file:$1?mode=ro" "SELECT count(*) FROM execution"; }
last_job() { awk -F'\t' -v name="$1" '$2 == name { id = $1 } END { print id }' "$journal"; }

echo "== local executor"
cf run tiny.json --catalog local.db --jobs 2 > local.log
echo "local: $SECONDS s"

echo "== slurm executor"
cf run tiny.json --catalog slurm.db --executor slurm --dry-run > dry.log
cat dry.log
grep -q "J1: sbatch --parsable '--job-name=cf-settle" dry.log || fail "no sbatch for the settle"
grep -q -- "--array=0-1 '--job-name=cf-flow\[2\]'.* --dependency=afterok:J1 " dry.log ||
  fail "the two flows are not one array after the settle"
grep -q -- "--array=0-1 '--job-name=cf-sample\[2\]'.* --dependency=aftercorr:J2 " dry.log ||
  fail "the samples do not follow the flows task by task"
cf run tiny.json --catalog slurm.db --executor slurm | tee slurm.log
grep -q "submitted SLURM job array .*_1 flow theta_deg=26" slurm.log || fail "no flow array"
cf status tiny.json --catalog slurm.db | tee status.log
[ "$(grep -c "slurm job [0-9]*_[01]: COMPLETED" status.log)" -eq 4 ] ||
  fail "status does not show the four array tasks COMPLETED"
diff <(bulk_rows local.db) <(bulk_rows slurm.db) || fail "bulk rows differ"
rows=$(bulk_rows slurm.db | wc -l)
[ "$rows" -eq 2 ] || fail "$rows bulk rows, not one per angle"
echo "bulk rows identical: $rows rows; $SECONDS s"
cf run tiny.json --catalog slurm.db --executor slurm | grep -q "everything is up to date" ||
  fail "second run not up to date"

echo "== a time limit exceeded (in the background)"
sed -e 's/"name": "tiny"/"name": "slow"/' -e 's/"duration": 40/"duration": 100000/' \
  -e 's/\[22, 26\]/[24]/' tiny.json > slow.json
cf run slow.json --catalog slurm.db --executor slurm --time-limit 1 > slow.log 2>&1 &
slow=$!

echo "== scancel mid-run"
sed 's/"duration": 40/"duration": 60/' tiny.json > long.json
before=$(executions slurm.db)
cf run long.json --catalog slurm.db --executor slurm > cancel.log 2>&1 &
runner=$!
job=""
for _ in $(seq 240); do
  job=$(last_job "flow theta_deg=22")
  if [ -n "$job" ] && [ -n "$(squeue -h -j "$job" -t RUNNING -o %i 2>/dev/null)" ]; then break; fi
  job=""
  sleep 0.5
done
[ -n "$job" ] || { cat cancel.log; fail "the flow task never ran"; }
case "$job" in *_*) ;; *) fail "flow $job is not an array task" ;; esac
scancel "$job"
if wait "$runner"; then cat cancel.log; fail "runner succeeded despite the cancel"; fi
cat cancel.log
grep -q "cancelled *flow theta_deg=22: SLURM job $job State=CANCELLED" cancel.log ||
  fail "SLURM's state of the cancelled task not reported"
grep -q "cancelled *sample theta_deg=22: .*Reason=DependencyNeverSatisfied" cancel.log ||
  fail "the cancelled flow's sample was not cancelled by SLURM"
grep -q "finished  sample theta_deg=26" cancel.log || fail "the other angle did not complete"
[ "$(executions slurm.db)" -eq "$((before + 2))" ] ||
  fail "the catalog holds more than the other angle's flow and sample"
cf status long.json --catalog slurm.db | tee status-cancelled.log
grep -q "^flow .*theta_deg=22 .*runs .*\[slurm job $job: CANCELLED" status-cancelled.log ||
  fail "status does not show the cancelled flow missing from the catalog and CANCELLED"
cf run long.json --catalog slurm.db --executor slurm --dry-run > rerun-plan.log
[ "$(grep -c '^\[run' rerun-plan.log)" -eq 2 ] || { cat rerun-plan.log; fail "rerun plans more than the cancelled flow and its sample"; }
cf run long.json --catalog slurm.db --executor slurm > rerun.log || { cat rerun.log; fail "rerun failed"; }
cf run long.json --catalog slurm.db --executor slurm | grep -q "everything is up to date" ||
  fail "rerun did not complete"
[ "$(executions slurm.db)" -eq "$((before + 4))" ] || fail "the rerun did not add the cancelled angle"
echo "scancel and rerun: $SECONDS s"

if wait "$slow"; then cat slow.log; fail "the job over its time limit succeeded"; fi
cat slow.log
grep -q "timed out *flow theta_deg=24: SLURM job [0-9]* State=TIMEOUT Reason=TimeLimit" slow.log ||
  fail "the time limit was not reported with SLURM's reason"
[ "$(executions slurm.db)" -eq "$((before + 4))" ] || fail "the timed out job changed the catalog"

echo "== a job that fails"
sed -e 's/"name": "slow"/"name": "bad"/' -e 's/"duration": 100000/"duration": 20/' slow.json > bad.json
if cf run bad.json --catalog slurm.db --executor slurm --sbatch-option=--input=/nonexistent/stdin \
  > bad.log 2>&1; then cat bad.log; fail "a job that cannot start succeeded"; fi
cat bad.log
grep -q "failed *flow theta_deg=24: SLURM job [0-9]* State=FAILED Reason=JobLaunchFailure" bad.log ||
  fail "the failure was not reported with SLURM's reason"
[ "$(executions slurm.db)" -eq "$((before + 4))" ] || fail "the failed job changed the catalog"
echo "== unstable flows (stage exit 4): recorded, sampled, not rerun"
# An overlap limit below the grains' resting overlap makes both flows (one job array) unstable at
# once; their job scripts end 0 so that the samples (aftercorr) record the angles as unstable.
sed -e 's/"name": "tiny"/"name": "unstable"/' \
  -e 's/"checkpoint_interval": 10/"checkpoint_interval": 10, "instability": {"max_overlap_fraction": 0.002, "warn_overlap_fraction": 0.001}/' \
  tiny.json > unstable.json
code=0
cf run unstable.json --catalog unstable.db --executor slurm > unstable.log 2>&1 || code=$?
cat unstable.log
[ "$code" -eq 4 ] || fail "an unstable workflow exited $code, not 4"
[ "$(grep -c "^unstable  flow theta_deg=2[26]: unstable: recorded" unstable.log)" -eq 2 ] ||
  fail "the two unstable flows were not reported as unstable"
[ "$(grep -c "^unstable  sample theta_deg=2[26]" unstable.log)" -eq 2 ] ||
  fail "the unstable flows' samples did not run"
[ "$(cf query bulk --catalog unstable.db --format csv | grep -c ',unstable,')" -eq 2 ] ||
  fail "the bulk view does not list both angles as unstable"
code=0
cf run unstable.json --catalog unstable.db --executor slurm > unstable2.log 2>&1 || code=$?
[ "$code" -eq 4 ] && grep -q "everything is up to date" unstable2.log &&
  grep -q "flow theta_deg=22 (execution [0-9]*): unstable integration" unstable2.log ||
  { cat unstable2.log; fail "the second run of an unstable workflow is not up to date with exit 4"; }

echo "== an unstable settle: its flows and samples are skipped, not failed or left pending"
sed -e 's/"name": "tiny"/"name": "badbed"/' -e 's/"seed": 3,/"seed": 3, "time_step": {"dt_fraction": 1.0},/' \
  tiny.json > badbed.json
code=0
timeout -k 5 120 "$bin/chuteflow" run badbed.json --catalog badbed.db --executor slurm > badbed.log 2>&1 ||
  code=$?
cat badbed.log
[ "$code" -eq 4 ] || fail "a workflow with an unstable settle exited $code, not 4"
grep -q "^unstable  settle" badbed.log || fail "the unstable settle was not reported"
[ "$(grep -c "^skipped   flow theta_deg=2[26]: input settle base ended unstable" badbed.log)" -eq 2 ] ||
  fail "the flows of the unstable settle were not skipped"
[ "$(grep -c "^skipped   sample theta_deg=2[26]: input flow" badbed.log)" -eq 2 ] ||
  fail "the samples of the skipped flows were not skipped"
grep -q "0 failed, 4 skipped" badbed.log || fail "skipped stages counted as failures"
[ -z "$(squeue -h -o %i)" ] || { squeue; fail "jobs left in the queue"; }
echo "PASS ($SECONDS s)"
