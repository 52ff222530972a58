# SPDX-License-Identifier: GPL-3.0-or-later
# crash.sh — a run killed by SIGKILL at any moment loses nothing.
#
# A run of 80 disks saves a checkpoint every 500 collisions (80 in all,
# each a record and a checkpoint written, fsync'ed and renamed).  It is run
# once whole, and its final state (every double in %a) is the reference.
# Then 30 times: the run is started afresh, killed with SIGKILL after a
# delay drawn from a fixed seed (a third of them in the first 20 ms —
# start-up, the first record, the first checkpoint — the rest anywhere up
# to 1.1 times the whole run's duration, so most land in a write, which is
# most of the run's time when fsync waits for the disk), and then:
#   * the checkpoint on disk, if there is one, loads (demon.load), and so
#     is whole and checksum-correct — never a partial file at its name;
#   * the run resumed (resume = true) ends in exactly the reference state,
#     bit for bit.
# How many kills found no checkpoint yet, a temporary file (killed inside
# a write) or a finished run is printed; at least one must have found a
# checkpoint in the middle of the run, else the test tested nothing.
# Usage: bash crash.sh path/to/demon
source "$(dirname "$0")/cli_lib.bash"

cat >run.lua <<'EOF'
local resume = arg[1] == "resume"
local sim = demon.new { species = { { name = "heavy", mass = 3, count = 40 }, { name = "light", count = 40 } },
  packing = 0.1, restitution = 0.9, walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
  separators = { { x = 0.5, from = 0.4, to = 1.0 } }, seed = 7 }
sim:run { collisions = 40000, checkpoint = "run.demon", checkpoint_every = 500, resume = resume }
local p, t = sim:particles(), sim:totals()
local v = { t.collisions, t.events, t.time, t.energy_in, t.energy_lost, t.virial.xy }
for i = 1, #p.x do v[#v + 1] = p.x[i]; v[#v + 1] = p.y[i]; v[#v + 1] = p.vx[i]; v[#v + 1] = p.vy[i] end
for i = 1, #v do v[i] = string.format("%a", v[i]) end
print(table.concat(v, " "))
EOF

now_ms() { date +%s%3N; }
start=$(now_ms)
"$demon" run.lua >whole.txt 2>whole.err || fail "the uninterrupted run: $(cat whole.err)"
whole_ms=$(($(now_ms) - start))
[ -s whole.txt ] || { echo "FAIL: no reference state"; exit 1; }
echo "the whole run: $whole_ms ms"

RANDOM=11                      # the delays are the same at every run of the test
trials=30 early=0 in_write=0 middle=0 finished=0
for k in $(seq 1 $trials); do
  rm -f run.demon run.demon.run run.demon.tmp.* run.demon.run.tmp.*
  if [ $((k % 3)) -eq 1 ]; then delay_ms=$((RANDOM % 20))
  else delay_ms=$((RANDOM * (whole_ms * 11 / 10 + 1) / 32768)); fi
  "$demon" run.lua >part.txt 2>part.err &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  status=$?
  if [ "$status" -eq 0 ]; then finished=$((finished + 1))
  elif [ "$status" -ne 137 ]; then fail "kill $k (after $delay_ms ms): exit status $status: $(cat part.err)"
  elif [ ! -e run.demon ]; then early=$((early + 1))
  else middle=$((middle + 1)); fi
  compgen -G "run.demon*.tmp.*" >/dev/null && in_write=$((in_write + 1))
  if [ -e run.demon ]; then
    "$demon" -e 'local s = demon.load("run.demon"); assert(s:count() == 80 and s:overlaps() == 0)' \
      2>load.err && ok || fail "kill $k (after $delay_ms ms): the checkpoint does not load: $(cat load.err)"
  fi
  "$demon" run.lua resume >resumed.txt 2>resumed.err ||
    fail "kill $k (after $delay_ms ms): resume: $(cat resumed.err)"
  cmp -s whole.txt resumed.txt && ok ||
    fail "kill $k (after $delay_ms ms): the resumed run ends elsewhere than the whole run"
done
echo "$trials kills: $early before the first checkpoint, $middle in the middle of the run" \
     "($in_write of them inside a write, a temporary file left), $finished after the end"
[ "$middle" -ge 1 ] && ok || fail "no kill landed in the middle of the run: the test tested nothing"

finish crash
