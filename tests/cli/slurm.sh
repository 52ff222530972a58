# SPDX-License-Identifier: GPL-3.0-or-later
# slurm.sh — demon sweep --slurm on a real, private one-node Slurm cluster
# (slurm_cluster.bash: munged, slurmctld, slurmd, started here and stopped
# at the end, on failure too).  A sweep of 2 values x 2 seeds submitted as
# one job array gives, bit for bit, the results and the merged table of
# the same sweep run here by `demon sweep`; one array task cancelled mid-run
# (scancel) leaves no result, and submitting the sweep again runs that task
# alone and completes it; sbatch's --partition, --time and --cpus-per-task
# reach the job; each array task's log is named by its task; a sweep of
# point.lua with --account and --mem runs, and its submission states the
# cost point.lua declares.  Where the
# cluster cannot start, the test fails and says why: it never passes
# without having run the sweep on Slurm.
# Usage: bash slurm.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
source "$src/tests/cli/slurm_cluster.bash"
cleanup_hook() { cluster_stop; }

# Without slurmd on PATH the cluster refuses to start, and says why.
mkdir noslurmd
for c in munged slurmctld sbatch squeue sinfo scontrol scancel; do
  command -v $c >/dev/null && ln -s "$(command -v $c)" noslurmd/$c
done
(PATH=$tmp/noslurmd; cluster_start "$tmp/none") >why 2>&1
[ $? -ne 0 ] && grep -q "'slurmd' is not on PATH" why && ok || fail "no slurmd: $(cat why)"

if ! cluster_start "$tmp/cluster" >why 2>&1; then
  echo "FAIL: the Slurm cluster did not start, so --slurm is untested:"
  cat why
  exit 1
fi
ok

# wait_array JOB: until no task of job array JOB is pending or running
# (60 s at most; then say what squeue shows).
wait_array() {
  cluster_wait 60 eval "[ -z \"\$(squeue -h -j $1 -o %i 2>/dev/null)\" ]" && return 0
  echo "FAIL: job $1 still queued after 60 s: $(squeue -h -j "$1" 2>&1 | tr '\n' ';')"
  return 1
}
job_field() { scontrol show job "$1" 2>/dev/null | grep -oE "(^| )$2=[^ ]*" | head -1 | sed 's/^ //'; }

# The worker: one run, its result written with every digit (%.17g).  Under
# SWEEP_HOLD, task N=60 seed=2 stops after writing its result, before the
# sweep stores it, until it is cancelled (at most 60 s, then an error).
cat >work.lua <<'EOF'
local columns = require "demon.columns"
local P = demon.params
local sim = demon.new { species = { { name = "a", count = P.N } }, packing = 0.05, restitution = 0.9,
                        seed = P.seed, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
local st = sim:run { per_particle = P.cpp }
columns.write(P.out, { title = "slurm test", params = { { "N", P.N }, { "seed", P.seed } },
                       names = { "T", "E", "collisions" }, formats = { "%.17g", "%.17g", "%d" },
                       rows = { { sim:temperature(), sim:energy(), st.collisions } } })
local hold = os.getenv("SWEEP_HOLD")
if hold and P.N == 60 and P.seed == 2 then
  io.open(hold, "w"):close()
  for _ = 1, 300 do os.execute("sleep 0.2") end
  error("held for 60 s and not cancelled")
end
EOF
grid=(--grid N=40,60 --seeds 2 --set cpp=10000)   # 4 tasks; task 4 is N=60 seed=2

# The same sweep here, for reference.
mkdir here slurm
(cd here && "$demon" sweep ../work.lua "${grid[@]}" --out out --jobs 2 --quiet) && ok || fail "demon sweep here"

# Submitted to Slurm, with the options passed through; task 4 held, then cancelled.
(cd slurm && SWEEP_HOLD=$tmp/held "$demon" sweep ../work.lua "${grid[@]}" --out out --slurm \
   --partition other --time 5 >../job1 2>../err1)
[ $? -eq 0 ] && job1=$(cat job1) && [[ $job1 =~ ^[0-9]+$ ]] && ok || { fail "--slurm: no job id: $(cat job1 err1)"; exit 1; }
grep -q "4 submitted as Slurm job $job1" err1 && ok || fail "--slurm: 4 tasks submitted: $(cat err1)"
[ "$(job_field "${job1}_1" Partition)" = Partition=other ] && ok || fail "--partition other: $(job_field "${job1}_1" Partition)"
[ "$(job_field "${job1}_1" TimeLimit)" = TimeLimit=00:05:00 ] && ok || fail "--time 5: $(job_field "${job1}_1" TimeLimit)"
cluster_wait 60 test -e held && ok || fail "task 4 never ran: $(squeue -h -j "$job1" 2>&1 | tr '\n' ';')"
[ "$(job_field "${job1}_4" JobState)" = JobState=RUNNING ] && ok || fail "task 4 is not running: $(job_field "${job1}_4" JobState)"
scancel "${job1}_4" && ok || fail "scancel ${job1}_4"
wait_array "$job1" && ok || failed=$((failed + 1))
[ "$(job_field "${job1}_4" JobState)" = JobState=CANCELLED ] && ok || fail "task 4 after scancel: $(job_field "${job1}_4" JobState)"
[ "$(ls slurm/out/*.dat 2>/dev/null | wc -l)" -eq 3 ] && [ ! -e slurm/out/N=60_seed=2.dat ] && ok ||
  fail "after the cancel: results $(ls slurm/out/*.dat 2>&1 | tr '\n' ' '), expected all but N=60_seed=2"
for i in 1 2 3 4; do
  log=slurm/out/logs/slurm-${job1}_$i.log
  grep -q "^demon sweep: task $i of 4 (N=[46]0_seed=[12])" "$log" 2>/dev/null && ok || fail "$log does not name its task"
done
grep -q "CANCELLED" "slurm/out/logs/slurm-${job1}_4.log" && ok || fail "task 4's log does not say it was cancelled"

# Submitted again: task 4 alone runs, and the sweep is complete.
(cd slurm && "$demon" sweep ../work.lua "${grid[@]}" --out out --slurm --cpus-per-task 2 >../job2 2>../err2)
[ $? -eq 0 ] && job2=$(cat job2) && [[ $job2 =~ ^[0-9]+$ ]] && ok || { fail "resubmit: no job id: $(cat job2 err2)"; exit 1; }
grep -q "3 done already: 1 submitted" err2 && ok || fail "resubmit: 1 task: $(cat err2)"
[ "$(job_field "$job2" ArrayTaskId)" = ArrayTaskId=4 ] && ok || fail "resubmit: array $(job_field "$job2" ArrayTaskId)"
scontrol show job "$job2" | grep -q "CPUs/Task=2" && ok || fail "--cpus-per-task 2 did not reach the job"
wait_array "$job2" && ok || failed=$((failed + 1))
[ "$(ls slurm/out/*.dat 2>/dev/null | wc -l)" -eq 4 ] && ok || fail "resumed: $(ls slurm/out/*.dat 2>&1 | wc -l) results, expected 4"
ls slurm/out/*.part 2>/dev/null | grep -q . && fail "partial results left in slurm/out" || ok

# Bit for bit: each result and the merged table.
same=1
for f in here/out/*.dat; do cmp -s "$f" "slurm/out/${f#here/out/}" || { same=0; echo "differs: ${f#here/out/}"; }; done
[ $same -eq 1 ] && ok || fail "Slurm's results differ from the sweep run here"
(cd here && "$demon" merge out >../here.dat) && (cd slurm && "$demon" merge out >../slurm.dat) && ok || fail "demon merge"
[ "$(grep -vcE '^(#|$)' slurm.dat)" -eq 4 ] && cmp -s here.dat slurm.dat && ok || fail "the merged tables differ: $(diff here.dat slurm.dat)"

# A sweep of point.lua with an account and each task's memory: both reach
# the job, the node (RealMemory from docs/slurm-one-node.conf) runs it, the
# submission says what it will cost from point.lua's declared estimate and
# the --time and --mem that would do, and the job is in the completion log
# the configuration keeps instead of sacct's database.
point=(--grid N=40,60 --seeds 2 --set cpp=200 --set warm=10 --out runs)
(cd slurm && "$demon" sweep "$src/scenarios/paper/point.lua" "${point[@]}" --slurm --account physics --mem 200M \
   --time 5 >../job5 2>../err5)
[ $? -eq 0 ] && job5=$(cat job5) && [[ $job5 =~ ^[0-9]+$ ]] && ok || { fail "point.lua --slurm: $(cat job5 err5)"; exit 1; }
cat err5
[ "$(job_field "${job5}_1" Account)" = Account=physics ] && ok || fail "--account physics: $(job_field "${job5}_1" Account)"
[ "$(job_field "${job5}_1" MinMemoryNode)" = MinMemoryNode=200M ] && ok || fail "--mem 200M: $(job_field "${job5}_1" MinMemoryNode)"
grep -q "^sweep: estimate (point.lua's own, from its declared cost): .* for 4 tasks, the longest about .*; for each task --time 1 --mem 100M would do" err5 &&
  ok || fail "point.lua --slurm: no estimate: $(cat err5)"
wait_array "$job5" && ok || failed=$((failed + 1))
[ "$(ls slurm/runs/*.dat 2>/dev/null | wc -l)" -eq 4 ] && ok || fail "point.lua on Slurm: $(ls slurm/runs 2>&1 | tr '\n' ' ')"
grep "JobId=${job5}_\?[0-9]* " "$tmp/cluster/log/jobcomp.log" 2>/dev/null | grep -q "JobState=COMPLETED" && ok ||
  fail "job $job5 is not in the completion log: $(tail -3 "$tmp/cluster/log/jobcomp.log" 2>&1)"

# A complete sweep submits nothing.
(cd slurm && "$demon" sweep ../work.lua "${grid[@]}" --out out --slurm >../job3 2>../err3) && [ ! -s job3 ] &&
  grep -q "nothing to submit" err3 && ok || fail "a complete sweep: $(cat job3 err3)"

# Without sbatch, --slurm says so and fails (the folder and the other commands are there).
mkdir bin && for c in sh mkdir ls test; do ln -s "$(command -v $c)" bin/$c; done
(cd here && PATH=$tmp/bin "$demon" sweep ../work.lua "${grid[@]}" --out new --slurm >/dev/null 2>../err4)
[ $? -eq 1 ] && grep -q "sbatch is not installed or not on PATH" err4 && ok || fail "no sbatch: $(cat err4)"
"$demon" sweep work.lua --time 5 >/dev/null 2>err5; [ $? -eq 2 ] && grep -q "is an option of --slurm" err5 && ok ||
  fail "--time without --slurm: $(cat err5)"

finish
