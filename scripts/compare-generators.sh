#!/usr/bin/env bash
# Generated code must not depend on the compiler that built the generator (C++ leaves the order
# of many operand evaluations to the compiler; codegen/include/rdyn/symbolic/expr.hpp says how
# the graph is kept independent of it). Runs two urdf2dyn binaries, e.g. the g++ build's and
# the clang build's, on every model of models/ and every URDF of tests/data/good_urdf/ that
# needs no options, and exits 1 if any header differs by one byte, or if either binary finds
# the checked-in header stale.
#   scripts/compare-generators.sh build/bin/urdf2dyn build-fuzz/bin/urdf2dyn
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -eq 2 ] || {
  echo "usage: $0 URDF2DYN_A URDF2DYN_B" >&2
  exit 2
}
first=$1
second=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

status=0
compared=0
for urdf in models/*.urdf tests/data/good_urdf/*.urdf; do
  name=$(basename "$urdf" .urdf)
  # A model that needs options (a tip, locks) is refused by both; that is not a difference.
  a=0 b=0
  "$first" "$urdf" --out "$work/a/$name" >/dev/null 2>&1 || a=$?
  "$second" "$urdf" --out "$work/b/$name" >/dev/null 2>&1 || b=$?
  if [ $a -ne 0 ] || [ $b -ne 0 ]; then
    if [ $a -ne $b ]; then
      echo "FAIL $urdf: exit $a from $first, $b from $second"
      status=1
    fi
    continue
  fi
  if ! cmp -s "$work/a/$name/$name.hpp" "$work/b/$name/$name.hpp"; then
    echo "FAIL $urdf: the two generators' headers differ:"
    diff "$work/a/$name/$name.hpp" "$work/b/$name/$name.hpp" | head -n 20
    status=1
  fi
  compared=$((compared + 1))
done
for generator in "$first" "$second"; do
  if ! "$generator" models/fanuc_m710ic70.urdf --name fanuc_m710ic70 \
    --out generated/fanuc_m710ic70 --check; then
    echo "FAIL $generator: generated/fanuc_m710ic70/fanuc_m710ic70.hpp is stale for it"
    status=1
  fi
done
[ $status -eq 0 ] && echo "ok: $first and $second print the same $compared headers"
exit $status
