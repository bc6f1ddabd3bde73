#!/usr/bin/env bash
# The tests: install what is missing, build (Release, build/), run the default ctest suite
# (everything but the `slow` and `slurm` labels), then the `slurm` label: a real single-host
# SLURM started and stopped by the test itself (needs root; installs slurm-wlm and munge when
# missing). Without root the SLURM test is skipped, saying so. Exits non-zero on any failure.
# With CI=true, compiler warnings are errors.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh

chuteflow_install_missing "${chuteflow_build_packages[@]}"
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
chuteflow_configure build -DCHUTEFLOW_WERROR=$werror
echo "chuteflow: building (build/, warnings as errors: $werror)"
cmake --build build -j"$(nproc)"

echo "chuteflow: running the default test suite (labels 'slow' and 'slurm' excluded)"
ctest --test-dir build --output-on-failure -j"$(nproc)" --label-exclude 'slow|slurm' --timeout 900

if [ "$(id -u)" -ne 0 ]; then
  echo "chuteflow: SKIPPED the SLURM test (label 'slurm'): it starts slurmd, which needs root;"
  echo "chuteflow: run scripts/test.sh as root to include it"
  exit 0
fi
chuteflow_install_missing "${chuteflow_slurm_packages[@]}"
echo "chuteflow: running the SLURM test (label 'slurm': munged, slurmctld, slurmd on this machine)"
slurm_log=build/slurm-test.log
ctest --test-dir build --output-on-failure -L slurm --no-tests=error --timeout 600 |
  tee "$slurm_log"
if grep -q "Skipped\|Not Run" "$slurm_log"; then
  echo "chuteflow: the SLURM test did not run although this is root: see $slurm_log" >&2
  exit 1
fi
