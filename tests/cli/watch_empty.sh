# SPDX-License-Identifier: GPL-3.0-or-later
# watch_empty.sh — no grains, no collapse (issue 23, point 4).  Fewer than
# two grains cannot collide, so they cannot stick together: `-` pressed
# sixty times (down to N = 0) used to make the view pause with "the grains
# stuck together (inelastic collapse)" after two seconds of frames in
# which the clock stood still, and resuming turned the TC model on with no
# grains at all.  The view must say "no grains" instead, keep running, and
# leave the TC model alone.
# Usage: bash watch_empty.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

stuck='stuck together'           # the words of the collapse message
# Rows of the --record file at N = 0: one a frame (a frame lasts 0.1 s
# at least), so 30 of them are 3 s of frames, more than the 2 s after
# which a clock standing still is taken for a collapse.
empty_rows() { awk '!/^#/ && $3 == 0 { n++ } END { print n + 0 }' "$tmp/eps.dat" 2>/dev/null; }

start main -- --record "$tmp/eps.dat" "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
keys $(printf -- '- %.0s' $(seq 60))
if wait_for '^N=0 ' 20; then ok "sixty presses of - take N to 0"; else fail "N reaches 0 (N=$(stat 'N='))"; fi
if wait_until "screen | grep -q '$stuck' || [ \$(empty_rows) -ge 30 ]" 60; then
  ok "the view goes on at N = 0 ($(empty_rows) frames recorded)"
else
  fail "the view stopped recording frames at N = 0 ($(empty_rows) frames)"
fi
check "at N = 0 no collapse is reported" "! screen | grep -q '$stuck'"
check "... the view is not paused" "! screen | grep -q PAUSED"
check "... the box says there are no grains" "screen | grep -q 'no grains: + adds some'"
check "... and the TC model is not on (α=0.90 with no TC)" "screen | grep -qE '=0\.90 ' && ! screen | grep -q '0\.90 TC'"
keys Space
wait_for '^. paused \(space runs' 10 || fail "space pauses at N = 0 (as it does with grains)"
check "space at N = 0 only pauses (no grains shaken loose, no TC)" "! screen | grep -qE 'shook|TC model is on'"
keys Space
wait_until '! screen | grep -q PAUSED' 10 || fail "space runs again"

# Grains again: the box no longer says so, and still nothing collapsed.
keys +
if wait_for '^N=2 ' 10; then ok "+ at N = 0 adds one grain of each species"; else fail "+ at N = 0 (N=$(stat 'N='))"; fi
check "... and the box no longer says there are none" "wait_until \"! screen | grep -q 'no grains: '\" 5"
check "... and still no collapse" "! screen | grep -q '$stuck'"
stop

finish
