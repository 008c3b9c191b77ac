#!/bin/sh
# Builds the self-contained replay template: viewer/build.sh OUT.html
# Installs the locked npm packages first (npm ci) when node_modules is missing or
# older than package-lock.json.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:?usage: viewer/build.sh OUT.html}
stamp="$here/node_modules/.package-lock.json"
if [ ! -f "$stamp" ] || [ "$here/package-lock.json" -nt "$stamp" ]; then
  npm ci --prefix "$here" --no-audit --no-fund --loglevel=error
fi
exec node "$here/build.mjs" "$out"
