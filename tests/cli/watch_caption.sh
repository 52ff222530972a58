# SPDX-License-Identifier: GPL-3.0-or-later
# watch_caption.sh — a line for the class (issue 10): the scenario's
# `caption` shows whole on the row under the title at 80x24 and 120x36
# (classroom.lua has one, about ε); a longer one is cut at a word with
# …; a caption that is not a string is an error that says so.
# Usage: bash watch_caption.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"

row2() { screen | sed -n 2p; }
classroom_line='ε is 0 when both sides hold as many grains'

for size in 80x24 120x36; do
  start "c$size" -- "$scenarios/classroom.lua"
  T resize-window -t "c$size" -x "${size%x*}" -y "${size#*x}"
  drawn "${size%x*}" "${size#*x}" || fail "the view draws at $size"
  check "at $size the class line is under the title ($(row2))" "row2 | grep -q '$classroom_line'"
  check "at $size it is whole (ends with a word and a full stop)" "row2 | grep -qE '[a-z]\\. *\$'"
  check "at $size the box is still drawn below it" "screen | sed -n 3p | grep -q '^┌\\|^+'"
  stop
done

# A long caption at 80 columns: cut at a word, with an ellipsis.
long="This caption is much longer than eighty columns so that the view has to cut it somewhere, at a word boundary"
printf 'return { sim = demon.new{ species = { { name = "a", count = 5 } }, width = 10, height = 10 },\n  caption = "%s" }\n' \
  "$long" >"$tmp/long.lua"
start long -- "$tmp/long.lua"
T resize-window -t long -x 80 -y 24
drawn 80 24 || fail "the view draws at 80x24"
r=$(row2 | sed 's/^ *//; s/ *$//')
check "a long caption is cut with … ($r)" "printf '%s' \"\$r\" | grep -qE '[a-z]…\$'"
check "... at a word: what is shown is a start of the caption's words" \
  "case \"$long \" in \"\${r%…} \"*) true;; *) false;; esac"
stop

printf 'return { sim = demon.new{ species = { { name = "a", count = 5 } }, width = 10, height = 10 }, caption = 3 }\n' \
  >"$tmp/bad.lua"
start bad -- "$tmp/bad.lua"
wait_for 'caption: expected a string' 20
check "a caption that is not a string is an error" "screen | grep -q 'caption: expected a string'"
stop

finish
