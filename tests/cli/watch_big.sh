# SPDX-License-Identifier: GPL-3.0-or-later
# watch_big.sh — the split in large type (issue 23, point 2): `b` shows
# "LEFT 29%" over "RIGHT 71%" in block letters the back row can read,
# as large as the terminal allows, with the counts they come from in a
# small line under them; `b` again gives back the box.  The big digits
# are read back here with a font of the test's own (3 x 5 pixels a
# digit, a pixel k columns wide), so the test checks what the class
# reads, not that some blocks were drawn.
# Usage: bash watch_big.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

# The rows of block letters ('#' in ASCII), the two lines of them.
blocks() { screen | grep -E '#{2,}' | grep -v '^N='; }
# decode LINE: the digits of the big line LINE (1 top, 2 bottom): each
# row of pixels sampled every k columns (k: the shortest run of '#', one
# pixel), letters 4 pixels apart, a digit's 15
# pixels matched against the font.
decode() {
  blocks | awk -v line="$1" '
    BEGIN {
      f["###|# #|# #|# #|###"] = 0; f[" # |## | # | # |###"] = 1; f["###|  #|###|#  |###"] = 2
      f["###|  #| ##|  #|###"] = 3; f["# #|# #|###|  #|  #"] = 4; f["###|#  |###|  #|###"] = 5
      f["###|#  |###|# #|###"] = 6; f["###|  #| # | # | # "] = 7; f["###|# #|###|# #|###"] = 8
      f["###|# #|###|  #|###"] = 9
    }
    { row[NR] = $0 }
    END {
      rows = NR / 2; per = rows / 5; first = (line - 1) * rows + 1
      start = 9999; k = 9999             # the leftmost pixel, the shortest run: one pixel
      for (i = first; i < first + rows; i++) {
        r = row[i]; at = index(r, "#"); if (at && at < start) start = at
        while (match(r, /#+/)) { if (RLENGTH < k) k = RLENGTH; r = substr(r, RSTART + RLENGTH) }
      }
      out = ""
      for (c = 0; c < 9; c++) {
        key = ""
        for (py = 0; py < 5; py++) {
          r = row[first + py * per]; s = ""
          for (px = 0; px < 3; px++) {
            ch = substr(r, start + (c * 4 + px) * k, 1); s = s (ch == "#" ? "#" : " ")
          }
          key = key (py ? "|" : "") s
        }
        if (key in f) out = out f[key]
      }
      print out
    }'
}
shares() { screen | grep -oE 'left n=[0-9]+  \|  right n=[0-9]+  \|  N=[0-9]+' | grep -oE '[0-9]+' | tr '\n' ' '; }

# 420 grains break the symmetry from the start: two different shares,
# so that the two lines are told apart.
start main -- --ascii --speed max "$scenarios/classroom.lua" 420
T resize-window -t main -x 80 -y 24
drawn 80 24 || fail "the view draws at 80x24"
wait_until "awk -v e=\"\$(stat 'eps=')\" 'BEGIN { exit !(e * e > 0.01) }'" 60 || fail "one side fills up (eps=$(stat 'eps='))"
keys Space
wait_for PAUSED 20 || fail "space pauses (the split holds still while it is read)"
keys b
check "b shows the split in large type, the counts under it" "wait_for 'left n=[0-9]+  \\|  right n=' 20"
read -r nl nr n <<<"$(shares)"
want_l=$(awk -v l="$nl" -v n="$n" 'BEGIN { printf "%d", int(100 * l / n + 0.5) }')
want_r=$((100 - want_l))
got_l=$(decode 1) got_r=$(decode 2)
check "the top line reads LEFT $want_l% (read: $got_l; left n=$nl of $n)" "[ '$got_l' = '$want_l' ]"
check "the bottom line reads RIGHT $want_r% (read: $got_r)" "[ '$got_r' = '$want_r' ]"
rows_small=$(blocks | wc -l)
check "the letters are at least 10 rows tall at 80x24 (got $rows_small)" "[ $rows_small -ge 10 ]"

T resize-window -t main -x 200 -y 60
drawn 200 60 || fail "the view draws at 200x60"
rows_large=$(blocks | wc -l)
check "at 200x60 the letters grow with the terminal ($rows_small -> $rows_large rows)" \
  "[ $rows_large -ge $((2 * rows_small)) ]"
check "... and still read LEFT $want_l% | RIGHT $want_r% ($(decode 1) | $(decode 2))" \
  "[ \"\$(decode 1)\" = '$want_l' ] && [ \"\$(decode 2)\" = '$want_r' ]"

keys b
check "b again gives back the box and the compartments" "wait_for 'left  n=[0-9]+' 20 && ! screen | grep -q 'back to the box'"
keys '?'
check "the help lists b" "wait_for 'large type' 20"
stop

finish
