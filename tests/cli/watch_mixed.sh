# SPDX-License-Identifier: GPL-3.0-or-later
# watch_mixed.sh — a cell of the large grains with two kinds of grain
# shows the mixture (issue 23, point 6): at 80x24, 380 grains in 28 x 14
# cells put two in many cells, and showing the heavier made the dense
# side (136 heavy, 119 light) look mostly heavy.  Now a cell of one kind
# shows its kind (H, L in ASCII) and a cell of both '&' (◐ in UTF-8),
# with the legend saying so.
# Usage: bash watch_mixed.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The box's cells: the rows between its top and bottom walls, inside them.
box() {
  screen | awk '/^\+/ { if (!n) w = index($0, "+ ") ; n++; next } n == 1 { print substr($0, 2, w - 2) }'
}
count() { box | tr -cd "$1" | wc -c; }

start main -- --ascii --view grains "$scenarios/classroom.lua" 380
T resize-window -t main -x 80 -y 24
drawn 80 24 || fail "the view draws at 80x24"
keys Space
wait_for PAUSED 20 || fail "space pauses"
check "the legend names the mixed cell ($(screen | grep -oE 'H heavy L light.*'))" "screen | grep -q 'H heavy L light & both'"
check "cells with both kinds show '&' ($(count '&') of them, $(count H) H, $(count L) L)" "[ $(count '&') -gt 10 ]"
check "... and cells of one kind still show it" "[ $(count H) -gt 10 ] && [ $(count L) -gt 10 ]"
stop

finish
