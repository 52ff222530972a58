# watch_collapse.sh — lowering α cannot freeze the view (issue 10, point 1).
# At α = 0.50 the classroom's grains collapse (inelastic collapse: the
# collisions pile up while the clock stands still).  The view must either
# prevent it (the TC model on) so that t= keeps advancing, or pause and
# say so; then raising α back to 0.90 must get t= advancing again.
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
           check "the screen says the TC model is on" "screen | grep -q 'TC'" ;;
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

finish
