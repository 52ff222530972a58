# SPDX-License-Identifier: GPL-3.0-or-later
# script_help.sh — every script of scenarios/ (found, not listed) answers
# --help (issue 24): exit status 0, nothing run, nothing made, a usage line,
# every argument with its default and meaning, and what a run costs — and
# the help and the checks are one declaration: every key the help lists is
# one the script reads (a bad value of it is refused naming it, a good one
# taken), every mode and word it lists is taken, and a key it does not list
# is refused.  "Taken" is seen where the command line has been read and
# before anything runs (demon.args.on_parse); demon.new is a trap.
# Usage: bash script_help.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

trap_new='demon.new = function() io.stderr:write("COMPUTE STARTED\n") os.exit(9) end'
# With this, a command line that is read whole ends at once, status 0, saying so.
taken="$trap_new; require('demon.args').on_parse = function() print('TAKEN') os.exit(0) end"

scripts=$(cd "$src/scenarios" && find . -name '*.lua' | sed 's|^\./||' | sort)
for name in $scripts; do
  f=$src/scenarios/$name
  expect_run out 10 "$name --help" 0 "^usage: demon " -e "$trap_new" "$f" --help
  cp "$tmp/out" help
  [ ! -s "$tmp/err" ] && ok || fail "$name --help wrote on stderr: $(cat "$tmp/err")"
  [ -z "$(ls -A | grep -vxE 'help|out|err')" ] && ok || fail "$name --help made $(ls -A | tr '\n' ' ')"
  grep -qE '^(cost:|modes \(default full\), with what a run costs:)' help && ok || fail "$name --help says no cost"
  # every key listed: a value that is no number is refused naming the key,
  # unless the key takes a name (then the line is taken)
  keys=$(sed -n '/^keys, KEY=VALUE/,/^[^ ]/p' help | grep -oE '^  [A-Za-z_][A-Za-z0-9_]*=' | sed 's/^  //; s/=$//')
  positional=$(sed -n '/^numbers, in this order/,/^[^ ]/p' help | grep -oE '^  [A-Za-z_][A-Za-z0-9_]* \(' | sed 's/^  //; s/ ($//')
  [ -n "$keys$positional" ] && ok || fail "$name --help lists no argument"
  for k in $keys; do
    "$demon" -e "$taken" "$f" "$k=@@" >out 2>err </dev/null
    st=$?
    if [ $st -eq 2 ] && grep -q "^demon: ${name##*/}: $k=@@: expected " err; then ok
    elif [ $st -eq 0 ] && grep -q TAKEN out; then ok
    else fail "$name: key $k of its --help: status $st, $(cat out err)"; fi
  done
  # the modes and words listed are taken, one at a time
  words=$(sed -n '/^modes (default full)/,/^[^ ]/p; /^words:/,/^[^ ]/p' help | grep -oE '^  [a-z]+ ' | sed 's/ //g')
  for w in $words; do
    expect_run out 10 "$name $w (listed by --help)" 0 "TAKEN" -e "$taken" "$f" "$w"
  done
  # a positional number listed: a word is refused naming it
  set -- $positional
  if [ $# -gt 0 ]; then
    expect_run err 10 "$name: its first number" 2 "argument 1 \($1\) '@@': expected " -e "$trap_new" "$f" @@
  fi
  # a key the help does not list is refused
  expect_run err 10 "$name nokey=1" 2 "unknown key 'nokey'" -e "$trap_new" "$f" nokey=1
done

# The help of one script in full: its defaults by mode, and an estimate at
# the values given (point.lua declares its cost as a function).
expect_run out 10 "fig4.lua quick --help" 0 "^usage: demon " "$src/scenarios/paper/fig4.lua" quick --help
flat=$(tr -s ' \n' '  ' <out)
[[ $flat == *" seeds=1 seeds a point; a whole number >= 1 (by mode: full 4, quick 1, smoke 1) "* ]] && ok ||
  fail "fig4.lua quick --help: seeds by mode: $flat"
[[ $flat == *" full 44 runs of point.lua "*"about 17 min of one core"* ]] && ok || fail "fig4.lua --help: the full mode's cost: $flat"
expect_run out 10 "point.lua N=2000 --help" 0 "^at these values: about 26 s of one core, 77 MB of memory$" \
  "$src/scenarios/paper/point.lua" N=2000 --help
expect_run out 10 "maxwell_demon.lua --help" 0 "^  mass_ratio \(3\) +the mass ratio of heavy to light; a number > 0$" \
  "$src/scenarios/maxwell_demon.lua" --help

finish script_help
