# SPDX-License-Identifier: GPL-3.0-or-later
# watch_cost.sh — the view costs little (issue 10): at `speed max` it
# computes nearly all the time, and it calls the engine in slices long
# enough that a call's own cost is lost in them.  On the paper's set-up
# (maxwell_demon.lua, N = 1000, mass ratio 3, no warm-up).
#
# No check here compares speeds between processes: on a shared machine a
# round of "view against the engine alone" ranges over ±15% (caches and
# cores are shared with the other tests), so that figure is a benchmark,
# tests/perf/watch_cost.sh, reported in docs/watch.md.  What is checked
# instead holds whatever the load:
#   - no idling: the share of the view's frame loop spent in the engine
#     (--stats: compute / wall, both in one process and so slowed alike
#     by a busy machine) is at least 0.90, median of three runs — time
#     asleep waiting for keys or between frames, or drawing too often,
#     would show here;
#   - coarse slices: the engine's entry (dm_run) costs a few comparisons,
#     and the view calls it once per sample of the histogram (every N/2
#     collisions) and once or twice more a frame, so the collisions per
#     call must be at least N/4 = 250 — a view that sliced finer would
#     lose to the engine alone in the calls themselves;
#   - the --stats file adds up and counts what was run.
# Usage: bash watch_cost.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

N=1000
scenario="$scenarios/maxwell_demon.lua"

stat_of() { awk -v k="$2" '$1 == k { print $2 }' "$1"; }

# A file it cannot write: said at once, status 2, nothing run.
msg=$("$demon" watch --stats /nonexistent/stats "$scenario" 2>&1 </dev/null)
st=$?
check "--stats into a folder that does not exist: exit 2 ($st), named ($msg)" \
  "[ $st = 2 ] && echo \"\$msg\" | grep -q 'cannot write the stats file /nonexistent/stats'"

shares=() per_run=()
for k in 1 2 3; do
  start "cost$k" -- --speed max --frames 15 --stats "$tmp/stats.$k" "$scenario" $N 3 0
  st=$(wait_exit 60)
  stop
  if [ "$st" != 0 ] || [ ! -s "$tmp/stats.$k" ]; then
    fail "run $k at speed max ended with status $st and a stats file"
    continue
  fi
  sed 's/^/  stats: /' "$tmp/stats.$k" | grep -vE '^  stats: #'
  shares+=("$(awk '{ v[$1] = $2 } END { printf "%.3f", v["compute"] / v["wall"] }' "$tmp/stats.$k")")
  per_run+=("$(awk '{ v[$1] = $2 } END { printf "%.0f", (v["runs"] > 0 ? v["collisions"] / v["runs"] : 0) }' "$tmp/stats.$k")")
done
median_of() { printf '%s\n' "$@" | sort -g | sed -n "$(( ($# + 1) / 2 ))p"; }
share=$(median_of "${shares[@]:-0}")
check "at speed max the view does not idle: computing takes $share of the frame loop (median of ${#shares[@]}, >= 0.90)" \
  "awk -v m=${share:-0} 'BEGIN { exit !(m >= 0.90) }'"
least=$(printf '%s\n' "${per_run[@]:-0}" | sort -g | head -1)
check "at speed max the engine is called in slices of $least collisions or more (>= N/4 = $((N / 4)))" \
  "[ ${least:-0} -ge $((N / 4)) ]"

s="$tmp/stats.1"
if [ -s "$s" ]; then
  parts=$(awk '{ v[$1] = $2 } END { printf "%.3f", (v["compute"] + v["draw"] + v["keys"] + v["sample"] + v["other"]) / v["wall"] }' "$s")
  check "--stats: computing, drawing, keys, sampling and the rest add up to the wall time ($parts)" \
    "awk -v p=$parts 'BEGIN { exit !(p > 0.99 && p < 1.01) }'"
  check "--stats: 15 frames" "[ \"\$(stat_of $s frames)\" = 15 ]"
  check "--stats: N = 1000" "[ \"\$(stat_of $s n)\" = 1000 ]"
  c=$(stat_of $s collisions)
  check "--stats: the collisions run ($c) are more than 15 frames' worth of samples (15 N/2)" \
    "[ ${c:-0} -gt $((15 * N / 2)) ]"
else
  fail "--stats writes the costs of the frame loop"
fi

finish
