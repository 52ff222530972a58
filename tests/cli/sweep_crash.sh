# SPDX-License-Identifier: GPL-3.0-or-later
# sweep_crash.sh — a sweep killed by SIGKILL mid-way and resumed gives the
# same merged table as one never interrupted, byte for byte, and leaves no
# temporary file of a write it cut short.
#
# A sweep of 8 small runs, 2 at a time, is run whole (in whole/S) and
# merged.  Then, in crash/S, the same sweep is started and killed with
# SIGKILL at a seeded random moment — the manager's process group and every
# run it started (each run is its own process group, so the whole tree is
# stopped first, then killed: as if the machine had gone down) — three
# times over, each time resuming the folder the last kill left.  After each
# kill every result in crash/S is byte for byte the same file in whole/S (a
# result that exists is whole); at the end, resumed to completion,
# `demon merge S` gives the same table in both folders, byte for byte, and
# no temporary file is left among the results.
# Usage: bash sweep_crash.sh path/to/demon
source "$(dirname "$0")/cli_lib.bash"

cat >work.lua <<'EOF'
local P = demon.params
local sim = demon.new { species = { { name = "a", count = P.N } }, packing = 0.05, seed = P.seed,
                        walls = { bottom = { sawtooth = 1 } }, restitution = 0.9 }
local st = sim:run { per_particle = 3000 }
require("demon.columns").write(P.out, { names = { "T", "collisions" },
                                        rows = { { sim:temperature(), st.collisions } } })
EOF
grid=(--grid N=20,30,40,50 --seeds 2 --jobs 2)

now_ms() { date +%s%3N; }
start=$(now_ms)
mkdir whole crash
cd whole && "$demon" sweep ../work.lua "${grid[@]}" --out S >../log 2>&1 || fail "the whole sweep: $(cat ../log)"
whole_ms=$(($(now_ms) - start))
"$demon" merge S >../whole.merged 2>../err || fail "merge: $(cat ../err)"
cd ../crash || exit 1
[ "$(grep -vcE '^(#|$)' ../whole.merged)" -eq 8 ] || fail "merge of the whole sweep: not 8 rows"
echo "the whole sweep: $whole_ms ms"

# The process tree below PID (PID included), from ps.
tree() {
  local all
  all=$(ps -e -o pid=,ppid=)
  local list=" $1 " grew=1 pid ppid
  while [ $grew -eq 1 ]; do
    grew=0
    while read -r pid ppid; do
      case $list in *" $ppid "*) case $list in *" $pid "*) ;; *) list="$list$pid "; grew=1 ;; esac ;; esac
    done <<<"$all"
  done
  echo "$list"
}
# kill_all PID: stop the tree (so that nothing starts a run meanwhile),
# until it grows no more, then SIGKILL it all.
kill_all() {
  local before="" now
  now=$(tree "$1")
  while [ "$now" != "$before" ]; do
    # shellcheck disable=SC2086
    kill -STOP $now 2>/dev/null
    before=$now
    now=$(tree "$1")
  done
  # shellcheck disable=SC2086
  kill -KILL -"$1" $now 2>/dev/null
}

RANDOM=5
for round in 1 2 3; do
  delay_ms=$((RANDOM * (whole_ms / 3 + 1) / 32768 + 50))
  setsid "$demon" sweep ../work.lua "${grid[@]}" --out S >../log 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill_all "$pid"
  wait "$pid" 2>/dev/null
  n=0
  for f in S/*.dat; do
    [ -e "$f" ] || continue
    n=$((n + 1))
    cmp -s "$f" "../whole/$f" || fail "round $round: $f is not the whole sweep's"
  done
  echo "round $round: killed after $delay_ms ms, $n results of 8 in place"
  ok
done
"$demon" sweep ../work.lua "${grid[@]}" --out S >../log 2>&1 && ok || fail "the last resume: $(cat ../log)"
"$demon" merge S >../crash.merged 2>../err || fail "merge: $(cat ../err)"
cmp -s ../whole.merged ../crash.merged && ok ||
  fail "the killed and resumed sweep merges to another table: $(diff ../whole.merged ../crash.merged | head -5)"
compgen -G "S/*.tmp.*" >/dev/null && fail "temporary files left among the results: $(ls S)" || ok

# The same, made certain rather than left to where a kill happens to land:
# a result whose write was cut short (its temporary there, the result not)
# is run again, and its temporary goes.
rm S/N=30_seed=2.dat
echo "half a result" >S/N=30_seed=2.dat.tmp.AbC123
"$demon" sweep ../work.lua "${grid[@]}" --out S >../log 2>&1 && ok || fail "the resume after a cut write: $(cat ../log)"
cmp -s S/N=30_seed=2.dat ../whole/S/N=30_seed=2.dat && ok || fail "the result run again is not the whole sweep's"
[ -e S/N=30_seed=2.dat.tmp.AbC123 ] && fail "the cut write's temporary is still there: $(ls S)" || ok

finish sweep_crash
