#!/usr/bin/env bash
# Installs every Debian 12 package the project needs to build, test, fuzz, benchmark and plot.
# Idempotent: packages already present are skipped by apt-get. Run as root (or via sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format
  # product dependencies (orocos-kdl + kdl_parser: the reference of urdf2dyn verify; NLopt:
  # the refinement's BOBYQA; xsimd: the batched simulation)
  libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libceres-dev libpagmo-dev
  libcli11-dev libyaml-cpp-dev libssl-dev nlohmann-json3-dev liborocos-kdl-dev libkdl-parser-dev
  libnlopt-cxx-dev libxsimd-dev
  # MPI: `mpirun -np N fopid tune` spreads the evaluations over ranks (OpenMPI; the mpirun
  # tests of tests/mpi)
  libopenmpi-dev openmpi-bin
  # the Python module (pybind11) and its tests
  pybind11-dev python3-pybind11 python3-dev python3-pytest python3-hypothesis
  # tests and benchmarks (references only, never linked into the product)
  libgtest-dev libgmock-dev libbenchmark-dev libmujoco-dev
  # plots and high-precision oracles (system Python)
  python3 python3-numpy python3-matplotlib python3-mpmath
  # fuzzing: clang and libFuzzer + the sanitizer runtimes (scripts/fuzz.sh, the fuzz stage of
  # .ci/run)
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
