# SPDX-License-Identifier: GPL-3.0-or-later
# sweep_cost.sh — demon sweep says what a sweep will cost before it runs
# or submits it (issue 24: "sweeps that guard the compute"), from the
# script's own declared estimate (demon.args): a local sweep's first line,
# the refusal of more than 1000 tasks, and a --slurm submission, with the
# --time and --mem a task would want and a note where those given are
# below the estimate; only the tasks still to run count; a script that
# declares no estimate is said to, and nothing is guessed.  The numbers
# are point.lua's declaration applied by hand: a run is N/2 (warm + cpp)
# collisions at 8e5 a second, and 6 MB + 72 B x (N1 + 1)(N2 + 1) + 150 B
# x cpp/every of memory.  sbatch is a stand-in (the real one-node
# cluster is slurm.sh's).
# Usage: bash sweep_cost.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
point=$src/scenarios/paper/point.lua

mkdir bin
printf '#!/bin/sh\necho 4242\n' >bin/sbatch
chmod +x bin/sbatch

# N = 200 and 2000, 2 seeds, the defaults (cpp 20000, warm 1000):
# 2 x (100 + 1000) x 21000 / 8e5 = 57.75 s = 0.016 core-hours; the longest
# 26.25 s; N = 2000: 6e6 + 72 x 1001^2 + 150 x 20000 = 81144072 B = 77.4 MiB;
# --time: 2 x 26.25 s, up to whole minutes, 1; --mem: 1.5 x 77.4 MiB, 117M.
PATH=$tmp/bin:$PATH expect_run err 20 "--slurm: the estimate" 0 \
  "^sweep: estimate \(point\.lua's own, from its declared cost\): 0\.02 core-hours \(58 s of one core\) for 4 tasks, the longest about 26 s, at most 77 MB a task; for each task --time 1 --mem 117M would do" \
  sweep "$point" --grid N=200,2000 --seeds 2 --out A --slurm
! grep -q "note:" err && ok || fail "notes without --time or --mem: $(cat err)"

PATH=$tmp/bin:$PATH expect_run err 20 "--time and --mem below the estimate" 0 \
  "^sweep: note: --time 0:10 is less than the longest task's estimate \(26 s\)" \
  sweep "$point" --grid N=200,2000 --seeds 2 --out B --slurm --time 0:10 --mem 50M
grep -q "^sweep: note: --mem 50M is less than the most a task needs (77 MB)" err && ok || fail "--mem 50M: $(cat err)"
PATH=$tmp/bin:$PATH expect_run err 20 "--time and --mem enough" 0 "" \
  sweep "$point" --grid N=200,2000 --seeds 2 --out C --slurm --time 1 --mem 1G
! grep -q "note:" err && ok || fail "notes with --time 1 --mem 1G: $(cat err)"

# A script with no declared estimate: said, nothing guessed.
cat >work.lua <<'EOF2'
local f = assert(io.open(demon.params.out, "w")) f:write("1\n") f:close()
EOF2
PATH=$tmp/bin:$PATH expect_run err 20 "--slurm: no estimate" 0 \
  "^sweep: no estimate of the cost: work\.lua declares none" sweep work.lua --grid N=1,2 --out D --slurm

# More than 1000 tasks: the refusal says what they would cost:
# sum over N = 200..2000 of N/2 x 21000 / 8e5 = 0.013125 x 1981100 s = 7.22 h.
expect_run err 20 "1801 tasks: the cost in the refusal" 2 \
  "give --yes .*; estimate \(point\.lua's own, from its declared cost\): 7\.22 core-hours \(7\.2 h of one core\) for 1801 tasks" \
  sweep "$point" --grid N=200:2000:1 --out E

# A local sweep: its first line, for the tasks still to run only.
expect_run err 60 "a local sweep: the estimate" 0 \
  "^sweep: estimate \(point\.lua's own, from its declared cost\): 0\.00 core-hours \(0 s of one core\) for 2 tasks, .*; about 0 s on 1 core$" \
  sweep "$point" --grid N=20,40 --set cpp=50 --set warm=5 --out L --jobs 1
rm L/N=40_seed=1.dat
expect_run err 60 "a resumed sweep: the missing task alone" 0 "for 1 tasks" \
  sweep "$point" --grid N=20,40 --set cpp=50 --set warm=5 --out L --jobs 1
expect_run err 60 "a complete sweep: no estimate" 0 "" \
  sweep "$point" --grid N=20,40 --set cpp=50 --set warm=5 --out L --jobs 1
! grep -q "estimate" err && ok || fail "a complete sweep gave an estimate: $(cat err)"
expect_run err 60 "--quiet: no estimate" 0 "-" \
  sweep "$point" --grid N=20,60 --set cpp=50 --set warm=5 --out Q --jobs 1 --quiet

finish sweep_cost
