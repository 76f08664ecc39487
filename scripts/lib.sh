# Shared set-up for scripts/run, scripts/test and scripts/sanitize: install missing
# Debian packages, configure and build (Release, into build/; the sanitizer build into
# build-asan/). Sourced, not executed.
set -euo pipefail

ITERUM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${ITERUM_BUILD_DIR:-$ITERUM_ROOT/build}"
ASAN_BUILD_DIR="${ITERUM_ASAN_BUILD_DIR:-$ITERUM_ROOT/build-asan}"

# One line per package, with why it is needed.
ITERUM_PACKAGES=(
  build-essential      # compiler
  cmake                # build system
  libfastrtps-dev      # Fast DDS 2.9 (CMake package fastrtps)
  libfastcdr-dev       # CDR serialisation used by generated types
  fastddsgen           # IDL -> C++ at build time
  libeigen3-dev        # linear algebra of plant/ and learning/
  libfftw3-dev         # FFT of the ripple identification (section 2.3)
  pkg-config           # finds FFTW3 (no CMake package in Debian)
  libyaml-cpp-dev      # experiment configs (with line numbers for errors)
  libcli11-dev         # command line of the iterum binary
  libspdlog-dev        # core/log: every process' log lines in one format (time, role@host, level); brings libfmt-dev
  nlohmann-json3-dev   # summary.json
  gnuplot-nox          # the plots of every run's report (a run without it only warns)
  libgtest-dev         # unit and integration tests
  libgmock-dev
  libbenchmark-dev     # bench target
  iproute2             # ip netns: tests on interfaces of their own
  nftables             # packet loss inside a test namespace
  procps               # pgrep/ps in process tests
  librapidcheck-dev    # property-based fuzzing of the config loader and the sample checks
  fastdds-tools        # fastdds discovery: the discovery server of the multi-host tests (DEPLOY.md)
  openssl              # scripts/make-demo-pki: the demo PKI of DDS Security (SECURITY.md)
  cyclonedds-dev       # examples/cyclone_drive: a drive node of another DDS vendor, in C (docs/PLANT-PROTOCOL.md)
  cyclonedds-tools     # its idlc: C types from idl/iterum.idl at build time
  libcpp-httplib-dev   # iterum monitor --web: its HTTP server and server-sent events
  chromium             # the web monitor's browser test (headless Chromium opens the live page)
  python3              # that test's driver of Chromium (tests/tools/browser_check.py, DevTools protocol)
  jq                   # scripts/examples: the PID-tuning table from each run's pid_tuning.json
  libmatio-dev         # run.mat, the run's archive: MATLAB v7.3 (HDF5, brings libhdf5-dev) that MATLAB load reads
  python3-h5py         # archive_matches_csv: reads run.mat as a Python user does (scipy.io cannot read v7.3)
)

# Installs those of the given packages that are missing (as root; apt-get).
iterum_install_packages() {
  local what="$1"
  shift
  local missing=()
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "iterum: installing missing Debian packages${what}: ${missing[*]}"
    if [ "$(id -u)" -ne 0 ]; then
      echo "iterum: need root to install packages (run as root or install them yourself)" >&2
      exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

iterum_install_deps() {
  iterum_install_packages "" "${ITERUM_PACKAGES[@]}"
  # npm fetches uPlot, the web monitor's charts (scripts/fetch-uplot). Debian's npm only
  # where there is no node/npm at all: it conflicts with a Node.js installed otherwise.
  if ! command -v npm > /dev/null 2>&1 && ! command -v node > /dev/null 2>&1; then
    iterum_install_packages " for the web monitor's chart library" npm
  fi
}

# uPlot from npm, pinned, into the build tree (CMake embeds it; it runs the same script
# at configure time, so a plain cmake build fetches it too).
iterum_fetch_web_assets() { "$ITERUM_ROOT/scripts/fetch-uplot" "$1/web"; }

# Benchmarks only (scripts/bench), not needed to build, test or run.
ITERUM_BENCH_PACKAGES=(
  cyclonedds-tools     # ddsperf: the Cyclone DDS ping-pong anchor of BENCHMARKS.md
  rt-tests             # cyclictest: the timer wake-up anchor of the real-time figures
)

iterum_install_bench_deps() { iterum_install_packages " for benchmarks" "${ITERUM_BENCH_PACKAGES[@]}"; }

# Parallel jobs of builds and tests: every core, or ITERUM_JOBS (e.g. 1 on a shared machine).
iterum_jobs() { echo "${ITERUM_JOBS:-$(nproc 2>/dev/null || echo 2)}"; }

iterum_build() {
  iterum_fetch_web_assets "$BUILD_DIR"
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S "$ITERUM_ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build "$BUILD_DIR" -j "$(iterum_jobs)"
}

# AddressSanitizer (with LeakSanitizer) and UBSan (CMake option ITERUM_SANITIZE), with
# debug info for the reports; only the executables scripts/sanitize runs.
iterum_build_sanitized() {
  iterum_fetch_web_assets "$ASAN_BUILD_DIR"
  if ! grep -qs '^ITERUM_SANITIZE:BOOL=ON$' "$ASAN_BUILD_DIR/CMakeCache.txt"; then
    cmake -S "$ITERUM_ROOT" -B "$ASAN_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DITERUM_SANITIZE=ON
  fi
  cmake --build "$ASAN_BUILD_DIR" -j "$(iterum_jobs)" --target unit_tests fuzz_tests
}
