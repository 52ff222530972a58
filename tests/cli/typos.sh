# SPDX-License-Identifier: GPL-3.0-or-later
# typos.sh — a mistake on a command line is refused at once, naming the
# argument, never taken for something else that then costs hours of
# compute (issue 24, item 3): a misspelt mode of a figure script (not an
# output folder) and a misspelt word given to any scenario, a word where
# a scenario expects a number, a range without its step, a key given
# twice, a key the script does not take (did you mean?), a missing
# script, more than 1000 tasks without --yes.  Each ends with exit status
# 2 before any run starts and makes no folder.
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

# Every script of scenarios/ (found, not listed: a new script cannot be
# left out): a misspelt word and a misspelt key are refused at once, in
# one line naming the word, exit status 2, and before any compute starts —
# checked by a condition, not a clock: demon.new (every run starts there)
# is replaced by a trap that would exit 9, and no sweep's folder is made.
trap_new='demon.new = function() io.stderr:write("COMPUTE STARTED\n") os.exit(9) end'
scripts=$(cd "$src/scenarios" && find . -name '*.lua' | sed 's|^\./||' | sort)
[ "$(echo "$scripts" | wc -l)" -ge 17 ] && ok || fail "only $(echo "$scripts" | wc -l) scripts found in scenarios/"
for name in $scripts; do
  f=$src/scenarios/$name
  for typo in quik zzkey=1; do
    expect_run err 10 "$name $typo" 2 "^demon: ${name##*/}: .*'${typo%=*}'" -e "$trap_new" "$f" "$typo"
    [ "$(wc -l <"$tmp/err")" -eq 1 ] && ok || fail "$name $typo: $(wc -l <"$tmp/err") lines on stderr, expected 1"
    absent "$name $typo" quik
    [ ! -d out ] && ok || fail "$name $typo: a folder out/ was made"
  done
done
expect_run err 10 "cascade.lua stagse=3" 2 "unknown key 'stagse' \(did you mean 'stages'\?\)" \
  "$src/scenarios/cascade.lua" stagse=3

# The flagship's positional numbers.
expect_run err 10 "maxwell_demon.lua 100 3 abc" 2 \
  "argument 3 \(collisions_per_particle\) 'abc': expected a number >= 0" "$src/scenarios/maxwell_demon.lua" 100 3 abc
expect_run err 10 "maxwell_demon.lua 10.5" 2 "argument 1 \(N\) '10\.5': expected a whole number" \
  "$src/scenarios/maxwell_demon.lua" 10.5
expect_run err 10 "maxwell_demon.lua with a fifth word" 2 "unexpected argument 'x' \(this script takes at most 4" \
  "$src/scenarios/maxwell_demon.lua" 100 3 10 1 x
expect_run out 30 "maxwell_demon.lua 100 3 10 still runs" 0 "^# Maxwell demon: N = 100 " \
  "$src/scenarios/maxwell_demon.lua" 100 3 10

# demon sweep: the grid, the fixed values, the script.
expect_run err 10 "--grid N=200:2000 (no step)" 2 \
  "--grid N=200:2000: a range needs its step: FROM:TO:STEP \(e\.g\. 200:2000:STEP\)" \
  sweep "$paper/point.lua" --grid N=200:2000 --out S1
expect_run err 10 "--grid N=20:40:10:5" 2 "--grid N=20:40:10:5: 4 parts between colons: expected FROM:TO:STEP" \
  sweep "$paper/point.lua" --grid N=20:40:10:5 --out S2
expect_run err 10 "--grid N twice" 2 "--grid N=40: N is on the grid already \(--grid N=20\)" \
  sweep "$paper/point.lua" --grid N=20 --grid N=40 --out S3
expect_run err 10 "--set and --grid of one key" 2 "--set N=40: N is on the grid already" \
  sweep "$paper/point.lua" --grid N=20 --set N=40 --out S4
expect_run err 10 "--set cpp twice" 2 "--set cpp=20: cpp is set already \(--set cpp=10\)" \
  sweep "$paper/point.lua" --grid N=20 --set cpp=10 --set cpp=20 --out S5
expect_run err 20 "--set cp=100 (point.lua takes cpp)" 2 "unknown key 'cp' \(did you mean 'cpp'\?\)" \
  sweep "$paper/point.lua" --grid N=20 --set cp=100 --out S6
expect_run err 20 "--set cp=100 with --tasks" 2 "refuses the arguments of task 1" \
  sweep "$paper/point.lua" --grid N=20 --set cp=100 --out S6 --tasks
expect_run err 20 "--grid ratio=abc" 2 "point.lua: ratio=abc: expected a number > 0" \
  sweep "$paper/point.lua" --grid N=20 --grid ratio=abc --out S7
expect_run err 20 "1801 tasks without --yes" 2 \
  "^demon sweep: 1801 tasks to run, more than 1000: give --yes to run them .*N: 1801 values x 1 seed" \
  sweep "$paper/point.lua" --grid N=200:2000:1 --out S9
expect_run out 20 "--tasks lists 1801 tasks without --yes" 0 "--task 1801$" \
  sweep "$paper/point.lua" --grid N=200:2000:1 --out S9 --tasks
expect_run err 10 "sweep nosuch.lua" 2 "nosuch\.lua: no such script" sweep nosuch.lua --grid N=20
absent "refused sweeps" S1 S2 S3 S4 S5 S6 S7 S9 out/sweep-nosuch out/sweep-point
# a script that takes its arguments passes the check, and runs
expect_run err 60 "point.lua with its own keys" 0 "1 to run" \
  sweep "$paper/point.lua" --grid N=20 --set cpp=20 --set warm=5 --out S8 --jobs 1
[ -f "S8/N=20_seed=1.dat" ] && ok || fail "the sweep of point.lua N=20 stored no result"

finish typos
