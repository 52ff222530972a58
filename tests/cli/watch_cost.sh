# watch_cost.sh — the view costs little (issue 10): at `speed max` the
# view computes within 10% of the engine's rate alone, on the paper's
# set-up (maxwell_demon.lua, N = 1000, mass ratio 3, no warm-up).
#
# The machine is shared (2 cores, other builds and tests), so rates per
# second of wall time say more about the load than about the view, and
# so does any count of the time a process waited for a CPU (under
# ctest -j2 the other core's test slows both by 10-20% at random).  Each
# run is therefore judged by its CPU time, in two checks whose product is
# the view's rate on an idle machine:
#   - the work: collisions per CPU second, the view's (engine, drawing,
#     keys, sampling: everything it spends) against the plain run's; the
#     median of five interleaved rounds must be at least 0.90;
#   - no idling: the share of the view's frame loop spent computing
#     (--stats: compute / wall) must be at least 0.90 — time asleep
#     waiting for keys or between frames would show here.
# Usage: bash watch_cost.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

N=1000 CPP=1000                # the plain run: 1000 collisions per particle
scenario="$scenarios/maxwell_demon.lua"

stat_of() { awk -v k="$2" '$1 == k { print $2 }' "$1"; }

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

# A file it cannot write: said at once, status 2, nothing run.
msg=$("$demon" watch --stats /nonexistent/stats "$scenario" 2>&1 </dev/null)
st=$?
check "--stats into a folder that does not exist: exit 2 ($st), named ($msg)" \
  "[ $st = 2 ] && echo \"\$msg\" | grep -q 'cannot write the stats file /nonexistent/stats'"

ratios=()
for k in 1 2 3 4 5; do
  p=$(plain_rate)
  v=$(view_rate $k)
  r=$(awk -v v="$v" -v p="$p" 'BEGIN { printf "%.3f", (p > 0 ? v / p : 0) }')
  ratios+=("$r")
  echo "round $k: plain $p coll/s, view $v coll/s (per CPU second): ratio $r"
  [ -s "$tmp/stats.$k" ] && sed 's/^/  stats: /' "$tmp/stats.$k" | grep -vE '^  stats: #'
done
median=$(printf '%s\n' "${ratios[@]}" | sort -g | sed -n 3p)
check "at speed max the view computes within 10% of the engine alone (median ratio $median >= 0.90)" \
  "awk -v m=$median 'BEGIN { exit !(m >= 0.90) }'"
shares=()
for k in 1 2 3 4 5; do
  [ -s "$tmp/stats.$k" ] && shares+=("$(awk '{ v[$1] = $2 } END { printf "%.3f", v["compute"] / v["wall"] }' "$tmp/stats.$k")")
done
share=$(printf '%s\n' "${shares[@]:-0}" | sort -g | sed -n "$(( (${#shares[@]} + 1) / 2 ))p")
check "at speed max the view does not idle: computing takes $share of the frame loop (median, >= 0.90)" \
  "awk -v m=${share:-0} 'BEGIN { exit !(m >= 0.90) }'"

s="$tmp/stats.1"
if [ -s "$s" ]; then
  parts=$(awk '{ v[$1] = $2 } END { printf "%.3f", (v["compute"] + v["draw"] + v["keys"] + v["sample"] + v["other"]) / v["wall"] }' "$s")
  check "--stats: computing, drawing, keys, sampling and the rest add up to the wall time ($parts)" \
    "awk -v p=$parts 'BEGIN { exit !(p > 0.99 && p < 1.01) }'"
  check "--stats: 15 frames" "[ \"\$(stat_of $s frames)\" = 15 ]"
  check "--stats: N = 1000" "[ \"\$(stat_of $s n)\" = 1000 ]"
else
  fail "--stats writes the costs of the frame loop"
fi

finish
