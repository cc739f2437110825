#!/usr/bin/env bash
# The main job on the default model (models/fanuc_m710ic70.urdf): installs the dependencies,
# builds, generates the closed-form dynamics into out/fanuc_m710ic70/ and prints what it wrote.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"
mkdir -p out
build/bin/urdf2dyn models/fanuc_m710ic70.urdf --out out/fanuc_m710ic70
sed -n '1,/^#pragma once/p' out/fanuc_m710ic70/fanuc_m710ic70.hpp
