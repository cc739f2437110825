#!/usr/bin/env bash
# The main job on the default model (models/fanuc_m710ic70.urdf): installs the dependencies,
# builds, generates the closed-form dynamics into out/fanuc_m710ic70/, checks the paper's
# reference trajectory against the torque limits and runs the paper's closed loop (Table 2
# gains) into out/paper/ (trajectory.csv, summary.json).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"
mkdir -p out
build/bin/urdf2dyn models/fanuc_m710ic70.urdf --out out/fanuc_m710ic70
build/bin/fopid check scenarios/paper.yaml
build/bin/fopid simulate scenarios/paper.yaml --out out/paper
