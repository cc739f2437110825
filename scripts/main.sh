#!/usr/bin/env bash
# The main job on the default model (models/fanuc_m710ic70.urdf): installs the dependencies,
# builds, generates the closed-form dynamics into out/fanuc_m710ic70/, and reproduces section 4
# of the paper with `fopid paper` into out/paper/ (report.md, results.json, figures/, data/).
# Extra arguments go to `fopid paper` (e.g. --quick for a short run).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"
mkdir -p out
build/bin/urdf2dyn models/fanuc_m710ic70.urdf --out out/fanuc_m710ic70
build/bin/fopid paper --scenario scenarios/paper.yaml --out out/paper "$@"
