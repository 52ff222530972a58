# SPDX-License-Identifier: GPL-3.0-or-later
# watch_history.sh — the charts keep the whole run (issue 23, point 1):
# ε(t) and N(t) span from the run's first point to now (older history
# compressed, not scrolled away), the time axis in collisions per
# particle starts where the run did, a change is a column through both
# charts labelled with what it did (+26, alpha 0.88), and N(t) is drawn
# from 0 to N, so two equal sides are two lines together at N/2.
# The chart of the old view was one point a frame, newest at the right:
# at 100 x 30 in ASCII about 50 frames, so 90 frames later the change
# had scrolled away.  The test waits for those frames on coll/part (a
# frame at 100/s computes 10 collisions per particle at most), not for
# seconds.
# Usage: bash watch_history.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

cpp() { screen | grep -E '^N=[0-9]' | grep -oE '(coll/part|c/p)=[0-9.]+' | head -1 | cut -d= -f2; }
# Rows of the charts: the one after a legend; the bottom one of each.
# (The labels are on the chart's top or bottom row, whichever hides less
# of the curves, right of their column or, near the right edge, left.)
eps_rows() { side | awk '/^N\(t\)/ { exit } on { print } /^eps\(t\)/ { on = 1 }'; }
# (eps_bottom and pop_bottom read the side panel given, or a new one.)
eps_bottom() { grep -E '^-\.5 ' <<<"${1:-$(side)}" | head -1; }
pop_top() { side | awk '/^N\(t\)/ { getline; print; exit }'; }
pop_bottom() { awk '/^N\(t\)/ { getline; while ($0 !~ /^  0( |$)/ && (getline) > 0) {}; print; exit }' <<<"${1:-$(side)}"; }
# The time axis: its first number (the left edge, collisions per particle).
axis_first() { side | grep -E 'coll/part *$' | grep -oE '^ *[0-9]+' | tr -d ' '; }
# Columns of '|' in a row of the charts, right of its axis label.
bars_at() { awk '{ for (i = 5; i <= length($0); i++) if (substr($0, i, 1) == "|") printf "%d ", i }'; }

start main -- --ascii "$scenarios/classroom.lua"
wait_for 'N=[0-9]+' 20 || fail "the screen draws"
wait_for 'coll/part *$' 20 || fail "the time axis shows"
n0=$(stat 'N=')
check "N(t) is drawn from 0 to N: $n0 at the top ($(pop_top | cut -c1-4))" \
  "pop_top | grep -qE '^ *$n0( |$)' && pop_bottom | grep -qE '^  0( |$)'"

keys +
wait_for '\+: added' 20 || fail "+ adds grains"
at_plus=$(cpp)
n1=$(stat 'N=')
check "the change is labelled with what it did: +$((n1 - n0))" \
  "wait_until \"eps_rows | grep -qF -- '+$((n1 - n0))'\" 20"
check "N(t)'s scale follows N up to $n1" "wait_until \"pop_top | grep -qE '^ *$n1( |$)'\" 20"

# 90 frames or more: 900 collisions per particle at 100/s.
wait_until "awk -v c=\"\$(cpp)\" -v c0='$at_plus' 'BEGIN { exit !(c >= c0 + 900) }'" 120 ||
  fail "the run goes on 900 coll/part (at $(cpp))"
check "90 frames later the change is still on the chart, labelled" "eps_rows | grep -qF -- '+$((n1 - n0))'"
first=$(axis_first)
check "the time axis starts where the run did ($first < $at_plus)" \
  "[ -n '$first' ] && awk -v a='$first' -v b='$at_plus' 'BEGIN { exit !(a < b) }'"
# Both rows from one screen, and a screen whose frame is whole: the
# history compresses as it fills (a column moves one to the left), and a
# capture in the middle of a frame can hold the ε chart of one frame and
# the N chart of the last.
same_column() {
  local s
  s=$(side)
  eb=$(eps_bottom "$s" | bars_at) pb=$(pop_bottom "$s" | bars_at)
  [ -n "$eb" ] && [ "$eb" = "$pb" ]
}
check "the marker is a column through both charts" 'wait_until same_column 20'
echo "  (eps: $eb; N: $pb)"

# Lowering alpha twice in a burst: one marker, labelled with where it
# went.  The two a's in one write, so that they reach the view within a
# frame or two: a wait between them is of frames the running view goes
# on drawing, ten of them (a new burst) on a loaded machine.
keys a a
wait_for 'alpha=0\.88 ' 20 || fail "a twice lowers alpha by 0.02"
check "a burst of two a's: one marker 'alpha 0.88'" "wait_until \"eps_rows | grep -qF 'alpha 0.88'\" 20"
check "... and no marker for the first alone" "! eps_rows | grep -qF 'alpha 0.89'"
stop

finish
