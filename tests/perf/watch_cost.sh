#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# watch_cost.sh — what the view costs, in collisions per CPU second: the
# view at `speed max` against the engine alone, on the paper's set-up
# (maxwell_demon.lua, N = 1000, mass ratio 3).  A benchmark, not a test:
# not part of CTest (docs/watch.md, "What the view costs").
#
# Each round runs the plain engine (1000 collisions a particle) and the
# view (--frames 15, which computes about as many), one after the other,
# each judged by its own CPU time; the figure is the median of the
# rounds' ratios view / plain, with their range.  On a shared machine a
# single round ranges over ±15%: take the median of several.
#
# Usage: bash tests/perf/watch_cost.sh [--rounds R] path/to/demon
set -u
rounds=5
if [ "${1:-}" = --rounds ]; then rounds=${2:?--rounds needs a number}; shift 2; fi
source "$(dirname "${BASH_SOURCE[0]}")/../cli/watch_lib.bash"

N=1000 CPP=1000
scenario="$scenarios/maxwell_demon.lua"

plain_rate() {
  local t
  t=$( { TIMEFORMAT='%U %S'; time "$demon" "$scenario" $N 3 $CPP >/dev/null; } 2>&1 | tail -1)
  awk -v t="$t" -v c=$((CPP * N / 2)) 'BEGIN { split(t, a, " "); printf "%.0f", c / (a[1] + a[2]) }'
}

view_rate() {
  local k=$1
  start "cost$k" -- --speed max --frames 15 --stats "$tmp/stats.$k" "$scenario" $N 3 0
  [ "$(wait_exit 60)" = 0 ] || { echo 0; return; }
  stop
  awk '{ v[$1] = $2 } END { printf "%.0f", v["collisions"] / v["cpu"] }' "$tmp/stats.$k"
}

ratios=()
for k in $(seq "$rounds"); do
  p=$(plain_rate)
  v=$(view_rate "$k")
  r=$(awk -v v="$v" -v p="$p" 'BEGIN { printf "%.3f", (p > 0 ? v / p : 0) }')
  ratios+=("$r")
  echo "round $k: plain $p coll/s, view $v coll/s (per CPU second): ratio $r"
done
sorted=$(printf '%s\n' "${ratios[@]}" | sort -g)
median=$(echo "$sorted" | awk '{ a[NR] = $1 } END { print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) }')
echo "view / engine alone, per CPU second: median $median over $rounds rounds (range $(echo "$sorted" | head -1)-$(echo "$sorted" | tail -1))"
