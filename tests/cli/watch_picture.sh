# SPDX-License-Identifier: GPL-3.0-or-later
# watch_picture.sh — the picture chosen by the size and N (issue 23,
# point 6): until v is pressed, one character a grain while the box has
# 2 to 8 cells a grain, the density where grains would crowd (under 2)
# or be specks in an empty box (over 8: at 200x60 the lesson's 260
# grains inked one cell in 18), and grains whatever the size below 48
# grains (four times the density's 12-grain average: fewer is noise).
# So the class sees the gas at every size: from 48 grains on the picture
# inks a tenth of the box at least; below, each grain is a glyph.  classroom.lua at 200x60, 160x48, 120x36, 100x30 and
# 80x24; + at 160x48 turns the density into grains (260 -> 346 grains,
# 2592 cells); 30 grains at 200x60 stay grains.
# Usage: bash watch_picture.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"
[ -n "$utf8" ] || { echo "FAIL: this test needs a UTF-8 locale"; exit 1; }
export LC_ALL=$utf8                 # bash counts characters, not bytes

# The picture the legend names: grains, density or dots.
picture() {
  local s
  s=$(screen)
  if grep -q 'a grain a cell' <<<"$s"; then echo grains
  elif grep -qE 'packing +░' <<<"$s"; then echo density
  elif grep -q 'a dot a grain' <<<"$s"; then echo dots
  fi
}
# What the rule asks for N grains in a box of C cells.
expected() {
  local n=$1 c=$2
  if [ "$n" -lt 48 ] || { [ $((2 * n)) -le "$c" ] && [ $((8 * n)) -ge "$c" ]; }; then echo grains; else echo density; fi
}
inked() { local b t; b=$(box); t=${b//[^●○◐░▒▓█]/}; echo ${#t}; }

# at_size W H N: the picture at W x H with N grains is the rule's and
# inks a tenth of the box (from 48 grains on; below, a cell a grain
# but for the few that share one); both read from one screen.
at_size() {
  local want got ink bw bh
  T resize-window -t "$session" -x "$1" -y "$2"
  drawn "$1" "$2" && wait_for "^N=$3 " 20 || { fail "the view draws at $1x$2 with N=$3"; return; }
  wait_until '[ -n "$(picture)" ]' 20
  read -r bw bh < <(box_size)
  want=$(expected "$3" $((bw * bh)))
  got=$(picture)
  ink=$(inked)
  check "$1x$2, N=$3: box ${bw}x${bh} ($((bw * bh)) cells): the $want ($got)" '[ "$got" = "$want" ]'
  if [ "$3" -ge 48 ]; then
    check "$1x$2, N=$3: the picture inks a tenth of the box ($ink of $((bw * bh)) cells)" \
      "[ $((10 * ink)) -ge $((bw * bh)) ]"
  else
    check "$1x$2, N=$3: a glyph a grain ($ink glyphs)" "[ $ink -le $3 ] && [ $((10 * ink)) -ge $((9 * $3)) ]"
  fi
}

start lesson -- "$scenarios/classroom.lua"
for size in "200 60" "160 48" "120 36" "100 30" "80 24"; do
  at_size $size 260
done
check "at 200x60 the lesson's 260 grains are shown as the density" \
  'T resize-window -t lesson -x 200 -y 60 && drawn 200 60 && wait_until "[ \"\$(picture)\" = density ]" 20'

# + at 160x48: 286, 314, then 346 grains: 7.5 cells a grain, grains.
T resize-window -t lesson -x 160 -y 48
drawn 160 48 || fail "the view draws at 160x48"
for n in 286 314 346; do
  keys +
  wait_for "^N=$n " 20 || fail "+ makes N=$n"
done
at_size 160 48 346
stop

start few -- "$scenarios/classroom.lua" 30
at_size 200 60 30
stop

finish
