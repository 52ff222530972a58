# SPDX-License-Identifier: GPL-3.0-or-later
# watch_picture.sh — the picture chosen by the size and N (issue 23,
# point 6): until v is pressed, one character a grain while the box has
# 2 to 8 cells a grain, the density where grains would crowd (under 2)
# or be specks in an empty box (over 8: at 200x60 the lesson's 260
# grains inked one cell in 18), and grains whatever the size below 48
# grains (four times the density's 12-grain average: fewer is noise).
# So the class sees the gas at every size: from 48 grains on the picture
# inks a tenth of the box at least; below, each grain is a glyph.
# classroom.lua at 200x60, 160x48, 120x36, 100x30 and 80x24; + at 160x48
# turns the density into grains (260 -> 346 grains, 2592 cells); 30
# grains at 200x60 stay grains.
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

# at_size W H N [ARGS]: classroom.lua (with ARGS) in a terminal of W x H
# from its first frame, paused (a running view's capture can catch a
# grain in its old cell and its new one, and a resized one the old
# screen): the picture is the rule's and inks a tenth of the box (from
# 48 grains on; below, a cell a grain but for the few that share one),
# both read from one screen.  KEYS (each making N=...) before reading.
at_size() {
  local want got ink bw bh w=$1 h=$2 n=$3
  shift 3
  SIZE=${w}x$h start "s$w" -- "$scenarios/classroom.lua" "$@"
  drawn "$w" "$h" || { fail "the view draws at ${w}x$h"; stop; return; }
  keys Space
  wait_for PAUSED 20 || fail "space pauses"
  for k in ${KEYS:-}; do
    keys "${k%%=*}"
    wait_for "^N=${k#*=} " 20 || fail "${k%%=*} makes N=${k#*=}"
  done
  wait_for "^N=$n .*PAUSED" 20 || { fail "the view shows N=$n paused at ${w}x$h"; stop; return; }
  read -r bw bh < <(box_size)
  want=$(expected "$n" $((bw * bh)))
  got=$(picture)
  ink=$(inked)
  check "${w}x$h, N=$n: box ${bw}x${bh} ($((bw * bh)) cells): the $want ($got)" '[ "$got" = "$want" ]'
  if [ "$n" -ge 48 ]; then
    check "${w}x$h, N=$n: the picture inks a tenth of the box ($ink of $((bw * bh)) cells)" \
      "[ $((10 * ink)) -ge $((bw * bh)) ]"
  else
    check "${w}x$h, N=$n: a glyph a grain ($ink glyphs)" "[ $ink -le $n ] && [ $((10 * ink)) -ge $((9 * n)) ]"
  fi
  stop
}

for size in "200 60" "160 48" "120 36" "100 30" "80 24"; do
  at_size $size 260
done
# + at 160x48: 286, 314, then 346 grains: 7.5 cells a grain, grains.
KEYS="+=286 +=314 +=346" at_size 160 48 346
at_size 200 60 30 30

finish
