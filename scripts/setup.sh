#!/usr/bin/env bash
# Installs what smc needs from Debian 12's packages (as root), only if missing.
set -euo pipefail
packages=(
  g++ cmake ninja-build git pkg-config
  libeigen3-dev          # fixed-size linear algebra, AutoDiffScalar
  libboost-dev           # Boost.Odeint (Dormand-Prince), header-only
  libslicot-dev          # SLICOT: place (SB01BD), lyap (SB03MD), care/lqr (SB02OD)
  libmatio-dev           # trajectory.mat (smc run --format mat)
  libyaml-cpp-dev        # scenario files
  libcli11-dev           # the smc command line
  nlohmann-json3-dev     # metrics.json
  libfmt-dev             # number formatting of trajectory.csv and messages
  libgtest-dev libgmock-dev   # tests
  libbenchmark-dev       # benchmarks
  libnlopt-cxx-dev       # NLopt: the optimisers of smc tune (BOBYQA, COBYLA, MMA, SLSQP)
  libsdpa-dev            # SDPA: the SDP solver of smc tune --method sdp (linear matrix inequalities)
  libflint-arb-dev       # Arb: rigorous ball arithmetic, the oracle of the interval scalar's tests
  python3 python3-matplotlib python3-numpy   # figures, via /usr/bin/python3
  python3-pytest python3-scipy   # tests of trajectory.mat (scipy.io.loadmat) and the figures
  pybind11-dev python3-dev       # the Python module smc
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib  # Cortex-M3 firmware (docs/firmware.md)
  libopenmpi-dev openmpi-bin   # smc sweep over MPI ranks (mpirun -n K smc sweep ...)
  qemu-system-arm        # runs the firmware on an emulated Cortex-M3 (lm3s6965evb)
  clang-14 libclang-rt-14-dev   # the compiler of both presets; sanitize: ASan + UBSan and the libFuzzer harness
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
