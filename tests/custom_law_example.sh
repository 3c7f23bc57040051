#!/bin/sh
# examples/custom_law, as a user builds it: against Flotilla installed into a prefix, out of tree,
# then its own tests (the law's unit test, and `flotilla compare` with it on both engines).
set -eu
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source/examples/custom_law" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j2 || exit 1
ctest --test-dir "$work/build" --output-on-failure
# the law library's only exported symbols are its entry points
exported=$(nm -D --defined-only "$work/build/libgradient_law.so" | awk '$2 == "T" {print $3}' | sort | tr '\n' ' ')
echo "exported: $exported"
[ "$exported" = "flotilla_law_api_layout flotilla_law_api_version flotilla_register_laws " ]
