#!/usr/bin/env bash
# Installs a build tree into a fresh prefix, then builds and runs examples/ against that prefix
# only, as a user of the package would (a CTest entry of the test suite runs it).
#   scripts/test-examples.sh BUILD_DIR [--python]
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" >/dev/null
echo "installed into a fresh prefix"

cmake -S "$src/examples/cpp_controller" -B "$work/cpp_controller" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/cpp_controller" >/dev/null
"$work/cpp_controller/controller"

# The installed fopid command finds its shipped scenarios and models under the prefix.
"$prefix/bin/fopid" simulate "$prefix/share/fopid/scenarios/tune_quick.yaml" --out "$work/sim" \
  >/dev/null
test -s "$work/sim/summary.json"
echo "installed fopid simulate: ok"

if [ "${2:-}" = "--python" ]; then
  site=$(find "$prefix" -type d -name fopid -path '*-packages/fopid' | head -n 1)
  [ -n "$site" ] || { echo "the Python module is not installed under the prefix" >&2; exit 1; }
  (cd "$work" && PYTHONPATH=$(dirname "$site") MPLBACKEND=Agg \
    /usr/bin/python3 "$src/examples/python/simulate_and_tune.py" \
    "$prefix/share/fopid/scenarios/tune_quick.yaml")
fi
