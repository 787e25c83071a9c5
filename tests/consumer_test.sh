#!/usr/bin/env bash
# The installed package as a separate project uses it: install the build tree, configure and
# build examples/consumer against the installed tree only, and run it (a custom driver type
# in scene files, visual outputs, a sharded dataset, analysis). Also checks the installed CLI
# finds the installed scene library and that the package refuses a CPU without the
# extensions the libraries were compiled for.
#   consumer_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "consumer_test: FAIL: $*" >&2; exit 1; }
now() { date +%s.%N; }

t0=$(now)
cmake --install "$build" --prefix "$work/prefix" >/dev/null
t1=$(now)
prefix=$work/prefix
[ -f "$prefix/include/il/scenes/pipeline.h" ] || fail "headers not installed under include/il/"
[ -f "$prefix/include/il/apps/cli.h" ] || fail "il/apps/cli.h not installed"
[ ! -e "$prefix/include/il/apps/command.h" ] || fail "internal CLI header installed"
[ -x "$prefix/bin/landscape" ] || fail "CLI not installed"
[ -f "$prefix/share/interaction_landscapes/scenes/library/pour_cup.json" ] || fail "scene library not installed"
[ -f "$prefix/share/interaction_landscapes/scenes/datasets/body.json" ] || fail "dataset specs not installed"

# Configure and build against the installed tree alone (the source tree is not on any path).
cmake -S "$src/examples/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" || { cat "$work/configure.log"; fail "configure"; }
t2=$(now)
cmake --build "$work/consumer" >"$work/build.log" || { cat "$work/build.log"; fail "build"; }
t3=$(now)
objects=$(find "$work/consumer" -name '*.o' | wc -l)
[ "$objects" -eq 2 ] || fail "the consumer compiled $objects objects; it must compile only its own 2"
awk -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" -v n="$objects" 'BEGIN {
  printf "consumer_test: install %.1f s, configure %.1f s, build %.1f s (%d objects)\n", b - a, c - b, d - c, n }'

vortex=$work/consumer/vortex
cd "$work"
cp "$src"/examples/consumer/vortex_cup.json "$src"/examples/consumer/vortex_dataset.json .
"$vortex" run vortex_cup.json -o out -q
for f in signature.sig signature.sig.json sensors.vtk trajectories.vtk fields.vdb run.json; do
  [ -s "out/$f" ] || fail "custom-driver run wrote no $f"
done
info=$("$prefix/bin/landscape" info out/signature.sig)
echo "$info" | grep -q "vortex_cup" || fail "info does not name the scene: $info"
echo "$info" | grep -q "0.015" || fail "info does not show the sample distance 0.015: $info"
echo "$info" | grep -Eq "[1-9][0-9]* particles" || fail "info shows no particles seen: $info"

# A bad value of the custom type names the file and JSON path, exit code 1.
sed 's/"rise_speed": 0.1/"rise_speed": -1/' vortex_cup.json > bad.json
set +e
msg=$("$vortex" run bad.json -o bad 2>&1); rc=$?
set -e
[ "$rc" -eq 1 ] || fail "bad custom setting: exit $rc, expected 1 ($msg)"
echo "$msg" | grep -q "bad.json: /drivers/0/rise_speed must be > 0" || fail "bad custom setting: $msg"

# Datasets with the custom driver: two shards, merged, analysed.
"$vortex" dataset vortex_dataset.json -o ds0 --shard 0/2 -q >/dev/null
"$vortex" dataset vortex_dataset.json -o ds1 --shard 1/2 -q >/dev/null
"$vortex" dataset merge ds0 ds1 -o ds -q >/dev/null
"$vortex" embed ds -q >/dev/null
[ -s ds/analysis/embedding.svg ] || fail "no embedding of the custom-driver dataset"

# The installed CLI finds the installed scene library wherever the tree was installed.
"$prefix/bin/landscape" run sweep_chair -o sweep --no-visuals -q
grep -q "$prefix/share/interaction_landscapes/scenes/library/sweep_chair.json" sweep/run.json ||
  fail "installed CLI did not use the installed scene library"

# A machine without the compiled-for extensions is refused at configure time.
cpu_flags=$(sed -n 's/^set(InteractionLandscapes_CPU_FLAGS "\(.*\)")$/\1/p' \
  "$prefix"/lib*/cmake/InteractionLandscapes/InteractionLandscapesConfig.cmake)
if [ -n "$cpu_flags" ]; then
  echo "flags		: fpu sse sse2" > fake_cpuinfo
  set +e
  out=$(cmake -S "$src/examples/consumer" -B "$work/consumer_fake" -DCMAKE_PREFIX_PATH="$prefix" \
        -DIL_CPUINFO_FILE="$work/fake_cpuinfo" 2>&1); rc=$?
  set -e
  [ "$rc" -ne 0 ] || fail "a CPU without ${cpu_flags} was accepted"
  echo "$out" | grep -q "needs the CPU extension" || fail "refusal does not say why: $out"
else
  echo "consumer_test: portable build (no extensions required): CPU refusal not applicable"
fi

# Versions: 0.5 accepts 0.5.x only.
mkdir -p vcheck && cat > vcheck/CMakeLists.txt <<'CM'
cmake_minimum_required(VERSION 3.21)
project(v NONE)
find_package(InteractionLandscapes 0.6 QUIET)
if(InteractionLandscapes_FOUND)
  message(FATAL_ERROR "0.6 accepted")
endif()
CM
cmake -S vcheck -B vcheck/b -DCMAKE_PREFIX_PATH="$prefix" >/dev/null || fail "version 0.6 was accepted"
echo "consumer_test: ok"
