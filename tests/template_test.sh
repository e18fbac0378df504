#!/usr/bin/env bash
# Install Rotorkit to a temporary prefix, build sdk/template against it with find_package(rotorkit),
# run its tests (validation + conformance), run a model that loads it via plugins = [...], and
# run `rotorkit conform` on it with the installed CLI.
set -euo pipefail
cmake_bin=$1 build_dir=$2 source_dir=$3 build_type=${4:-Release}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cmake_bin" --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cp -r "$source_dir/sdk/template" "$work/template"
# Under the sanitizers (CXXFLAGS with -fsanitize) the template's own Catch2 tests are left out:
# the uninstrumented pass builds and runs them, and compiling them instrumented is the slowest
# part of that CI pass; the plugin itself is still built instrumented, run and conformance-checked.
tests=ON
[[ "${CXXFLAGS:-}" == *-fsanitize* ]] && tests=OFF
"$cmake_bin" -S "$work/template" -B "$work/template/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE="$build_type" \
  -DCMAKE_CXX_FLAGS="${CXXFLAGS:-}" -DROTORKIT_BUILD_TESTS=$tests > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
"$cmake_bin" --build "$work/template/build" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
if [[ $tests == ON ]]; then (cd "$work/template/build" && ctest --output-on-failure); fi
cd "$work/template"
"$work/prefix/bin/rotorkit" run model.toml -o "$work/out"
test -f "$work/out/run.json"
grep -q cubic_spring "$work/out/run.json"
"$work/prefix/bin/rotorkit" conform build/libcubic_spring.so | tail -n 1
echo "template plugin: built out of tree, tested, run and conformant"
