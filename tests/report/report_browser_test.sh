#!/usr/bin/env bash
# ctest report_browser (tests/report/CMakeLists.txt): SOURCE_DIR BIN_DIR WORK_DIR
# 1. a small result folder by the Makefile.pipeline recipes themselves (round trip, untangling,
#    4-bit compression (paper and placement coding) of a 384-tet ball; a polycube of data/sphere.off),
# 2. its report (scripts/report/make_report.mjs), opened in headless Chromium
#    (scripts/report/test_report.mjs): every view must load, draw, and log no error;
# 3. one result .glb truncated, the report rebuilt: the browser test must now fail (exit 1);
# 4. one view's data script deleted from the report: the browser test must fail again.
set -euo pipefail
src=$1 bin=$2 work=$3
skip() { echo "report_browser: SKIPPED: $*"; exit 77; }
command -v node >/dev/null 2>&1 || skip "no node (scripts/setup.sh --report installs it)"
chromium=${CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || skip "no Chromium at $chromium (scripts/setup.sh --report installs it)"
[ -d "$src/scripts/report/node_modules/three" ] && [ -d "$src/scripts/report/node_modules/playwright-core" ] \
  || skip "no scripts/report/node_modules (cd scripts/report && npm ci)"

rm -rf "$work"
mkdir -p "$work/results"
cd "$src"
"$bin/mesh-generate" -q ball --cells 4 -o "$work/results/ball.mesh"
cp data/sphere.off "$work/results/sphere.off"
make -f Makefile.pipeline --no-print-directory -s BIN="$bin" \
  "$work/results/ball.roundtrip.mesh" "$work/results/ball.tangled.optimized.mesh" "$work/results/ball.q4.mesh" "$work/results/ball.qp4.mesh" \
  "$work/results/sphere.polycube.mesh"

report() { node scripts/report/make_report.mjs "$work/results" "$work/report"; }
browse() { node scripts/report/test_report.mjs "$work/report" --chromium "$chromium" --timeout 60; }

report
browse || { echo "report_browser: FAIL: the browser test fails on a good report"; exit 1; }
n_views=$(ls "$work/report/glb" | wc -l)
[ "$n_views" -ge 4 ] || { echo "report_browser: FAIL: $n_views views, expected >= 4"; exit 1; }

# A broken .glb (cut in half) must make the test fail.
glb="$work/results/ball.q4.glb"
head -c $(( $(stat -c %s "$glb") / 2 )) "$glb" > "$glb.half" && mv "$glb.half" "$glb"
report
rc=0; browse > "$work/broken_glb.log" 2>&1 || rc=$?
cat "$work/broken_glb.log"
[ "$rc" -eq 1 ] || { echo "report_browser: FAIL: a truncated .glb gave exit $rc, expected 1"; exit 1; }
grep -q "failed to load" "$work/broken_glb.log" || { echo "report_browser: FAIL: the broken view was not named"; exit 1; }

# A view whose data script is missing must fail too.
"$bin/mesh-generate" -q ball --cells 4 -o "$work/results/ball.mesh"
rm -f "$work/results/ball.q4.glb" "$work/results/ball.q4.mesh"
make -f Makefile.pipeline --no-print-directory -s BIN="$bin" "$work/results/ball.q4.mesh"
report
rm "$work/report/glb/v0.js"
rc=0; browse > "$work/missing_view.log" 2>&1 || rc=$?
cat "$work/missing_view.log"
[ "$rc" -eq 1 ] || { echo "report_browser: FAIL: a missing view script gave exit $rc, expected 1"; exit 1; }
echo "report_browser: ok ($n_views views load; a truncated .glb and a missing view script both fail the browser test)"
