#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# watch_load.sh — the watch tests under load (issue 23, point 7): ROUNDS
# rounds (default 20) of every tests/cli/watch_*.sh, two at a time as
# `ctest -j2` runs them, each round with two CPU hogs running.  A check
# of the tests' robustness, not a test: not part of CTest (a round takes
# one to two minutes on 2 cores).  Prints one line per round and a
# summary; exits 1 if any test failed (its log is kept and named).
# ONLY, a regular expression, takes the tests whose names match it (a
# test fixed after a flake, its 20 rounds again).
# Usage: bash tests/perf/watch_load.sh path/to/demon [ROUNDS [ONLY]]
set -uo pipefail
demon=${1:?usage: bash watch_load.sh path/to/demon [ROUNDS [ONLY]]}
rounds=${2:-20}
only=${3:-.}
demon="$(cd "$(dirname "$demon")" && pwd)/$(basename "$demon")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../cli" && pwd)"
logs=$(mktemp -d)
hogs=()
stop_hogs() {
  [ ${#hogs[@]} -gt 0 ] && kill "${hogs[@]}" 2>/dev/null && wait "${hogs[@]}" 2>/dev/null
  hogs=()
}
trap stop_hogs EXIT
runs=0 failures=0
for round in $(seq 1 "$rounds"); do
  for _ in 1 2; do timeout 900 sh -c 'while :; do :; done' & hogs+=($!); done
  start=$SECONDS
  results=$(ls "$here"/watch_*.sh | grep -E -- "$only" | xargs -P2 -I{} bash -c \
    'n=$(basename {} .sh); bash {} "$1" > "$2/r$3_$n.log" 2>&1; echo "$n $?"' _ "$demon" "$logs" "$round")
  stop_hogs
  bad=$(awk '$2 != 0 { printf "%s ", $1 }' <<<"$results")
  n=$(wc -l <<<"$results")
  runs=$((runs + n))
  [ -n "$bad" ] && failures=$((failures + $(wc -w <<<"$bad")))
  echo "round $round: $n tests in $((SECONDS - start)) s, load $(cut -d' ' -f1 /proc/loadavg)${bad:+, FAILED: $bad(logs r${round}_NAME.log in $logs)}"
done
echo "$((runs - failures)) passed, $failures failed ($rounds rounds of the watch tests with two CPU hogs)"
[ "$failures" -eq 0 ] && rm -rf "$logs"
[ "$failures" -eq 0 ]
