# watch_collapse.sh — lowering α cannot freeze the view (issue 10, point 1).
# At α = 0.50 the classroom's grains collapse (inelastic collapse: the
# collisions pile up while the clock stands still).  The view must either
# prevent it (the TC model on) so that t= keeps advancing, or pause and
# say so; then raising α back to 0.90 must get t= advancing again.  A
# scenario whose own α collapses must pause with the message, and space
# must get it going again.
# Usage: bash watch_collapse.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

stuck='stuck together'           # the words of the collapse message

# advances [SECONDS]: t= on the status line changes within SECONDS
# (default 3).  Returns 2 if the collapse message is shown instead.
advances() {
  local t0
  t0=$(stat 't=')
  wait_until "screen | grep -q '$stuck' || [ \"\$(stat 't=')\" != '$t0' ]" "${1:-3}" || return 1
  screen | grep -q "$stuck" && return 2
  return 0
}

start main -- --speed max "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
keys $(printf 'a %.0s' $(seq 40))
if wait_for '=0\.50 ' 10; then ok "40 presses of a bring α to 0.50"; else fail "α reaches 0.50"; fi

# Collapse came within a second or two at max speed before the fix: watch
# t= over 8 seconds (four windows of 2 s), or until the view says it paused.
outcome=running
for _ in 1 2 3 4; do
  sleep 2
  advances 3
  case $? in
    1) outcome=frozen; break ;;
    2) outcome=paused; break ;;
  esac
done
case $outcome in
  running) ok "at α = 0.50 the time keeps advancing (t=$(stat 't='))"
           check "the screen says the TC model is on (α=0.50 TC)" "screen | grep -q '=0\.50 TC'" ;;
  paused)  ok "at α = 0.50 the view paused and says why"
           check "the collapse pause shows PAUSED" "screen | grep -q 'PAUSED'" ;;
  *)       fail "at α = 0.50 the time stopped (t=$(stat 't=')) and nothing was said" ;;
esac

# Raise α back to the scenario's 0.90: the run must go on.
keys $(printf 'A %.0s' $(seq 40))
if wait_for '=0\.90 ' 10; then ok "40 presses of A bring α back to 0.90"; else fail "α back to 0.90"; fi
check "back at α = 0.90 the view is not paused" "wait_until '! screen | grep -q PAUSED' 5"
advances 5; r1=$?
check "back at α = 0.90 t= advances again (t=$(stat 't='))" '[ $r1 -eq 0 ]'
advances 5; r2=$?
check "... and keeps advancing (t=$(stat 't='))" '[ $r2 -eq 0 ]'
stop

# ** A scenario that collapses by itself ****************************** #
# Its own α is 0.5, so the view has no reason to turn TC on: the clock
# stops, and the view must notice it (within ~2 s), pause and say so.
cat > "$tmp/sticky.lua" <<EOF
local t = dofile("$scenarios/classroom.lua")
t.sim:set{ restitution = 0.5 }
return t
EOF
start sticky -- --speed max "$tmp/sticky.lua"
wait_for 'N=[0-9]+' 20 || fail "the sticky scenario draws"
if wait_for "$stuck" 20; then ok "a scenario that collapses: the view says the grains stuck together"
else fail "a scenario that collapses: no message within 20 s (t=$(stat 't='))"; fi
check "... and it is paused" "screen | grep -q PAUSED"
check "... and the message says what to press" "screen | grep -q 'space (or A)'"
keys Space
check "space runs it again" "wait_until '! screen | grep -q PAUSED' 5"
advances 5; r3=$?
check "after space t= advances (t=$(stat 't='))" '[ $r3 -eq 0 ]'
check "... with the TC model on (α=0.50 TC)" "screen | grep -q '=0\.50 TC'"
advances 5; r4=$?
check "... and keeps advancing (t=$(stat 't='))" '[ $r4 -eq 0 ]'
stop

finish
