# SPDX-License-Identifier: GPL-3.0-or-later
# slurm_args.sh — `demon sweep --slurm` passes sbatch's options through
# (issue 24, item 5): --account, --qos, --mem and --constraint by name, any
# other as --sbatch-arg (repeatable), each one word, to the one sbatch of
# the submission; a value with a space, a --sbatch-arg that is not an
# option, or any of them without --slurm, is refused (exit status 2) before
# anything is submitted; a sweep whose last array squeue still lists is not
# submitted again.  sbatch and squeue here are stand-ins (sbatch records
# its arguments and prints a job id; the real one-node cluster is slurm.sh's).
# Usage: bash slurm_args.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

mkdir bin
cat >bin/sbatch <<EOF2
#!/bin/sh
for a in "\$@"; do printf '%s\n' "\$a"; done >"$tmp/sbatch.args"
echo 4242
EOF2
chmod +x bin/sbatch
cat >work.lua <<'EOF2'
local f = assert(io.open(demon.params.out, "w")) f:write("1\n") f:close()
EOF2

PATH=$tmp/bin:$PATH expect_run out 20 "--slurm with account, qos, mem, constraint, two sbatch-args" 0 "^4242$" \
  sweep work.lua --grid N=1,2 --out S --slurm --time 5 --account physics --qos short --mem 200M \
  --constraint avx2 --sbatch-arg --mail-type=END --sbatch-arg "--comment=demon sweep"
for want in --account=physics --qos=short --mem=200M --constraint=avx2 --mail-type=END "--comment=demon sweep" \
            --time=5 --array=1-2; do
  grep -qxF -- "$want" sbatch.args && ok || fail "sbatch was not given '$want': $(tr '\n' ' ' <sbatch.args)"
done
[ "$(tail -1 sbatch.args)" = S/logs/sweep.sbatch ] && ok || fail "the batch script is not sbatch's last argument"

# The array just submitted is still queued (squeue lists it): the same
# sweep is not submitted again; once squeue no longer lists it, it is.
[ "$(cat S/logs/slurm.job 2>/dev/null)" = 4242 ] && ok || fail "the job id is not recorded in S/logs/slurm.job"
printf '#!/bin/sh\necho 4242\n' >bin/squeue
chmod +x bin/squeue
rm -f sbatch.args
PATH=$tmp/bin:$PATH expect_run err 20 "a second submission while job 4242 is queued" 1 \
  "job 4242 of this sweep is still pending or running \(squeue -j 4242\)" \
  sweep work.lua --grid N=1,2 --out S --slurm --time 5
[ ! -e sbatch.args ] && ok || fail "sbatch was called while the sweep's job was queued"
printf '#!/bin/sh\n' >bin/squeue
PATH=$tmp/bin:$PATH expect_run out 20 "a second submission once job 4242 has left the queue" 0 "^4242$" \
  sweep work.lua --grid N=1,2 --out S --slurm --time 5
[ -e sbatch.args ] && ok || fail "sbatch was not called once the queue was empty"

# More than 1000 tasks: submitted with --yes only.
rm -f sbatch.args
PATH=$tmp/bin:$PATH expect_run err 20 "1001 tasks without --yes" 2 "1001 tasks to run, more than 1000: give --yes" \
  sweep work.lua --grid N=1:1001:1 --out Y --slurm
[ ! -e sbatch.args ] && [ ! -e Y ] && ok || fail "1001 tasks without --yes reached sbatch or made Y"
PATH=$tmp/bin:$PATH expect_run out 20 "1001 tasks with --yes" 0 "^4242$" \
  sweep work.lua --grid N=1:1001:1 --out Y --slurm --yes
grep -qx -- "--array=1-1001" sbatch.args && ok || fail "--yes: the array is not 1-1001: $(tr '\n' ' ' <sbatch.args)"

rm -f sbatch.args
PATH=$tmp/bin:$PATH expect_run err 10 "--mem with a space" 2 "--mem expects one word" \
  sweep work.lua --grid N=1 --out T --slurm --mem "2 G"
PATH=$tmp/bin:$PATH expect_run err 10 "--sbatch-arg that is no option" 2 "--sbatch-arg expects one of sbatch's options" \
  sweep work.lua --grid N=1 --out T --slurm --sbatch-arg physics
PATH=$tmp/bin:$PATH expect_run err 10 "--account without --slurm" 2 "--account is an option of --slurm" \
  sweep work.lua --grid N=1 --out T --account physics
PATH=$tmp/bin:$PATH expect_run err 10 "--sbatch-arg without --slurm" 2 "--sbatch-arg is an option of --slurm" \
  sweep work.lua --grid N=1 --out T --sbatch-arg --mail-type=END
[ ! -e sbatch.args ] && [ ! -e T ] && ok || fail "a refused submission reached sbatch or made T"

finish slurm_args
