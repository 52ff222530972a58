# SPDX-License-Identifier: GPL-3.0-or-later
# sweep.sh — demon sweep and demon merge: a small sweep run by the job
# manager, killed midway and resumed; its task list run by GNU parallel
# (results identical to the sweep's, the runs being deterministic); one
# task alone (as under a Slurm array); a folder of another sweep refused;
# a failing run reported; merge of the results into one table.
# Usage: bash sweep.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# A worker: the grid values arrive as KEY=VALUE arguments and in demon.params.
cat >work.lua <<'EOF'
local columns = require "demon.columns"
local P = assert(demon.params, "demon.params is missing")
local seen = {}
for _, a in ipairs(arg) do seen[a:match("^([%w_]+)=") or "?"] = true end
assert(seen.N and seen.alpha and seen.seed and seen.out and seen.cpp, "arguments: " .. table.concat(arg, " "))
assert(select("#", ...) == #arg, "the arguments are the script's ...")
if P.alpha == 0.5 and os.getenv("SWEEP_FAIL") then error("a run that fails") end
local sim = demon.new { species = { { name = "a", count = P.N } }, packing = 0.05, restitution = P.alpha,
                        seed = P.seed, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
local st = sim:run { per_particle = P.cpp }
columns.write(P.out, { title = "sweep test", params = { { "N", P.N }, { "alpha", P.alpha }, { "seed", P.seed } },
                       names = { "k", "T", "collisions" },
                       rows = { { 1, sim:temperature(), st.collisions }, { 2, sim:energy(), st.collisions } } })
EOF
grid=(--grid N=60:100:20 --grid alpha=0.8,0.9 --seeds 2 --set cpp=4000)   # 12 tasks

"$demon" sweep --help >out 2>&1 && grep -q "usage: demon sweep" out && ok || fail "sweep --help"
"$demon" sweep >out 2>&1; [ $? -eq 2 ] && ok || fail "sweep without a script: exit status 2"
"$demon" sweep work.lua --grid N >out 2>&1; [ $? -eq 2 ] && ok || fail "a bad --grid: exit status 2"

# --tasks: one command a line
"$demon" sweep work.lua "${grid[@]}" --out A --tasks >tasks
[ "$(wc -l <tasks)" -eq 12 ] && ok || fail "--tasks: $(wc -l <tasks) lines, expected 12"
grep -q -- "--task 12$" tasks && ok || fail "--tasks: the last line runs task 12"

# The job manager, killed midway, then resumed.
"$demon" sweep work.lua "${grid[@]}" --out A --jobs 2 >log1 2>&1 &
pid=$!
for _ in $(seq 1 300); do
  [ "$(ls A/*.dat 2>/dev/null | wc -l)" -ge 3 ] && break
  sleep 0.1
done
kill -TERM $pid 2>/dev/null
wait $pid 2>/dev/null
sleep 1.5                       # runs still going (if any) end and leave whole files
n1=$(ls A/*.dat 2>/dev/null | wc -l)
if [ "$n1" -ge 3 ] && [ "$n1" -lt 12 ]; then ok; else fail "killed sweep: $n1 results (expected 3..11)"; cat log1; fi
"$demon" sweep work.lua "${grid[@]}" --out A --jobs 2 >log2 2>&1 && ok || { fail "resume"; cat log2; }
grep -q "done already" log2 && ok || fail "resume: no task was skipped"; 
[ "$(ls A/*.dat | wc -l)" -eq 12 ] && ok || fail "resume: $(ls A/*.dat | wc -l) results, expected 12"
ls A/*.part A/*.run A/*.tmp.* 2>/dev/null | grep -q . && fail "partial files left in A" || ok
for f in A/*.dat; do
  head -1 "$f" | grep -q "^# sweep = N=[0-9]* alpha=0\.[89] seed=[12]$" || { fail "$f: no '# sweep =' line"; break; }
  [ "$(grep -vc '^#' "$f")" -eq 2 ] || { fail "$f: not 2 rows"; break; }
done
ok
# nothing left to do: a second resume runs nothing
"$demon" sweep work.lua "${grid[@]}" --out A --jobs 2 >log3 2>&1 && grep -q "12 done already, 0 to run" log3 && ok ||
  { fail "a complete sweep runs nothing"; cat log3; }

# GNU parallel runs the task list; the results are those of the sweep.
if command -v parallel >/dev/null; then
  sed "s/--out 'A'/--out 'B'/" tasks | parallel -j2 >plog 2>&1 && ok || { fail "parallel"; cat plog; }
  [ "$(ls B/*.dat | wc -l)" -eq 12 ] && ok || fail "parallel: $(ls B/*.dat | wc -l) results"
  same=1
  for f in A/*.dat; do cmp -s "$f" "B/${f#A/}" || { same=0; echo "differs: $f"; }; done
  [ $same -eq 1 ] && ok || fail "parallel gives other results than the sweep"
else
  fail "GNU parallel is not installed (apt-get install parallel)"
fi

# One task alone, as a Slurm array element would run it.
"$demon" sweep work.lua "${grid[@]}" --out C --task 5 >/dev/null 2>&1 && ok || fail "--task 5"
[ "$(ls C/*.dat | wc -l)" -eq 1 ] && cmp -s C/*.dat A/"$(basename C/*.dat)" && ok || fail "--task 5: one result, the sweep's"
"$demon" sweep work.lua "${grid[@]}" --out C --task 13 >/dev/null 2>&1; [ $? -eq 2 ] && ok || fail "--task 13: exit 2"

# A folder that holds another sweep is refused.
"$demon" sweep work.lua --grid N=60 --set cpp=10 --out A >out 2>&1; [ $? -ne 0 ] && grep -q "holds another sweep" out && ok ||
  fail "another sweep in the same folder"

# A failing run: the sweep says so and fails, the others are kept.
SWEEP_FAIL=1 "$demon" sweep work.lua --grid N=60 --grid alpha=0.5,0.9 --set cpp=10 --out D --jobs 2 >out 2>&1
[ $? -eq 1 ] && grep -q "failed" out && [ "$(ls D/*.dat | wc -l)" -eq 1 ] && grep -q "a run that fails" D/logs/*alpha=0.5*.log && ok ||
  { fail "a failing run"; cat out; }

# Side files: a script's FILE.EXT beside its result FILE becomes the
# result's NAME.EXT; a failing run leaves none behind.
cat >side.lua <<'EOF2'
local P = demon.params
if P.N == 2 and os.getenv("SWEEP_FAIL") then
  local f = assert(io.open(P.out .. ".extra", "w")); f:write("half\n"); f:close()
  error("a run that fails after its side file")
end
for _, ext in ipairs { "joint", "series" } do
  local f = assert(io.open(P.out .. "." .. ext, "w")); f:write(ext, " of N=", P.N, "\n"); f:close()
end
local f = assert(io.open(P.out, "w")); f:write("# result\n1\n"); f:close()
EOF2
"$demon" sweep side.lua --grid N=1,3 --out E --jobs 2 >out 2>&1 && ok || { fail "side files: sweep"; cat out; }
for n in 1 3; do
  for ext in joint series; do
    grep -qx "$ext of N=$n" "E/N=${n}_seed=1.$ext" 2>/dev/null && ok || fail "side file E/N=${n}_seed=1.$ext"
  done
done
[ -z "$(ls E/logs | grep -v '\.log$')" ] && ok || fail "side files left in E/logs: $(ls E/logs)"
SWEEP_FAIL=1 "$demon" sweep side.lua --grid N=2 --out E2 >out 2>&1; [ $? -eq 1 ] && ok || fail "side files: a failing run"
[ -z "$(ls E2 E2/logs | grep -v '\.log$' | grep -v ':$' | grep -v '^logs$' | grep -v '^sweep.txt$' | grep -v '^$')" ] && ok ||
  fail "a failing run left files: $(ls -R E2)"

# merge: one table, the sweep's values first
"$demon" merge A >merged 2>err && ok || { fail "merge"; cat err; }
grep -q "^# N alpha seed k T collisions$" merged && ok || fail "merge: column names"
[ "$(grep -vcE '^(#|$)' merged)" -eq 24 ] && ok || fail "merge: $(grep -vcE '^(#|$)' merged) rows, expected 24"
awk '!/^#/ && NF && NF != 6 { bad = 1 } END { exit bad }' merged && ok || fail "merge: rows of 6 columns"
[ "$(grep -c '^$' merged)" -eq 22 ] && ok || fail "merge: $(grep -c '^$' merged) blank lines, expected 2 between each of 12 runs"
grep -q "^60 0.8 1 1 " merged && ok || fail "merge: sorted by the values"
"$demon" merge A -o merged.dat 2>/dev/null && cmp -s merged merged.dat && ok || fail "merge -o FILE"
"$demon" merge nonexistent >/dev/null 2>&1; [ $? -ne 0 ] && ok || fail "merge of nothing fails"

finish sweep
