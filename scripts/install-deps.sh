#!/usr/bin/env bash
# Installs the Debian 12 packages gairl needs. Idempotent: runs `apt-get update` only when a
# package is missing and prints one line when everything is already there.
#   scripts/install-deps.sh          everything `make test` and `make bench` use
#   scripts/install-deps.sh build    only what configuring and building the project needs (`make
#                                    run`): no browser, clang, node or Python test tools — about
#                                    a quarter of the download on a fresh machine (README)
#   scripts/install-deps.sh SET --list   prints the set's packages, one per line, and installs nothing
set -euo pipefail
set_name=${1:-all}
list=0; [ "${2:-}" = --list ] && list=1
case $set_name in all|build) ;; *) echo "install-deps: unknown set '$set_name' (expected all or build)" >&2; exit 2 ;; esac

# Configure and build: the compiler, CMake, the libraries, and what CMake's configure step finds
# for the test and benchmark targets and the Python module (so one build tree serves both sets).
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev
  libmujoco-dev
  libbox2d-dev
  libhdf5-dev
  zlib1g-dev                    # PNG frames of render()-only Python environments on the live page
  libboost-dev                  # Boost.Beast + Asio (header-only): the server of gairl serve
  libcpp-httplib-dev            # the server tests' HTTP client
  nlohmann-json3-dev
  libcli11-dev
  libtomlplusplus-dev
  libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  pybind11-dev python3-dev      # the Python module gairl (python/, docs/python.md)
  python3-numpy                 # its arrays
)
if [ "$set_name" = all ]; then
  PACKAGES+=(
    clang-format
    chromium                      # the browser test of gairl serve (scripts/test-web.sh)
    clang-14 libclang-rt-14-dev   # the libFuzzer targets (fuzz/): clang and its libFuzzer runtime
    python3-pytest                # the Python tests (tests/python/)
    python3-venv python3-setuptools python3-pip  # the offline pip install and its test (docs/python.md)
  )
  # node and npm run the browser test (playwright-core); a node from elsewhere (e.g. NodeSource,
  # which bundles npm) is fine. --list names them always (what a fresh machine installs).
  if [ $list = 1 ] || ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    PACKAGES+=(nodejs npm)
  fi
fi

if [ $list = 1 ]; then printf '%s\n' "${PACKAGES[@]}"; exit 0; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} Debian packages present ($set_name)"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: missing packages (${missing[*]}) and not root; no sudo available" >&2
    exit 1
  fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
