#!/usr/bin/env bash
# Installs the build into a temporary prefix, moves the prefix elsewhere, then (1)
# builds tests/package against it and runs it on a shipped scenario, and (2) runs the
# installed command line, which must find its Python package and replay template in the
# moved tree: it holds no path of the build or source tree. (3) builds tests/package
# against the build tree itself (multilift_DIR=BUILD_DIR, nothing installed) and runs it.
# Arguments: BUILD_DIR SOURCE_DIR.
set -euo pipefail
build=$(cd "$1" && pwd) src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/first" > /dev/null
mv "$work/first" "$work/moved"
prefix=$work/moved

for dir in "$build" "$src"; do
  if grep -q -a -F "$dir" "$prefix/bin/multilift"; then
    echo "the installed multilift holds the path $dir" >&2
    exit 1
  fi
done

# Builds tests/package into $work/NAME with the cmake arguments given and runs it on
# 0.1 s of the free-fall check, leaving y_z in $z: the load has moved, and stays
# finite. (Called, not substituted, so that set -e stops at a failed build or check.)
consume() {
  local name=$1
  shift
  cmake -S "$src/tests/package" -B "$work/$name" "$@" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$work/$name" -j2 > /dev/null
  z=$("$work/$name/consumer" "$src/scenarios/free-fall-check.yaml")
  awk -v z="$z" 'BEGIN { exit !(z == z + 0 && z != 0) }'
}

consume consumer -DCMAKE_PREFIX_PATH="$prefix"
echo "consumer ran: y_z = $z"

# The moved command line writes figures and the replay page, with none of the
# environment variables that would point it elsewhere.
out=$work/run
env -u MULTILIFT_PYTHON_DIR -u MULTILIFT_REPLAY_TEMPLATE -u PYTHONPATH \
  "$prefix/bin/multilift" run "$src/scenarios/paper-relative-n4.yaml" -o "$out" \
  --set duration=0.3 > /dev/null
test -s "$out/replay.html" || { echo "no replay.html from the moved install" >&2; exit 1; }
if /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
  test -s "$out/figures/errors.png" || { echo "no figures from the moved install" >&2; exit 1; }
fi
grep -q "paper-relative-n4" "$out/replay.html"
echo "moved install wrote $(ls "$out/figures" | wc -l) figure files and replay.html"

# The build tree as a package: find_package(multilift) against BUILD_DIR, no install.
consume from-build -Dmultilift_DIR="$build"
echo "consumer built against the build tree ran: y_z = $z"
