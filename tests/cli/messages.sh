# SPDX-License-Identifier: GPL-3.0-or-later
# messages.sh — the errors a newcomer reads: a mistake in a call to demon
# is one line naming the script's file and line, with no traceback of C
# frames; a traceback on request (--traceback, DEMON_TRACEBACK=1) or for an
# error inside demon's own Lua library; demon sweep and demon merge say
# what is wrong without a traceback; a file that is not a checkpoint is
# called so; merge separates runs for gnuplot's `index`; .gitignore covers
# the snapshots of demon watch.
# Usage: bash messages.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# run ARGS...: run demon ARGS (environment as given) with stdout in out,
# stderr in err, the exit status in $status.
run() {
  timeout 60 "$demon" "$@" >out 2>err </dev/null
  status=$?
}

# check NAME STATUS PATTERN [traceback|one-line]: the last run's exit
# status, stderr matching PATTERN, and with or without a traceback (a
# one-line message is exactly one line of stderr).
check() {
  local name=$1 want=$2 pattern=$3 shape=${4:-}
  local why=""
  [ "$status" -eq "$want" ] || why="exit status $status (expected $want)"
  [ -z "$pattern" ] || grep -qE -- "$pattern" err || why="$why; stderr does not match: $pattern"
  case $shape in
    traceback) grep -q "stack traceback" err || why="$why; no traceback" ;;
    one-line)
      grep -q "traceback" err && why="$why; a traceback"
      [ "$(wc -l <err)" -eq 1 ] || why="$why; $(wc -l <err) lines, expected 1" ;;
  esac
  if [ -z "$why" ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name: ${why#; }"
    sed 's/^/    /' err
  fi
}

# ** Scripts: one line for a mistake in a call ******************************
printf 'local x = 1\n\ndemon.new { species = { { name = "a", count = 4 } }, pakcing = 0.1 }\n' >key.lua
run key.lua
check "argument mistake: one line" 1 \
  "^demon: key\.lua:3: demon\.new: unknown key 'pakcing' \(did you mean 'packing'\?\)$" one-line
run --traceback key.lua
check "--traceback" 1 "^demon: key\.lua:3: demon\.new: unknown key 'pakcing'" traceback
DEMON_TRACEBACK=1 run key.lua
check "DEMON_TRACEBACK=1" 1 "^demon: key\.lua:3: demon\.new: unknown key 'pakcing'" traceback
DEMON_TRACEBACK=0 run key.lua
check "DEMON_TRACEBACK=0 is off" 1 "^demon: key\.lua:3: " one-line

run -e 'local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:temperature { specie = "a" }'
check "a method's mistake: one line" 1 "^demon: \(command line\):2: sim:temperature: unknown key 'specie'" one-line
run -e 'string.rep()'
check "a standard function's mistake: one line" 1 "^demon: \(command line\):1: bad argument #1 to 'rep'" one-line

cat >cb.lua <<'EOF'
local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:run { time = 1, every = 0.5, call = function(sim)
  sim:temperature { compartment = 7 }
end }
EOF
run cb.lua
check "a mistake inside call: the callback's line" 1 "^demon: cb\.lua:3: sim:temperature: compartment: " one-line
cat >cberr.lua <<'EOF'
local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:run { time = 1, every = 0.5, call = function()
  error("inside call")
end }
EOF
run cberr.lua
check "error() inside call: the callback's line, a traceback" 1 "^demon: cberr\.lua:3: inside call" traceback

# The script's own errors keep lua's traceback; a deliberate message (level 0) is one line.
printf 'local t = nil\nprint(t.x)\n' >nil.lua
run nil.lua
check "a bug in the script: a traceback" 1 "^demon: nil\.lua:2: attempt to index" traceback
printf 'error("usage: script N=...", 0)\n' >usage.lua
run usage.lua
check "error(msg, 0) in the script: one line" 1 "^demon: usage: script N=\.\.\.$" one-line

# The library: its own bug shows where; a mistake it blames on its caller is one line.
run -e 'require("demon.columns").header { names = 5 }'
check "an error inside lua/*.lua: a traceback" 1 "^demon: lua/columns\.lua:[0-9]+: " traceback
run -e 'local c = require "demon.columns"
c.open("'"$tmp"'/no/such/folder/x.dat", { names = { "a" } })'
check "a library call's mistake: the caller's line, one line" 1 \
  "^demon: \(command line\):2: demon\.columns\.open: .*no/such/folder" one-line

mkdir -p lua
printf 'local x = 1\ndemon.new { species = { { name = "a", count = 4 } }, pakcing = 0.1 }\n' >lua/mine.lua
run lua/mine.lua
check "a script of its own in a folder lua/: one line" 1 "^demon: lua/mine\.lua:2: demon\.new: unknown key" one-line

# A runaway recursion: "stack overflow" and a traceback, in time linear in
# the depth (several hundred thousand levels; the handler walked every
# level once per level before, minutes of CPU).  run's 60 s are a hang
# guard, not a measure.
recursion='local function f(n) return 1 + f(n + 1) end f(1)'
run -e "$recursion"
check "a runaway recursion" 1 "^demon: \(command line\):1: stack overflow" traceback
run --safe -e "$recursion"
check "a runaway recursion under --safe" 1 "^demon: \(command line\):1: stack overflow" traceback
# and a bug of the library deep down is still the library's, with its traceback
run -e 'local function f(n) if n == 0 then require("demon.columns").header { names = 5 } end
          return 1 + f(n - 1) end f(150000)'
check "an error inside lua/*.lua, 150000 levels deep" 1 "^demon: lua/columns\.lua:[0-9]+: " traceback

timeout 20 "$demon" --help >out 2>&1
if grep -q -- "--traceback" out && grep -q "DEMON_TRACEBACK" out; then passed=$((passed + 1))
else failed=$((failed + 1)); echo "FAIL: --help names --traceback and DEMON_TRACEBACK"; fi

# ** demon sweep and demon merge ***********************************************
cat >work.lua <<'EOF'
local P = demon.params
local f = assert(io.open(P.out, "w"))
f:write("# a b\n1 ", P.N, "\n2 ", P.N, "\n")
f:close()
EOF
run sweep work.lua --grid N=1,2 --seeds 2 --out S --jobs 2 --quiet
check "a sweep runs" 0 "" 
run sweep work.lua --grid N=3 --set cpp=10 --out S --quiet
check "a folder holding another sweep" 1 "^demon: demon.sweep.run: S holds another sweep" 
grep -q "traceback" err && { failed=$((failed + 1)); echo "FAIL: another sweep: a traceback"; sed 's/^/    /' err; } ||
  passed=$((passed + 1))
run sweep work.lua --grid N=1:x:1 --out T
check "--grid with a range that is not one" 2 "demon sweep: --grid N=1:x:1: TO 'x' is not a number"
grep -q "traceback" err && { failed=$((failed + 1)); echo "FAIL: bad --grid: a traceback"; } || passed=$((passed + 1))
run sweep work.lua --grid N=10:1:1 --out T
check "--grid with an empty range" 2 "demon sweep: --grid N=10:1:1: FROM is above TO"
run sweep work.lua --grid N=1:3:0 --out T
check "--grid with a step of 0" 2 "demon sweep: --grid N=1:3:0: STEP must be > 0"
run sweep work.lua --seeds x --out T
check "--seeds not a number" 2 "demon sweep: --seeds x: "
# A plan is bounded (100000 tasks unless --max-tasks says more) and its
# ranges computed without overflow: before, the first grew without end
# ((TO - FROM) / STEP was inf) and the second grew past 500 MB without
# finishing (run's 60 s are a hang guard).
run sweep work.lua --grid "N=-1e308:1e308:1e307" --out T --tasks
check "--grid across the doubles" 0 ""
[ "$(wc -l <out)" -eq 21 ] && grep -q "N=-1e+308,-9e+307,.*,9e+307,1e+308'" out && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: --grid across the doubles: 21 values from -1e308 to 1e308: $(head -c 300 out)"; }
run sweep work.lua --grid N=1:1e12:1 --out T
check "--grid of 10^12 values" 2 "demon sweep: --grid N=1:1e12:1: the range holds 1e\+12 values, more than the 100000 tasks a sweep may have \(--max-tasks N allows more\)"
run sweep work.lua --grid N=1:1e300:1e-300 --out T
check "--grid of a step too small to count" 2 "demon sweep: --grid N=1:1e300:1e-300: the range holds inf values"
run sweep work.lua --grid N=1:1000:1 --grid M=1:1000:1 --out T
check "a grid of 10^6 points" 2 "demon sweep: the grid and seeds make 1e\+06 tasks, more than the 100000"
run sweep work.lua --seeds 1000000000000 --out T
check "10^12 seeds" 2 "demon sweep: --seeds 1000000000000: 1e\+12 seeds, more than the 100000 tasks"
run sweep work.lua --grid N=1:3:1 --max-tasks 2 --out T
check "--max-tasks lower" 2 "demon sweep: --grid N=1:3:1: the range holds 3 values, more than the 2 tasks"
run sweep work.lua --grid N=1:3:1 --max-tasks 3 --out T --tasks
check "--max-tasks, enough" 0 ""
[ "$(grep -c -- "--max-tasks 3 --task" out)" -eq 3 ] && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: each task's command keeps --max-tasks: $(cat out)"; }
run sweep work.lua --max-tasks 0 --out T
check "--max-tasks 0" 2 "demon sweep: --max-tasks expects a whole number >= 1, got '0'"

run merge nonexistent
check "merge of a folder that does not exist" 1 "^demon: demon.sweep.merge: no such folder: nonexistent$" one-line
: >plain
run merge plain
check "merge of a file" 1 "^demon: demon.sweep.merge: plain is not a folder$" one-line
mkdir empty
run merge empty
check "merge of a folder without results" 1 "^demon: demon.sweep.merge: no sweep results .* in empty$" one-line

# point.lua: a grid value that is not a number says which and why, as a
# refused command line (exit status 2)
run "$src/scenarios/paper/point.lua" N=abc
check "point.lua N=abc" 2 "^demon: point\.lua: N=abc: expected a whole number >= 2" one-line
run "$src/scenarios/paper/point.lua" N=40 ratio=heavy
check "point.lua ratio=heavy" 2 "^demon: point\.lua: ratio=heavy: expected a number > 0" one-line
# and a sweep over such a value says so before it runs anything
run sweep "$src/scenarios/paper/point.lua" --grid N=abc --out P --jobs 1 --quiet
check "a sweep whose script refuses task 1" 2 \
  "refuses the arguments of task 1 \(N=abc_seed=1\): point\.lua: N=abc: expected a whole number.*; nothing was made$" one-line
[ ! -e P ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: the refused sweep made P"; }

# ** merge: runs separated by two blank lines ***********************************
run merge S
check "merge" 0 ""
cp out merged
# 4 runs of 2 rows: 3 gaps of exactly two blank lines, none at the ends
gaps=$(awk '/^$/ { b++; next } { if (b) print b; b = 0 } END { if (b) print "end" b }' merged | tr '\n' ' ')
[ "$gaps" = "2 2 2 " ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: merge gaps: '$gaps' (expected '2 2 2 ')"; }
"$demon" merge S -o merged.dat 2>/dev/null && cmp -s merged merged.dat && passed=$((passed + 1)) ||
  { failed=$((failed + 1)); echo "FAIL: merge -o FILE is the same table"; }
if command -v gnuplot >/dev/null; then
  # index 2 (the third run: N=2 seed=1) holds its two rows
  got=$(gnuplot -e "set print '-'; stats 'merged' index 2 using 1:2 nooutput; print STATS_records, STATS_min_x, STATS_max_x" 2>&1)
  echo "$got" | grep -qE "^2[[:space:]]+2\.0*[[:space:]]+2\.0*$" && passed=$((passed + 1)) ||
    { failed=$((failed + 1)); echo "FAIL: gnuplot index 2: $got"; }
fi

# ** resume from a file that is not a checkpoint ******************************
resume() {
  run -e 'local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:run { time = 1, checkpoint = "'"$1"'", resume = true }'
}
: >empty.demon
resume empty.demon
check "resume from an empty file" 1 "sim:run: resume: empty\.demon is empty, not a demon checkpoint" one-line
printf 'x y\n1 2\n' >text.demon
resume text.demon
check "resume from a text file" 1 "sim:run: resume: text\.demon is not a demon checkpoint \(it does not start with DEMONSIM\)" one-line
mkdir dir.demon
resume dir.demon
check "resume from a folder" 1 "sim:run: resume: dir\.demon is a folder, not a demon checkpoint" one-line
run -e 'local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:run { time = 1, checkpoint = "text.demon" }'
check "a checkpoint that would replace another file" 1 \
  "sim:run: checkpoint: text\.demon is not a demon checkpoint .*a run would replace it" one-line
grep -q "^1 2$" text.demon && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: text.demon was replaced"; }
run -e 'local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:run { time = 1, checkpoint = "empty.demon" }
assert(demon.load("empty.demon"):time() == s:time())'
check "an empty file (mktemp, os.tmpname) is a checkpoint's name" 0 ""
run -e 'local s = demon.new { species = { { name = "a", count = 4 } }, packing = 0.05 }
s:save "saved.demon"
s:run { time = 1, checkpoint = "saved.demon", resume = true }'
check "resume from a checkpoint sim:run did not write" 1 "saved\.demon has no run record .* load it with demon\.load" one-line

# ** .gitignore: the snapshots of demon watch ************************************
if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  for f in snapshot-1.dat snapshot-12.demon scenarios/snapshot-3.dat; do
    git -C "$src" check-ignore -q "$f" && passed=$((passed + 1)) ||
      { failed=$((failed + 1)); echo "FAIL: .gitignore does not cover $f"; }
  done
fi

finish messages
