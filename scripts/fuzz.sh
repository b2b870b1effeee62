#!/usr/bin/env bash
# Fuzz every reader (issue 10): build the libFuzzer targets of fuzz/ with clang in build-fuzz,
# make the seed corpus from the project's own code and files, run each target for SECONDS
# (default 60), and print per target the executions and the crashes (sanitizer reports,
# aborts, other exception types, timeouts, memory blow-ups) with their artifacts.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Environment: FUZZ_BUILD (build-fuzz), JOBS (ninja jobs, 1), BIN (a normal build's bin/: its
# tools' outputs of data/sphere.off join the seeds when present; default build/bin).
# The corpus grows in FUZZ_BUILD/fuzz/corpus/<target> across runs; artifacts land in
# FUZZ_BUILD/fuzz/artifacts/<target>/ (copy a fixed one to tests/format_regressions/inputs/).
# Exit status 1 when any target crashed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${FUZZ_BUILD:-build-fuzz}
jobs=${JOBS:-1}
bin=${BIN:-build/bin}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

bash scripts/setup-fuzz.sh
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DDIHEDRA_FUZZ=ON \
    -DDIHEDRA_BUILD_TESTS=OFF -DDIHEDRA_BUILD_TOOLS=OFF -DDIHEDRA_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j "$jobs" --target fuzzers

root=$build/fuzz
seeds=$root/seeds
rm -rf "$seeds"
"$root/make_corpus" "$seeds" .
# Files the tools write, when a normal build is there.
if [ -x "$bin/mesh2angles" ]; then
  t=$(mktemp -d)
  "$bin/mesh2angles" -q data/sphere.off --tet-mesh "$t/s.mesh" -o "$t/s.daf" 2>/dev/null &&
    "$bin/angles-quantize" -q "$t/s.daf" --bits 2 --entropy -o "$t/s.dafq" 2>/dev/null &&
    for ext in msh vtk; do "$bin/mesh-generate" -q cube --cells 2 -o "$t/c.$ext" 2>/dev/null; done &&
    cp "$t/s.mesh" "$seeds/medit/tool_sphere.mesh" && cp "$t/s.daf" "$seeds/angle_field/tool_sphere.daf" &&
    cp "$t/s.dafq" "$seeds/compressed_field/tool_sphere.dafq" && cp "$t/c.msh" "$seeds/gmsh/tool_cube.msh" &&
    cp "$t/c.vtk" "$seeds/vtk/tool_cube.vtk" || echo "fuzz: the tools of $bin did not run; seeds from make_corpus only" >&2
  rm -rf "$t"
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$root"/fuzz_*; do targets+=("${f##*/fuzz_}"); done
fi
crashed=0
printf '%-18s %12s %8s  %s\n' target executions crashes artifacts
for name in "${targets[@]}"; do
  mkdir -p "$root/corpus/$name" "$root/artifacts/$name" "$root/logs"
  log=$root/logs/$name.log
  before=$(ls "$root/artifacts/$name" | wc -l)
  set +e
  "$root/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$root/artifacts/$name/" "$root/corpus/$name" "$seeds/$name" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1)
  [ -n "$runs" ] || runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  found=$(( $(ls "$root/artifacts/$name" | wc -l) - before ))
  [ "$rc" -ne 0 ] && [ "$found" -eq 0 ] && found=1  # died without an artifact: still a finding
  [ "$found" -gt 0 ] && crashed=1
  printf '%-18s %12s %8s  %s\n' "$name" "${runs:-?}" "$found" \
    "$([ "$found" -gt 0 ] && ls -t "$root/artifacts/$name" | head -1 | sed "s|^|$root/artifacts/$name/|") $([ "$found" -gt 0 ] && echo "(log $log)")"
done
exit $crashed
