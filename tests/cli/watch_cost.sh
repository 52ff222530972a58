# watch_cost.sh — the view costs little (issue 10): at `speed max` the
# view computes within 10% of the engine's rate alone, on the paper's
# set-up (maxwell_demon.lua, N = 1000, mass ratio 3, no warm-up).
#
# The machine is shared (2 cores, other builds and tests), so rates per
# second of wall time say more about the load than about the view.  Each
# run is timed by what it was given: the plain run never waits, so its
# rate is collisions per CPU second; the view's is collisions per second
# of the wall time in which it was not waiting for a CPU (wall - runqueue,
# from /proc/self/schedstat, written by --stats): time the view spends
# asleep (waiting for keys, idle between frames) counts against it,
# time another process held the CPU does not.  Five rounds, plain and
# view interleaved (from round to round the rates vary by 10-20% on a
# loaded machine: caches and cores shared); the median ratio must be at
# least 0.90.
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
  awk '{ v[$1] = $2 } END { printf "%.0f", v["collisions"] / (v["wall"] - v["runq"]) }' "$tmp/stats.$k"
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
  echo "round $k: plain $p coll/s (per CPU second), view $v coll/s (per second it had a CPU): ratio $r"
  [ -s "$tmp/stats.$k" ] && sed 's/^/  stats: /' "$tmp/stats.$k" | grep -vE '^  stats: #'
done
median=$(printf '%s\n' "${ratios[@]}" | sort -g | sed -n 3p)
check "at speed max the view computes within 10% of the engine alone (median ratio $median >= 0.90)" \
  "awk -v m=$median 'BEGIN { exit !(m >= 0.90) }'"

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
