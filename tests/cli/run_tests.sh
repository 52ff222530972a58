# SPDX-License-Identifier: GPL-3.0-or-later
# run_tests.sh — ./run-tests runs both passes whatever the first gives
# (issue 24, item 6: one failure in the release pass ended it before the
# sanitizer pass, set -e), ends with one summary of the two, and exits
# non-zero if anything failed.  cmake and ctest are stand-ins here (the
# real suite is what runs this test): a copy of run-tests runs in a
# scratch tree with them first on PATH, each pass's outcome chosen.
# Usage: bash run_tests.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

mkdir tree bin
cp "$src/run-tests" tree/
# cmake: configures and builds; a build of a folder named in FAIL_BUILD fails.
cat >bin/cmake <<'EOF2'
#!/bin/bash
echo "cmake $*" >>"$LOG"
case " $* " in *" --build $FAIL_BUILD "*) [ -n "$FAIL_BUILD" ] && exit 2 ;; esac
exit 0
EOF2
# ctest: the folder named in FAIL_TESTS has one failing test.
cat >bin/ctest <<'EOF2'
#!/bin/bash
echo "ctest $*" >>"$LOG"
dir=
while [ $# -gt 0 ]; do [ "$1" = --test-dir ] && dir=$2; shift; done
if [ "$dir" = "$FAIL_TESTS" ]; then
  printf '67%% tests passed, 1 tests failed out of 3\n\nThe following tests FAILED:\n\t  5 - cli.broken (Failed)\n'
  exit 8
fi
echo "100% tests passed, 0 tests failed out of 3"
EOF2
chmod +x bin/cmake bin/ctest

# runs FAIL_BUILD FAIL_TESTS: ./run-tests with those outcomes; its output
# in out, the commands it ran in log, its status in $st.
runs() {
  : >log
  LOG=$tmp/log FAIL_BUILD=$1 FAIL_TESTS=$2 PATH=$tmp/bin:$PATH ./tree/run-tests >out 2>&1 </dev/null
  st=$?
}

runs "" ""
[ $st -eq 0 ] && grep -qx "run-tests: all passed" out && ok || fail "all passing: status $st: $(cat out)"
[ "$(grep -c '^ctest ' log)" -eq 2 ] && ok || fail "all passing: $(grep -c '^ctest ' log) test passes, expected 2"

runs "" build
[ $st -ne 0 ] && ok || fail "a failing release pass: status 0"
grep -q "^ctest --test-dir build-sanitize" log && ok || fail "a failing release pass stopped the sanitizer pass: $(cat log)"
sed -n '/^== summary$/,$p' out >summary
grep -qx "release build: FAIL: 67% tests passed, 1 tests failed out of 3 -- cli.broken (Failed)" summary && ok ||
  fail "the summary does not name the release pass's failure: $(cat summary)"
grep -q "^sanitizer build (ASan + UBSan): ok: 100% tests passed" summary && ok || fail "the summary lacks the sanitizer pass: $(cat summary)"
grep -qx "run-tests: FAILED" summary && ok || fail "no FAILED at the end: $(cat summary)"

runs build ""
[ $st -ne 0 ] && grep -qx "release build: the build failed" out && grep -q "^ctest --test-dir build-sanitize" log && ok ||
  fail "a release build that fails: status $st, $(cat out)"

runs "" build-sanitize
[ $st -ne 0 ] && grep -q "^release build: ok" out && grep -q "^sanitizer build (ASan + UBSan): FAIL" out && ok ||
  fail "a failing sanitizer pass: status $st, $(cat out)"

finish run_tests
