#!/bin/sh
# Installs the built tree into a fresh prefix (cmake --install), builds the consumer project
# against it with find_package(mdem), and runs it on the paper's modified cliff.
# Usage: run.sh BUILD_DIR SOURCE_DIR [CXX_FLAGS]
set -eu
build=$1
src=$2
flags=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$flags" >/dev/null
cmake --build "$work/build" >/dev/null
# Only the installed headers were used: nothing from the source tree's src/.
if grep -q -- "$src/src" "$work/build/CMakeFiles/consumer.dir/flags.make"; then
  echo "the consumer was compiled with the source tree's internal headers" >&2
  exit 1
fi
"$work/build/consumer" "$src/examples/cliff_modified.toml" "$work/run"
