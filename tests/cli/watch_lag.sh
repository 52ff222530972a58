# SPDX-License-Identifier: GPL-3.0-or-later
# watch_lag.sh — when the computer cannot give the speed asked for, the
# status line says what it gets (issue 10, point 6):
# `speed 10000/s (getting 490/s)`.  2000 grains at 10000 collisions per
# particle per second would need 10^7 collisions a second: no computer
# here gives that.  At a speed it reaches (1/s), nothing more is said.
# Usage: bash watch_lag.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The collisions a second on the status line, as a whole number (1.3k: 1300).
rate() { screen | grep -E '^N=' | grep -oE '[0-9.]+[kMG]? coll/s' | awk '{ v = $1 + 0
  if ($1 ~ /k$/) v *= 1e3; if ($1 ~ /M$/) v *= 1e6; if ($1 ~ /G$/) v *= 1e9; printf "%d\n", v }'; }
getting() { screen | grep -E '^N=' | grep -oE 'getting [0-9.]+/s' | grep -oE '[0-9.]+'; }

start lag -- --speed 10000 "$scenarios/classroom.lua" 2000
T resize-window -t lag -x 120 -y 36
wait_for 'N=2000' 30 || fail "2000 grains draw"
if wait_for 'speed 10000/s \(getting [0-9.]+/s\)' 10; then
  ok "far above what the computer gives, the status says what it gets (getting $(getting)/s)"
else
  fail "no 'getting' on the status line at speed 10000/s with N=2000"
fi
check "... which is less than asked (got $(getting))" \
  '[ -n "$(getting)" ] && awk -v g="$(getting)" "BEGIN { exit !(g > 0 && g < 9000) }"'
keys Space
wait_for PAUSED 5
check "paused, it says nothing of what it gets" "wait_until '! screen | grep -q getting' 3"
stop

start slow -- --speed 1 "$scenarios/classroom.lua"
T resize-window -t slow -x 120 -y 36
wait_for 'N=260' 20 || fail "the slow one draws"
# The status line's coll/s is measured over half a second of running, as
# what it gets is: once it shows a rate, the view has judged the speed.
wait_until '[ "$(rate)" -gt 0 ] 2>/dev/null' 30 || fail "at 1/s the status line shows a rate"
# A speed it reaches: the status line says nothing more.  Waited for: on
# a loaded machine a half second in which the view waited for a CPU can
# measure less than 85% of the speed, and the status says so, truly.
status_says() { local l; l=$(screen | grep -E '^N='); grep -q "$1" <<<"$l" && ! grep -q getting <<<"$l"; }
check "at a speed it reaches (1/s) there is no 'getting' ($(rate) coll/s)" "wait_until 'status_says \"speed 1/s\"' 30"
# The rate at 1/s, read before the speed changes: read after, it could
# already be the first one at 10/s (a loaded machine answers the wait
# for "speed 10/s" later than the view measures half a second), and no
# later rate is three times that.
r1=$(rate)
keys '>' '>' '>'
wait_for 'speed 10/s' 10 || fail "> > > raise the speed to 10/s"
# A change of speed starts the measurement afresh (coll/s back to 0):
# wait for the first rate measured at 10/s, well above the 1/s one's.
wait_until '[ "$(rate)" -gt $((r1 * 3)) ] 2>/dev/null' 30 || fail "at 10/s a rate is measured ($(rate) coll/s)"
check "... nor after raising it to 10/s ($(rate) coll/s)" "wait_until 'status_says \"speed 10/s\"' 30"
stop

finish
