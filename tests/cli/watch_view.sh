# SPDX-License-Identifier: GPL-3.0-or-later
# watch_view.sh — the projector pictures (issue 10): v cycles the box
# between dots (braille), large grains (one character cell a grain) and
# density (cells shaded by local packing); the default is large grains
# when the box has at least two cells a grain, else density (classroom.lua
# at 120x36: grains; at 80x24: density); in the large-grains view the
# glyphs in the box are one per occupied cell; v is one of watch's keys;
# --view dots|grains|density chooses the picture from the start.
# Usage: bash watch_view.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/watch_lib.bash"
[ -n "$utf8" ] || { echo "FAIL: this test needs a UTF-8 locale"; exit 1; }
export LC_ALL=$utf8                 # bash counts characters, not bytes

# Glyphs of the large-grains view in the box, and braille / shades.
grains_in_box() { local b t; b=$(box); t=${b//[^●○◐]/}; echo ${#t}; }
braille_in_box() { box | LC_ALL=C grep -c $'\xe2[\xa0-\xa3]'; }
shades_in_box() { local b t; b=$(box); t=${b//[^░▒▓█]/}; echo ${#t}; }
legend() { screen | grep -oE '(picture: [a-z ,]+|● [a-z]+ ○ [a-z]+|packing [^│]*)' | head -1; }

# ** The default at 120x36 (classroom.lua, 260 grains) ************** #
start big -- "$scenarios/classroom.lua"
T resize-window -t big -x 120 -y 36
wait_until '[ "$(screen | wc -l)" -eq 36 ] && screen | grep -q "^N=260"' 20 || fail "the view draws at 120x36"
keys Space
wait_for PAUSED 10
read -r bw bh < <(box_size)
check "at 120x36 the box is ${bw}x${bh} cells: more than 2 a grain" '[ $((bw * bh)) -ge 520 ]'
check "at 120x36 the default is large grains ($(grains_in_box) glyphs, $(braille_in_box) braille rows)" \
  '[ "$(grains_in_box)" -gt 100 ] && [ "$(braille_in_box)" -eq 0 ]'
g=$(grains_in_box)
check "large grains: at most N=260 glyphs, most grains visible ($g)" '[ "$g" -le 260 ] && [ "$g" -ge 200 ]'
check "the legend names the glyphs ($(legend))" "screen | grep -q '● heavy ○ light'"
check "the key bar lists v" "screen | tail -2 | grep -qE '(^| )vView'"

# ** v cycles the picture ******************************************** #
before=$(box)
keys v
wait_until '[ "$(box)" != "$before" ]' 10
check "v changes the picture (the box area differs)" '[ "$(box)" != "$before" ]'
check "v: density, cells shaded ($(shades_in_box) shaded cells, no grain glyphs)" \
  '[ "$(shades_in_box)" -gt 50 ] && [ "$(grains_in_box)" -eq 0 ]'
check "the density legend gives the packing ($(legend))" "screen | grep -qE 'packing +░ *[0-9.]+%'"
check "v says what it shows" "screen | grep -q 'v: density'"
keys v
wait_until '[ "$(braille_in_box)" -gt 5 ]' 10
check "v again: dots, braille ($(braille_in_box) rows)" '[ "$(braille_in_box)" -gt 5 ] && [ "$(grains_in_box)" -eq 0 ]'
keys v
wait_until '[ "$(grains_in_box)" -gt 100 ]' 10
check "v a third time: large grains again ($(grains_in_box) glyphs)" '[ "$(grains_in_box)" -gt 100 ] && [ "$(grains_in_box)" = "$g" ]'
keys '?'
wait_for 'demon watch: keys' 10
check "the help lists v" "screen | grep -qE 'v +the picture: dots, large grains, density'"
keys x
stop

# ** The default at 80x24: too few cells for a grain each: density *** #
start small -- "$scenarios/classroom.lua"
T resize-window -t small -x 80 -y 24
drawn 80 24 && wait_for '^N=260' 10 || fail "the view draws at 80x24"
read -r bw bh < <(box_size)
check "at 80x24 (box ${bw}x${bh}, under 2 cells a grain) the default is density" \
  '[ $((bw * bh)) -lt 520 ] && [ "$(shades_in_box)" -gt 20 ] && [ "$(grains_in_box)" -eq 0 ]'
stop

# ** One glyph per occupied cell: counted against a snapshot ********* #
# No separator, so a grain's cell is (x / 80 * width, (80 - y) / 80 * height).
cat >"$tmp/few.lua" <<'LUA'
return demon.new{
  species = { { name = "heavy", mass = 3, count = 20 }, { name = "light", mass = 1, count = 20 } },
  width = 80, height = 80, restitution = 0.9,
  walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } }, seed = 3,
}
LUA
start few -- "$tmp/few.lua"
T resize-window -t few -x 120 -y 36
wait_until '[ "$(screen | wc -l)" -eq 36 ] && screen | grep -q "^N=40"' 20
keys Space
wait_for PAUSED 10
keys s
wait_until "[ -s $tmp/snapshot-1.dat ]" 10
wait_for 'saved .*snapshot-1\.dat' 10 || fail "s says it saved snapshot-1.dat"
read -r bw bh < <(box_size)
cells=$(awk -v w="$bw" -v h="$bh" '!/^#/ {
  cx = int($1 / 80 * w); cy = int((80 - $2) / 80 * h)
  if (cx >= w) cx = w - 1; if (cy >= h) cy = h - 1
  seen[cx " " cy] = 1 } END { n = 0; for (c in seen) n++; print n }' "$tmp/snapshot-1.dat")
g=$(grains_in_box)
check "large grains: $g glyphs for the $cells occupied cells of 40 grains" '[ "$g" -eq "$cells" ] && [ "$g" -le 40 ]'
[ "$cells" -eq 40 ] && check "no two grains share a cell: 40 glyphs" '[ "$g" -eq 40 ]'
stop

# ** v is watch's own ************************************************ #
printf 'return { sim = demon.new{ species = { { name = "a", count = 5 } }, width = 10, height = 10 },\n  keys = { v = function() end } }\n' >"$tmp/vkey.lua"
start vkey -- "$tmp/vkey.lua"
wait_for "one of watch's own" 20
check "a scenario may not take v" "screen | grep -qE \"one of watch's own.* v\""
stop

# ** --view: the picture from the start ****************************** #
# At 100x30 with 260 grains the size would choose large grains.
start dots -- --view dots "$scenarios/classroom.lua"
wait_for '^N=260' 20 || fail "the view draws"
check "--view dots: braille dots from the start ($(braille_in_box) rows, $(grains_in_box) glyphs)" \
  '[ "$(braille_in_box)" -gt 5 ] && [ "$(grains_in_box)" -eq 0 ] && legend | grep -q "a dot a grain"'
stop
start dens -- --view density "$scenarios/classroom.lua"
wait_for '^N=260' 20 || fail "the view draws"
check "--view density: shaded cells from the start ($(shades_in_box))" \
  '[ "$(shades_in_box)" -gt 20 ] && legend | grep -q "packing"'
stop
"$demon" watch --view stars "$scenarios/classroom.lua" >"$tmp/out" 2>&1 </dev/null
st=$?
check "--view stars: a usage error (2) naming what it takes" \
  "[ $st = 2 ] && grep -q -- '--view needs dots, grains or density, got: stars' $tmp/out"

finish
