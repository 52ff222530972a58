# SPDX-License-Identifier: GPL-3.0-or-later
# write_fail.sh — a write that fails loses nothing and says why.
#
# Three ways a write fails: the file size limit (ulimit -f: the process
# must not be killed by SIGXFSZ, the write fails with EFBIG), a read-only
# folder, and a folder that is missing (or is a file).  For each writer —
# the checkpoints of sim:run, sim:save, demon.output.atomic_write,
# demon.output.open_series, demon.columns.write and .open, and the results of
# demon sweep — the law is the same:
#   * the command exits with status 1 (not killed by a signal) and a
#     message that names the file and the reason (the system's strerror);
#   * the file already at the target name is byte for byte what it was
#     (and a checkpoint still loads), and no temporary file is left beside
#     it;
#   * a checkpointed run, resumed once the write can succeed, ends bit for
#     bit where the run never disturbed ends; a sweep, its merged table.
# A read-only folder, as root (root ignores permissions): `chattr +i` (an
# immutable folder: nothing created or renamed in it), else a read-only
# bind mount of the folder over itself; as another user, chmod a-w.
# Usage: bash write_fail.sh path/to/demon
source "$(dirname "$0")/cli_lib.bash"

# ** Read-only folders *************************************************

ro_dirs=()
# readonly_dir DIR: make DIR read-only, even for root.
readonly_dir() {
  if [ "$(id -u)" -ne 0 ]; then chmod a-w "$1" && ro_dirs+=("chmod:$1") && return 0; fi
  if chattr +i "$1" 2>/dev/null; then ro_dirs+=("chattr:$1"); return 0; fi
  if mount --bind "$1" "$1" 2>/dev/null; then
    if mount -o remount,ro,bind "$1" 2>/dev/null; then ro_dirs+=("mount:$1"); return 0; fi
    umount "$1"
  fi
  echo "FAIL: cannot make a read-only folder here (chattr +i, a read-only bind mount)"
  return 1
}
# writable_dir DIR: undo readonly_dir.
writable_dir() {
  local k
  for k in "${!ro_dirs[@]}"; do
    case ${ro_dirs[$k]} in
      "chmod:$1") chmod u+w "$1" ;;
      "chattr:$1") chattr -i "$1" ;;
      "mount:$1") umount "$1" ;;
      *) continue ;;
    esac
    unset "ro_dirs[$k]"
  done
}
cleanup_hook() {
  local e
  for e in "${ro_dirs[@]}"; do writable_dir "${e#*:}"; done
}
reason='(File too large|Read-only file system|Operation not permitted|Permission denied|No such file or directory|Not a directory)'

# expect_failure NAME STATUS ERRFILE PATTERN: the exit status was 1 and the
# message matches PATTERN (which names the file and the reason).
expect_failure() {
  local name=$1 status=$2 errfile=$3 pattern=$4
  [ "$status" -eq 1 ] && ok || fail "$name: exit status $status, expected 1: $(cat "$errfile")"
  grep -qE -- "$pattern" "$errfile" && ok || fail "$name: the message: '$(cat "$errfile")', expected /$pattern/"
}
# untouched NAME FILE COPY: FILE is still COPY, and no temporary file
# (FILE.tmp.*, FILE.part) is left.
untouched() {
  cmp -s "$2" "$3" && ok || fail "$1: $2 changed"
  compgen -G "$2.tmp.*" >/dev/null || [ -e "$2.part" ] && fail "$1: a temporary file left: $(ls "$2".*)" || ok
}

# ** 1. Checkpoints of a run ********************************************

# ck.lua MODE: the run, 80 disks, a checkpoint every 2000 collisions.
# MODE die: stops itself (an error in a callback) after 10000 collisions,
# leaving a checkpoint; resume: resumes; anything else: a fresh run.
# Prints the final state in %a.
cat >ck.lua <<'EOF'
local mode, path = arg[1], arg[2] or "d/run.demon"
local sim = demon.new { species = { { name = "heavy", mass = 3, count = 40 }, { name = "light", count = 40 } },
  packing = 0.1, restitution = 0.9, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4, to = 1.0 } }, seed = 7 }
sim:run { collisions = 20000, every = 2500, checkpoint = path, checkpoint_every = 2000, resume = mode == "resume",
  call = function(s) if mode == "die" and s:collisions() >= 10000 then error("stopped here", 0) end end }
local p, t = sim:particles(), sim:totals()
local v = { t.collisions, t.events, t.time, t.energy_in, t.energy_lost }
for i = 1, #p.x do v[#v + 1] = p.x[i]; v[#v + 1] = p.y[i]; v[#v + 1] = p.vx[i]; v[#v + 1] = p.vy[i] end
for i = 1, #v do v[i] = string.format("%a", v[i]) end
print(table.concat(v, " "))
EOF
mkdir d
"$demon" ck.lua fresh >whole.txt 2>err || fail "the whole run: $(cat err)"
rm -f d/*

# checkpoint_fails NAME HOW: a run stopped half-way, resumed with HOW
# (fsize or readonly) in the way of its next save, then resumed freely.
checkpoint_fails() {
  local name=$1 how=$2 status
  rm -rf d && mkdir d
  "$demon" ck.lua die >/dev/null 2>err
  grep -q "stopped here" err || fail "$name: the first half: $(cat err)"
  cp d/run.demon before.demon
  if [ "$how" = fsize ]; then
    (ulimit -f 8; exec "$demon" ck.lua resume) >out 2>err    # 8 KiB: a checkpoint is 14 KiB
  else
    readonly_dir d || return
    "$demon" ck.lua resume >out 2>err
  fi
  status=$?
  [ "$how" = fsize ] || writable_dir d
  expect_failure "$name" $status err "^demon: ck.lua:5: sim:run: checkpoint: cannot write d/run\.demon(\.run)?: $reason\$"
  [ -s out ] && fail "$name: the run went on to its end"
  untouched "$name" d/run.demon before.demon
  compgen -G "d/run.demon.run.tmp.*" >/dev/null && fail "$name: a temporary run record left" || ok
  "$demon" -e 'assert(demon.load("d/run.demon"):count() == 80)' 2>err && ok ||
    fail "$name: the checkpoint left does not load: $(cat err)"
  "$demon" ck.lua resume >resumed.txt 2>err || fail "$name: resume: $(cat err)"
  cmp -s whole.txt resumed.txt && ok || fail "$name: the resumed run ends elsewhere than the whole run"
}
checkpoint_fails "a checkpoint over the file size limit" fsize
checkpoint_fails "a checkpoint in a read-only folder" readonly

# A folder that is missing, or a file: refused before the run starts.
: >plain
for where in gone/run.demon plain/run.demon; do
  "$demon" ck.lua fresh "$where" >out 2>err
  expect_failure "a checkpoint in $where" $? err \
    "sim:run: checkpoint: cannot write $where\.run: (No such file or directory|Not a directory)\$"
  [ -s out ] && fail "a checkpoint in $where: the run went on"
done
[ -e gone ] && fail "a folder was made for a checkpoint" || ok

# ** 2. sim:save, demon.output, demon.columns ******************************

mkdir s
"$demon" -e 'demon.new { species = { { name = "a", count = 200 } }, packing = 0.1, seed = 2 }:save("s/x.demon")
  require("demon.output").atomic_write("s/x.txt", "the old text\n")
  require("demon.columns").write("s/x.dat", { names = { "k" }, rows = { { 1 } } })' 2>err ||
  fail "cannot make the old files: $(cat err)"
cp s/x.demon old.demon; cp s/x.txt old.txt; cp s/x.dat old.dat
save='demon.new { species = { { name = "a", count = 200 } }, packing = 0.1, seed = 3 }:save(P)'
atomic='require("demon.output").atomic_write(P, string.rep("new text\n", 2000))'
columns='local r = {} for i = 1, 2000 do r[i] = { i, i / 7 } end
  require("demon.columns").write(P, { names = { "k", "x" }, rows = r })'
stream='local w = require("demon.columns").open(P, { names = { "k", "x" } })
  for i = 1, 2000 do w:row { i, i / 7 } end w:close()'
series='local s = require("demon.output").open_series(P, { "k", "x" }) for i = 1, 2000 do s:row(i, i / 7) end'

# whole_file_fails NAME HOW LUA FILE OLD PATTERN: LUA (with P = FILE) under
# HOW (fsize, readonly) fails with PATTERN and leaves FILE as OLD.
whole_file_fails() {
  local name=$1 how=$2 code=$3 file=$4 old=$5 pattern=$6 status
  if [ "$how" = fsize ]; then
    (ulimit -f 8; exec "$demon" -e "local P = '$file'; $code") >/dev/null 2>err
    status=$?
  else
    readonly_dir s || return
    "$demon" -e "local P = '$file'; $code" >/dev/null 2>err
    status=$?
    writable_dir s
  fi
  expect_failure "$name" $status err "$pattern: cannot write ${file//./\\.}: $reason\$"
  untouched "$name" "$file" "$old"
}
for how in fsize readonly; do
  whole_file_fails "sim:save, $how" $how "$save" s/x.demon old.demon "sim:save"
  "$demon" -e 'assert(demon.load("s/x.demon"):count() == 200)' 2>err && ok ||
    fail "sim:save, $how: the old checkpoint does not load: $(cat err)"
  whole_file_fails "atomic_write, $how" $how "$atomic" s/x.txt old.txt "demon.output.atomic_write"
  whole_file_fails "columns.write, $how" $how "$columns" s/x.dat old.dat "demon\.columns\.write"
  whole_file_fails "columns.open, $how" $how "$stream" s/x.dat old.dat "demon\.columns\.(open|row|close)"
done
whole_file_fails "open_series over an old file, read-only" readonly "$series" s/x.dat old.dat "demon.output.open_series"
(ulimit -f 8; exec "$demon" -e "local P = 's/series.dat'; $series") >/dev/null 2>err
expect_failure "open_series, fsize" $? err "demon.output: cannot write s/series\.dat: File too large\$"
for where in gone/x plain/x; do
  for code in "$save" "$atomic" "$columns" "$stream" "$series"; do
    "$demon" -e "local P = '$where'; $code" >/dev/null 2>err
    expect_failure "${code:0:30}... in $where" $? err \
      "cannot write $where: (No such file or directory|Not a directory)\$"
  done
done

# ** 3. The results of a sweep *****************************************

cat >work.lua <<'EOF'
local P = demon.params
local sim = demon.new { species = { { name = "a", count = P.N } }, packing = 0.05, seed = P.seed,
                        walls = { bottom = { sawtooth = 1 } } }
sim:run { per_particle = 200 }
require("demon.columns").write(P.out, { names = { "T" }, rows = { { sim:temperature() } } })
EOF
grid=(--grid N=20,30 --seeds 2 --jobs 2)
"$demon" sweep work.lua "${grid[@]}" --out W >log 2>&1 || fail "the sweep: $(cat log)"
"$demon" merge W >whole.merged 2>err || fail "merge: $(cat err)"
cp W/N=30_seed=2.dat old.result
rm W/N=20_seed=1.dat
if readonly_dir W; then
  "$demon" sweep work.lua "${grid[@]}" --out W >log 2>&1
  status=$?
  writable_dir W
  expect_failure "a sweep's result in a read-only folder" $status log \
    "N=20_seed=1 failed \(exit 1\): .*cannot write W/N=20_seed=1\.dat: $reason"
  untouched "a sweep's result in a read-only folder" W/N=30_seed=2.dat old.result
  [ -e W/N=20_seed=1.dat ] && fail "a sweep in a read-only folder wrote its result" || ok
  compgen -G "W/*.tmp.*" >/dev/null && fail "temporary files left in W: $(ls W)" || ok
fi
"$demon" sweep work.lua "${grid[@]}" --out W >log 2>&1 || fail "the sweep resumed: $(cat log)"
"$demon" merge W >resumed.merged 2>err || fail "merge: $(cat err)"
cmp -s whole.merged resumed.merged && ok || fail "the resumed sweep merges to another table"

finish write_fail
