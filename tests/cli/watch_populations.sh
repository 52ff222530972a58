# SPDX-License-Identifier: GPL-3.0-or-later
# watch_populations.sh — the populations over time (issue 10): besides
# ε(t), a strip chart of N_left and N_right with a time axis in
# collisions per particle, n switching it to one pair of lines per
# species, and a y scale on the histogram — at 80x24, nothing cut
# mid-word.  ASCII, so that the rows can be read with grep.
# Usage: bash watch_populations.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The row after the one matching $1 (e.g. the chart under its legend).
row_after() { screen | awk -v re="$1" '$0 ~ re { getline; print; exit }'; }
# The side panel's part of a row: from the column where "left  n=" starts.
side() { cut -c"$(screen | awk '/left +n=/ { print index($0, "left  n="); exit }')"-; }
# The time axis: the row that names the unit, under the populations.
axis() { screen | grep -E 'coll/part *$' | grep -vE '^N=' | head -1; }

start main -- --ascii "$scenarios/classroom.lua"
wait_for '^N=' 20 || fail "the view draws"
T resize-window -t main -x 80 -y 24
wait_until '[ "$(screen | wc -l)" -eq 24 ] && screen | grep -q "^N="' 20 || fail "the view draws at 80x24"
# Until the axis shows its three labels (the first frame's, the middle,
# the right edge).
wait_until "axis | side | grep -qE '^ *[0-9]+ .* [0-9]+ coll/part *$'" 30 || fail "the charts fill up"

check "the populations chart is there with its legend, whole (N(t) * left o right)" \
  "screen | grep -qE 'N\(t\) +\* left +o right *$'"
check "its y scale: the largest and smallest population shown, left of the chart" \
  "row_after 'N\\(t\\)' | side | grep -qE '^ *[0-9]{2,3} '"
check "the time axis in collisions per particle under it ($(axis | side))" \
  "axis | side | grep -qE '^ *[0-9]+ .* [0-9]+ coll/part *$'"
# The axis spans the whole run: from its first frame to a round number
# at or past now, at most half as far again (issue 23, point 1).
shot=$(screen)          # one screen for the three numbers: the next frame moves them on
col=$(awk '/left +n=/ { print index($0, "left  n="); exit }' <<<"$shot")
row=$(grep -E 'coll/part *$' <<<"$shot" | grep -vE '^N=' | head -1)
first=$(cut -c"${col:-1}"- <<<"$row" | grep -oE '^ *[0-9]+' | tr -d ' ')
newest=$(grep -oE '[0-9]+ coll/part' <<<"$row" | grep -oE '^[0-9]+')
now=$(grep -E '^N=' <<<"$shot" | grep -oE '(coll/part|c/p)=[0-9]+' | cut -d= -f2)   # c/p: the short form
check "the axis spans the run: from its start ($first) to a round number past now ($newest, status $now)" \
  "[ -n \"$newest\" ] && awk -v s=${first:-0} -v a=$newest -v b=${now:-0} 'BEGIN { exit !(a >= b - 1 && a - s <= 1.5 * (b - s) + 10) }'"
check "the histogram has a y scale: the tallest column's share of the samples" \
  "row_after 'histogram of' | side | grep -qE '^ *[0-9.]+% '"

keys n
wait_for 'N\(t\) by species' 10 || fail "n switches the chart to species"
check "n: the legend names each species, left and right, whole" \
  "screen | grep -qE 'N\(t\) by species: @ heavy o light +right \\. *$'"
check "n says what it did" "screen | grep -qE '» n: populations by species|> n: populations by species'"
keys n
wait_for 'N\(t\) +\* left +o right *$' 10 || fail "n again: back to all grains"
check "n again: back to both compartments in all" "screen | grep -qE 'N\(t\) +\* left +o right'"

# On the key bar at 80 columns, and in the help.
check "n is on the 80x24 key bar" "screen | awk '/^N=[0-9]/ { on = 1; next } on' | grep -qE '(^| )n[A-Z]'"
keys '?'
wait_for 'demon watch: keys' 10 || fail "? opens the help"
check "the help lists n" "screen | grep -qE ' n +the populations chart: in all / by species'"
keys x
stop

finish
