#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds tests/package against it and
# runs it on a shipped scenario. Arguments: BUILD_DIR SOURCE_DIR.
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > /dev/null
cmake -S "$src/tests/package" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/consumer" -j2 > /dev/null
z=$("$work/consumer/consumer" "$src/scenarios/free-fall-check.yaml")
# 0.1 s of the free-fall check: the load has moved, and stays finite.
awk -v z="$z" 'BEGIN { exit !(z == z + 0 && z != 0) }'
echo "consumer ran: y_z = $z"
