# watch_markers.sh — one marker per burst of changes in the ε(t) chart
# (issue 10, point 5): the lesson's "press a ten times" must draw one
# dotted line, not ten.  Changes less than a second apart share a marker;
# a change after a pause of more than a second gets its own.
# ASCII pictures, so that a marker is one column of '.' (the chart's top
# row is ε = +½, where the curves seldom go).
# Usage: bash watch_markers.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The marker dots ('.') in the chart's top row: the line after the
# legend, right of its "+.5" label (a run far from symmetric may put a
# point of its own, '*', '@' or 'o', in that row too: not counted).
markers() {
  screen | awk '/eps\(t\)/ { getline; sub(/.*\+\.5/, ""); gsub(/[^.]/, ""); print length($0); exit }'
}

start main -- --ascii "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
check "no marker before any change ($(markers))" '[ "$(markers)" = 0 ]'

# Ten presses as a teacher makes them: one every 0.2 s, over two seconds
# (some twenty frames: each press used to draw a marker of its own).
for _ in $(seq 10); do keys a; sleep 0.2; done
wait_for 'alpha=0\.80' 5 || fail "ten a bring α to 0.80"
sleep 0.3
check "ten a presses make one marker (got $(markers))" '[ "$(markers)" = 1 ]'

# A change 1.5 s later is a new burst.
sleep 1.5
keys A
sleep 0.5
check "a change after a pause of 1.5 s makes a second marker (got $(markers))" '[ "$(markers)" = 2 ]'
stop

finish
