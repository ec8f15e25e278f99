#!/usr/bin/env bash
# Installs the Debian 12 packages gairl needs. Idempotent: runs `apt-get update` only when a
# package is missing and prints one line when everything is already there.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev
  libmujoco-dev
  libbox2d-dev
  libhdf5-dev
  libboost-dev                  # Boost.Beast + Asio (header-only): the server of gairl serve
  libcpp-httplib-dev            # the server tests' HTTP client
  nlohmann-json3-dev
  libcli11-dev
  libtomlplusplus-dev
  libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  chromium                      # the browser test of gairl serve (scripts/test-web.sh)
  clang-14 libclang-rt-14-dev   # the libFuzzer targets (fuzz/): clang and its libFuzzer runtime
  pybind11-dev python3-dev      # the Python module gairl (python/, docs/python.md)
  python3-numpy python3-pytest  # its arrays and its tests (tests/python/)
  python3-venv python3-setuptools  # the offline pip install of it (pyproject.toml, setup.py)
)
# node and npm run the browser test (playwright-core); a node from elsewhere (e.g. NodeSource,
# which bundles npm) is fine.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} Debian packages present"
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
