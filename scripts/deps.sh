# Sourced by quickstart.sh and test.sh: installs the Debian packages that are missing.
# Usage: chuteflow_install_missing pkg...

chuteflow_build_packages=(
  build-essential cmake pkg-config
  libsqlite3-dev sqlite3 libssl-dev libeigen3-dev libboost-dev zlib1g-dev libpng-dev fonts-dejavu-core nlohmann-json3-dev libfftw3-dev libceres-dev
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox python3
)
# The SLURM test (ctest label `slurm`) runs a single-host SLURM.
chuteflow_slurm_packages=(slurm-wlm munge)

chuteflow_install_missing() {
  local missing=()
  local pkg
  for pkg in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "chuteflow: all ${#} required packages are installed"
    return 0
  fi
  echo "chuteflow: installing missing packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "chuteflow: installing packages needs root; run as root or install: ${missing[*]}" >&2
    return 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# chuteflow_configure BUILD_DIR [cmake args...]: configure once; later calls reuse the cache.
chuteflow_configure() {
  local dir=$1
  shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    echo "chuteflow: configuring $dir ($*)"
  fi
  mkdir -p "$dir"
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" > "$dir/configure.log" 2>&1 || {
    cat "$dir/configure.log" >&2
    return 1
  }
}
