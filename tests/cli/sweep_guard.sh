# SPDX-License-Identifier: GPL-3.0-or-later
# sweep_guard.sh — a sweep for analysis, guarding its compute (issue 24,
# item 4): `demon merge --summary` keeps every run's summary (one row per
# run); side files name the final result, never a temporary; sweep.txt
# knows the script by its content, so another script of the same name is
# refused; Ctrl-C says in one line how many tasks are done and how to
# resume (no traceback); `demon sweep --status DIR` lists the tasks not
# done — missing, failed, running — without running any.
# The test waits on files the runs write, never on a time.
# Usage: bash sweep_guard.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
paper=$src/scenarios/paper

# wait_for WHAT CONDITION...: until CONDITION holds (a hang guard of a minute).
wait_for() {
  local what=$1 k
  shift
  for k in $(seq 1 600); do "$@" && return 0; sleep 0.1; done
  fail "waited a minute for $what"
  return 1
}

# --- merge --summary: point.lua's summaries, one row per run --------------
"$demon" sweep "$paper/point.lua" --grid N=20,30 --seeds 2 --set cpp=30 --set warm=5 --out P --jobs 2 \
  >p.log 2>&1 && ok || { fail "a sweep of point.lua"; cat p.log; }
"$demon" merge P --summary >summary.dat 2>merge.err && ok || { fail "merge --summary"; cat merge.err; }
rows=$(grep -vc '^#' summary.dat)
[ "$rows" -eq 4 ] && ok || fail "merge --summary: $rows rows, expected one per run (4)"
# every number of each run's header is a column, with that run's value
"$demon" -e '
  local columns = require "demon.columns"
  local s = columns.read("summary.dat")
  local want = { "N", "seed", "collisions", "mean_abs_eps", "mean_eps_heavy", "cpu_seconds", "cpp" }
  for _, k in ipairs(want) do assert(s.columns[k], "no column " .. k .. " in merge --summary") end
  for i = 1, #s.rows do
    local N, seed = s.columns.N[i], s.columns.seed[i]
    local run = columns.read(string.format("P/N=%d_seed=%d.dat", N, seed))
    for _, k in ipairs { "collisions", "mean_abs_eps", "mean_eps_light" } do
      assert(tostring(s.columns[k][i]) == tostring(run.params[k]),
             string.format("N=%d seed=%d: %s %s in the summary, %s in the run", N, seed, k,
                           tostring(s.columns[k][i]), tostring(run.params[k])))
    end
  end' >check.out 2>&1 && ok || { fail "merge --summary against the runs' headers:"; cat check.out; }

# --- side files carry the final name ------------------------------------
for f in P/N=20_seed=1.joint P/N=20_seed=1.series; do
  grep -q '^# main = N=20_seed=1\.dat$' "$f" && ok || fail "$f: '$(grep '^# main' "$f")', expected '# main = N=20_seed=1.dat'"
done
grep -l '\.run\b' P/*.joint P/*.series P/*.dat >/dev/null 2>&1 && fail "a result or side file names a temporary .run" || ok
[ -z "$(ls P/logs | grep -v '\.log$')" ] && ok || fail "left in P/logs: $(ls P/logs | grep -v '\.log$')"

# --- sweep.txt: the script by its path and content ------------------------
grep -q "^script = .*/point\.lua$" P/sweep.txt && grep -qE '^script_hash = [0-9a-f]{16}$' P/sweep.txt && ok \
  || fail "sweep.txt records no script path and hash: $(cat P/sweep.txt)"
mkdir other && printf -- '-- another point.lua\nlocal f = assert(io.open(demon.params.out, "w")) f:write("1\\n") f:close()\n' \
  >other/point.lua
"$demon" sweep other/point.lua --grid N=20,30 --seeds 2 --set cpp=30 --set warm=5 --out P >o.log 2>&1
st=$?
[ $st -ne 0 ] && grep -q "holds another sweep.*another script" o.log && ok \
  || { fail "another point.lua into the same folder: exit $st"; cat o.log; }
[ "$(ls P/*.dat | wc -l)" -eq 4 ] && ok || fail "the refused script touched the results"
# the same script by another path is the same sweep
mkdir copy && cp "$paper/point.lua" copy/point.lua
"$demon" sweep copy/point.lua --grid N=20,30 --seeds 2 --set cpp=30 --set warm=5 --out P >c.log 2>&1 \
  && grep -q "4 done already, 0 to run" c.log && ok || { fail "the same point.lua by another path"; cat c.log; }

# --- Ctrl-C: one line, the count, the way on; --status meanwhile ----------
cat >slow.lua <<'EOF'
local P = demon.params
if P.N == 2 and not os.getenv("FAST") then
  local f = assert(io.open("started", "w")) f:close()
  while true do end                     -- until the sweep is stopped
end
local f = assert(io.open(P.out, "w")) f:write("# run\n1\n") f:close()
EOF
"$demon" sweep slow.lua --grid N=1,2,3 --out Q --jobs 2 >q.out 2>q.err &
pid=$!
wait_for "task N=2 to start, N=1 and N=3 to end" test -f started -a -f Q/N=1_seed=1.dat -a -f Q/N=3_seed=1.dat
# --status while N=2 runs
"$demon" sweep --status Q >status.out 2>status.err
st=$?
[ $st -eq 1 ] && grep -qE '^running +N=2_seed=1$' status.out && [ "$(wc -l <status.out)" -eq 1 ] \
  && grep -q "3 tasks in Q: 2 done, 0 missing, 0 failed, 1 running" status.err && ok \
  || { fail "--status during the sweep: exit $st"; cat status.out status.err; }
[ ! -e Q/N=2_seed=1.dat ] && ok || fail "--status ran a task"
kill -INT $pid
wait $pid
st=$?
[ $st -eq 130 ] && ok || fail "Ctrl-C: exit status $st, expected 130"
grep -qx "sweep: interrupted: 2 of 3 done; run the same command to resume" q.err && ok \
  || { fail "Ctrl-C: no one-line message"; cat q.err; }
grep -qE 'traceback|\.lua:[0-9]+:' q.err && { fail "Ctrl-C printed a traceback:"; cat q.err; } || ok
"$demon" sweep --status Q >status.out 2>status.err
[ $? -eq 1 ] && grep -qE '^missing +N=2_seed=1 +\(cut short: interrupted by SIGTERM\)$' status.out \
  && [ "$(wc -l <status.out)" -eq 1 ] && ok \
  || { fail "--status after Ctrl-C"; cat status.out status.err; }
FAST=1 "$demon" sweep slow.lua --grid N=1,2,3 --out Q --jobs 2 >r.log 2>&1 && grep -q "2 done already, 1 to run" r.log \
  && [ -f Q/N=2_seed=1.dat ] && ok || { fail "the same command resumes"; cat r.log; }
"$demon" sweep --status Q >status.out 2>status.err
[ $? -eq 0 ] && [ ! -s status.out ] && grep -q "3 done, 0 missing, 0 failed, 0 running" status.err && ok \
  || { fail "--status of a finished sweep"; cat status.out status.err; }

# --- --status: a failed task with its reason ------------------------------
cat >fails.lua <<'EOF'
if demon.params.N == 2 then error("no good for N=2", 0) end
local f = assert(io.open(demon.params.out, "w")) f:write("1\n") f:close()
EOF
"$demon" sweep fails.lua --grid N=1,2 --out F --jobs 1 >f.log 2>&1
"$demon" sweep --status F >status.out 2>status.err
[ $? -eq 1 ] && grep -qE '^failed +N=2_seed=1 +\(.*no good for N=2\)$' status.out && ok \
  || { fail "--status of a failed task"; cat status.out status.err; }
"$demon" sweep --status nowhere >status.out 2>&1; [ $? -eq 2 ] && grep -q "holds no sweep" status.out && ok \
  || fail "--status of a folder without a sweep: $(cat status.out)"

finish sweep_guard
