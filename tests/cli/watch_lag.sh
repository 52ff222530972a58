# watch_lag.sh — when the computer cannot give the speed asked for, the
# status line says what it gets (issue 10, point 6):
# `speed 10000/s (getting 490/s)`.  2000 grains at 10000 collisions per
# particle per second would need 10^7 collisions a second: no computer
# here gives that.  At a speed it reaches (1/s), nothing more is said.
# Usage: bash watch_lag.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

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
sleep 2
check "at a speed it reaches (1/s) there is no 'getting'" "! screen | grep -q getting"
keys '>' '>' '>'
sleep 1.5
check "... nor after raising it to 10/s" "screen | grep -q 'speed 10/s' && ! screen | grep -q getting"
stop

finish
