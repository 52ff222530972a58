# SPDX-License-Identifier: GPL-3.0-or-later
# typos.sh — a mistake on a command line is refused at once, naming the
# argument, never taken for something else that then costs hours of
# compute (issue 24, item 3): a misspelt mode of a figure script (not an
# output folder), a word where a scenario expects a number.  Each ends
# with exit status 2 within a few seconds and makes no folder.
# Usage: bash typos.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
paper=$src/scenarios/paper

# absent NAME PATH...: nothing was made at PATH.
absent() {
  local name=$1 p
  shift
  for p in "$@"; do [ ! -e "$p" ] && ok || fail "$name: $p was made"; done
}

# Figure scripts: a word close to a mode is a misspelt mode, not OUTDIR.
expect_run err 10 "fig4.lua quik" 2 "unknown mode 'quik' \(did you mean 'quick'\?\)" "$paper/fig4.lua" quik
absent "fig4.lua quik" quik out/fig4
expect_run err 10 "fig1.lua smok" 2 "unknown mode 'smok' \(did you mean 'smoke'\?\)" "$paper/fig1.lua" smok
expect_run err 10 "compartments.lua smoke rign" 2 "unknown mode 'rign' \(did you mean 'ring'\?\)" \
  "$src/scenarios/compartments.lua" smoke rign
expect_run err 10 "fig4.lua: two output folders" 2 "two output folders, 'a/' and 'b/'" "$paper/fig4.lua" smoke a/ b/
absent "two output folders" a b
expect_run err 10 "fig4.lua --quick" 2 "unknown argument '--quick'" "$paper/fig4.lua" --quick

# The flagship's positional numbers.
expect_run err 10 "maxwell_demon.lua 100 3 abc" 2 \
  "argument 3 \(collisions_per_particle\) 'abc': expected a number >= 0" "$src/scenarios/maxwell_demon.lua" 100 3 abc
expect_run err 10 "maxwell_demon.lua 10.5" 2 "argument 1 \(N\) '10\.5': expected a whole number" \
  "$src/scenarios/maxwell_demon.lua" 10.5
expect_run err 10 "maxwell_demon.lua with a fifth word" 2 "unexpected argument 'x' \(this script takes at most 4" \
  "$src/scenarios/maxwell_demon.lua" 100 3 10 1 x
expect_run out 30 "maxwell_demon.lua 100 3 10 still runs" 0 "^# Maxwell demon: N = 100 " \
  "$src/scenarios/maxwell_demon.lua" 100 3 10

finish typos
