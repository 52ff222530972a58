# SPDX-License-Identifier: GPL-3.0-or-later
# watch_small.sh — a terminal below 80x24 (issue 10, point 4): the view
# says so, the run pauses, and every key but q (and a resize, Ctrl-L) is
# ignored — a + pressed behind the "too small" screen used to add grains
# silently.  Growing the terminal again shows the run as it was, and q
# still quits while it is too small.
# Usage: bash watch_small.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

rows() { grep -cv '^#' "$tmp/eps.dat" 2>/dev/null; }

start main -- --record "$tmp/eps.dat" "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
n=$(stat 'N=')
alpha=$(value '=0\.')
T resize-window -t main -x 60 -y 20
if wait_for 'needs at least 80x24' 10; then ok "at 60x20 the view says it needs 80x24"; else fail "the too-small screen"; fi
check "... and that the run is paused" "screen | grep -q 'paused'"
# The record gets a row each frame the simulation advances: none now
# (counted from a frame after the small screen, over ten more frames).
frames_pass 1
r1=$(rows)
keys + + a a h ']' Space . s
frames_pass 10
r2=$(rows)
check "too small, the simulation does not advance (record rows $r1, then $r2 ten frames later)" '[ -n "$r1" ] && [ "$r1" = "$r2" ]'
check "... and the keys pressed are ignored (no message of theirs)" "! screen | grep -qE 'added|α|opening|saved'"
check "... and no snapshot was written" '! ls "$tmp"/snapshot-* >/dev/null 2>&1'

T resize-window -t main -x 120 -y 36
wait_for 'N=[0-9]+' 10 || fail "the view draws again at 120x36"
check "back at 120x36, + pressed at 60x20 did not add grains (N=$n, now $(stat 'N='))" '[ "$(stat "N=")" = "$n" ]'
check "... nor a change α ($alpha, now $(value '=0\.'))" '[ "$(value "=0\.")" = "$alpha" ]'
check "... nor h close the opening" "screen | grep -q 'opening: open'"
check "... and the run goes on (not paused)" "! screen | grep -q PAUSED"
r3=$(rows)
wait_until '[ "$(rows)" -gt "$r3" ]' 10
check "... and advances again (record rows $r3, then $(rows))" '[ "$(rows)" -gt "$r3" ]'

T resize-window -t main -x 60 -y 20
wait_for 'needs at least 80x24' 10
keys q
status=$(wait_exit 10)
check "q quits while the terminal is too small (status $status)" '[ "$status" = 0 ]'
stop

finish
