# SPDX-License-Identifier: GPL-3.0-or-later
# checkpoint.sh — runs that survive, through the demon command.
#
#  1. SIGINT and SIGTERM, real signals to a real process in the middle of
#     a run with checkpoints — once while the engine runs, once while a
#     callback runs: exit status 130 / 143, a message naming the
#     checkpoint, a checkpoint that demon.load reads, and a second
#     `demon SCRIPT` (resume = true) that ends in exactly the state of a
#     run never interrupted (every double compared in %a), with every
#     callback's line in the output once and in order.
#  2. Bad checkpoint files, each refused by demon.load with exit status 1
#     and a message naming the file and what is wrong: missing, empty, a
#     folder, a foreign file, wrong magic, a future format version, the
#     other byte order, truncated at several lengths, trailing bytes,
#     flipped bytes in the header and in the data; and a checkpoint written
#     by an earlier build still loads, to exactly its state.
#  3. The same through sim:run{ resume = true }, and a bad run record
#     (named with its line).
# Usage: bash checkpoint.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# ** 1. Signals ***************************************************************

# The run: 400 disks, 1.5e6 collisions, a line per 25000, a checkpoint per
# 200000.  CALLBACK_WORK makes each callback busy (so a signal lands in it).
cat >run.lua <<'EOF'
local work, resume = tonumber(arg[1]), arg[2] == "resume"
local sim = demon.new { species = { { name = "a", count = 400 } }, packing = 0.2,
  restitution = 0.95, walls = { bottom = { sawtooth = 1 } }, seed = 3 }
local out = assert(io.open("calls.txt", resume and "a" or "w"))
local stats = sim:run { collisions = 1500000, every = 25000,
  call = function(s)
    for _ = 1, work do end
    out:write(s:collisions(), "\n")
    out:flush()
  end,
  checkpoint = "run.demon", checkpoint_every = 200000, resume = resume }
local p, t = sim:particles(), sim:totals()
local v = { t.time, t.energy_in, t.energy_lost, t.kinetic_integral.xx, t.virial.yy, stats.energy_in }
for i = 1, #p.x do v[#v + 1] = p.x[i]; v[#v + 1] = p.y[i]; v[#v + 1] = p.vx[i]; v[#v + 1] = p.vy[i] end
for i = 1, #v do v[i] = string.format("%a", v[i]) end
print(t.collisions, t.events, stats.collisions, table.concat(v, " "))
EOF

"$demon" run.lua 0 >whole.txt 2>whole.err || fail "the uninterrupted run: $(cat whole.err)"
seq 25000 25000 1500000 >expected_calls.txt

# interrupted NAME SIGNAL STATUS WORK: run, signal once some lines are out,
# check status and message, then resume and compare.
interrupted() {
  local name=$1 sig=$2 want=$3 work=$4
  rm -f run.demon run.demon.run calls.txt
  "$demon" run.lua "$work" >part.txt 2>part.err &
  local pid=$! waited=0
  while [ "$(cat calls.txt 2>/dev/null | wc -l)" -lt 4 ] && [ $waited -lt 300 ]; do
    sleep 0.05; waited=$((waited + 1))
  done
  kill -"$sig" "$pid"
  waited=0
  while kill -0 "$pid" 2>/dev/null && [ $waited -lt 100 ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"; wait "$pid"
    fail "$name: still running 10 s after SIG$sig"; return
  fi
  wait "$pid"
  local got=$?
  [ "$got" -eq "$want" ] && ok || fail "$name: exit status $got, expected $want: $(cat part.err)"
  grep -qE "interrupted.*the run is saved in run\.demon .*resume = true" part.err && ok ||
    fail "$name: message: $(cat part.err)"
  [ -s part.txt ] && fail "$name: printed the end of a run that did not end"
  "$demon" -e 'local s = demon.load("run.demon"); assert(s:collisions() > 0)' 2>load.err && ok ||
    fail "$name: the checkpoint does not load: $(cat load.err)"
  "$demon" run.lua "$work" resume >resumed.txt 2>resumed.err || fail "$name: resume: $(cat resumed.err)"
  cmp -s whole.txt resumed.txt && ok || fail "$name: the resumed run ends elsewhere than the whole run"
  cmp -s expected_calls.txt calls.txt && ok ||
    fail "$name: the callbacks' lines, interrupted and resumed, are not each boundary once: $(diff expected_calls.txt calls.txt | head -5)"
}
interrupted "SIGINT in the engine" INT 130 0
interrupted "SIGTERM in the engine" TERM 143 0
interrupted "SIGTERM in a callback" TERM 143 10000000
interrupted "SIGINT in a callback" INT 130 10000000
# the terminal gone: as SIGTERM (before, SIGHUP killed demon, nothing saved)
interrupted "SIGHUP in the engine" HUP 129 0
grep -q "interrupted by SIGHUP; the run is saved in run.demon" part.err && ok ||
  fail "SIGHUP: the message names it: $(cat part.err)"

# ** 2. Bad files ************************************************************

"$demon" -e 'demon.new { species = { { name = "a", count = 50 } }, packing = 0.1, seed = 2 }:save("good.demon")' ||
  fail "cannot save good.demon"
size=$(wc -c <good.demon)

# make NAME LUA: write NAME from good.demon's bytes `d` with the Lua
# expression LUA (a string).
make() {
  "$demon" -e "local f = assert(io.open('good.demon', 'rb')); local d = f:read('a'); f:close()
    local function flip(s, i) return s:sub(1, i - 1) .. string.char(s:byte(i) ~ 0x10) .. s:sub(i + 1) end
    local function u32(s, i, v) return s:sub(1, i - 1) .. string.pack('<I4', v) .. s:sub(i + 4) end
    f = assert(io.open('$1', 'wb')); f:write($2); f:close()" || fail "cannot make $1"
}

# refused NAME FILE PATTERN: demon.load(FILE) exits 1 with a message
# "demon.load: ..." that names FILE and matches PATTERN, on stderr.
refused() {
  local name=$1 file=$2 pattern=$3
  timeout 20 "$demon" -e "demon.load('$file')" >/dev/null 2>err.txt
  local got=$?
  if [ "$got" -eq 1 ] && grep -qE -- "demon.load: .*$pattern" err.txt && grep -qF "$file" err.txt &&
     ! grep -q "runtime error\|Sanitizer" err.txt; then ok
  else fail "$name: exit status $got, stderr: $(cat err.txt) (expected: $pattern)"; fi
}

refused "a missing file" missing.demon "cannot open missing.demon: No such file"
: >empty.demon
refused "an empty file" empty.demon "the file is empty"
mkdir folder.demon
refused "a folder" folder.demon "is it a folder"
cp run.lua foreign.demon
refused "a foreign file" foreign.demon "not a demon checkpoint \(wrong magic number\)"
make magic.demon "'DEMONSIX' .. d:sub(9)"
refused "wrong magic" magic.demon "wrong magic number"
make future.demon "u32(d, 9, 7)"
refused "a future version" future.demon "format version 7, but this demon reads versions 1 to 6 \(written by a newer demon\)"
make ancient.demon "u32(d, 9, 0)"
refused "version 0" ancient.demon "format version 0, but this demon reads versions 1 to 6\$"
make endian.demon "u32(d, 13, 0x04030201)"
refused "the other byte order" endian.demon "other byte order"
for n in 64 65 100 $((size / 2)) $((size - 9)) $((size - 1)); do
  make "cut$n.demon" "d:sub(1, $n)"
  refused "truncated to $n bytes" "cut$n.demon" "truncated"
done
# Shorter than the 64-byte header, with the magic number intact: refused
# (the engine calls it "not a demon checkpoint"; see docs/reliability.md).
for n in 8 40 63; do
  make "short$n.demon" "d:sub(1, $n)"
  refused "cut inside the header, $n bytes" "short$n.demon" "not a demon checkpoint"
done
make trailing.demon "d .. 'x'"
refused "trailing bytes" trailing.demon "trailing bytes"
for i in 65 100 $((size / 2)) $size; do
  make "flip$i.demon" "flip(d, $i)"
  refused "a flipped byte at $i" "flip$i.demon" "corrupt \(checksum does not match\)"
done
make flipsum.demon "flip(d, 41)"
refused "a flipped byte in the checksum" flipsum.demon "corrupt \(checksum does not match\)"
make fliplen.demon "flip(d, 33)"
refused "a flipped byte in the length" fliplen.demon "truncated|trailing bytes"

# A checkpoint of format 1 written by an earlier build (tests/data/) loads to
# exactly the state it held.  Format 1 was the engine's structs as they
# were; format 2 writes each field by name, format 3 adds the thermal walls,
# format 4 the joint flux tallies and the shares per compartment and species,
# format 5 the drag, the spins and the restitution laws, format 6 the
# vibrating plates, and the reader keeps reading formats 1 to 5 (state.c: get_particles_v1, get_walls,
# get_totals), so these files must always load.
cat >golden.lua <<'EOF2'
local s = demon.load(arg[1])
local p, t = s:particles(), s:totals()
local v = { t.time, t.energy_in, t.energy_lost, t.kinetic_integral.xx, t.virial.xy, s:tc() }
for i = 1, #p.x do v[#v + 1] = p.x[i]; v[#v + 1] = p.y[i]; v[#v + 1] = p.vx[i]; v[#v + 1] = p.vy[i] end
for i = 1, #v do v[i] = string.format("%a", v[i]) end
io.write(string.format("%d %d %d ", s:count(), t.collisions, t.events) .. table.concat(v, " ") .. "\n")
assert(s:run { collisions = 2000 }.collisions == 2000 and s:overlaps() == 0)
EOF2
data=$(cd "$(dirname "$0")/../data" && pwd)
"$demon" golden.lua "$data/checkpoint-format1.demon" >golden.txt 2>golden.err &&
  cmp -s golden.txt "$data/checkpoint-format1.state" && ok ||
  fail "the format-1 checkpoint of tests/data does not load to its state: $(cat golden.err)"

# The same for format 2 (demon 0.1.0 before thermal walls: walls saved as
# kind, padding, v0, and no energy per side), written with saw-tooth floor
# and right side, gravity and a separator.  Its state holds the walls and
# their impulses too, and the state after 2000 more collisions: the walls
# must be read back as they were for the run to go on (golden, below).
cat >golden2.lua <<'EOF2'
local s = demon.load(arg[1])
local function state()
  local p, t = s:particles(), s:totals()
  local v = { t.time, t.energy_in, t.energy_lost, t.kinetic_integral.xx, t.virial.xy, s:tc(), s:gravity() }
  for _, side in ipairs { "left", "right", "bottom", "top" } do
    local w = s:walls()[side]
    v[#v + 1] = type(w) == "table" and w.sawtooth or -1
    v[#v + 1] = t.wall_impulse[side].x
    v[#v + 1] = t.wall_impulse[side].y
  end
  for i = 1, #p.x do v[#v + 1] = p.x[i]; v[#v + 1] = p.y[i]; v[#v + 1] = p.vx[i]; v[#v + 1] = p.vy[i] end
  for i = 1, #v do v[i] = string.format("%a", v[i]) end
  io.write(string.format("%d %d %d ", s:count(), t.collisions, t.events) .. table.concat(v, " ") .. "\n")
end
state()
assert(s:run { collisions = 2000 }.collisions == 2000 and s:overlaps() == 0)
state()
EOF2
# golden NAME WHAT: tests/data/checkpoint-NAME.demon loaded and run on by
# golden2.lua prints exactly its .state.  Its first line, the state as
# loaded, is what the build that wrote the file had: it never changes.  Its
# second, the state 2000 collisions on, is the engine's of the day the
# file was last remade: a change that moves the round-off of every run
# (the grid that follows the gas, 831c436; the walls searched only in
# the cells they can reach, 2026-12-24; the collision rule applied along
# r, not a unit vector, 2026-12-24) remakes it, the first line checked
# to be unchanged.
golden() {
  "$demon" golden2.lua "$data/checkpoint-$1.demon" >"golden-$1.txt" 2>"golden-$1.err" &&
    cmp -s "golden-$1.txt" "$data/checkpoint-$1.state" && ok ||
    fail "$2: $(cat "golden-$1.err")"
}
golden format2 "the format-2 checkpoint of tests/data does not load to its state"

# And format 3 (before the joint flux tallies and the shares per
# compartment and species), written by demon 0.1.0 with two species, flux
# on, a separator, saw-tooth floor and ceiling and gravity: it loads with
# its shares counted afresh from its particles and runs on.
golden format3 "the format-3 checkpoint of tests/data does not load to its state"

# And format 4 (before the plates' friction, the spins and the
# restitution laws: no drag, no clock of its own, no energy_drag, smooth
# disks, constant laws), written by the build before it (15443fc) with two
# species, flux on, a separator, saw-tooth floor and ceiling and gravity;
# the file loads to that build's state, and runs 2000 collisions on.
golden format4 "the format-4 checkpoint of tests/data does not load to its state"
# A second one, from main 22ac06d, with two species, a matrix of alpha and
# tc, saw-tooth floor and ceiling: every pair loads as the constant law of
# its alpha, and the run goes on.
golden format4-alpha "the format-4 checkpoint with a matrix of alpha does not load to its state"
# And format 5 (before the vibrating plates), written by main 64228df with
# two species, drag, a matrix of roughness (smooth sides: the rough
# sides' tangential impulse had the wrong sign there), a viscoelastic
# and a threshold law, flux on and a separator: it loads with still plates
# and runs 2000 collisions on.
golden format5 "the format-5 checkpoint of tests/data does not load to its state"

# ** 3. The same through resume ***********************************************

cat >resume.lua <<'EOF'
local sim = demon.new { species = { { name = "a", count = 50 } }, packing = 0.1, seed = 2 }
sim:run { collisions = 20000, checkpoint = arg[1], resume = true }
EOF
"$demon" resume.lua r.demon 2>err.txt || fail "resume: the first run: $(cat err.txt)"
cp r.demon.run bad.demon.run
make bad.demon "flip(d, 100)"
timeout 20 "$demon" resume.lua bad.demon >/dev/null 2>err.txt
got=$?
[ "$got" -eq 1 ] && grep -q "sim:run: resume: bad.demon: corrupt" err.txt && ok ||
  fail "resume from a corrupt checkpoint: exit $got: $(cat err.txt)"
cp r.demon r2.demon
sed 's/^origin .*/origin zz/' r.demon.run >r2.demon.run
timeout 20 "$demon" resume.lua r2.demon >/dev/null 2>err.txt
got=$?
[ "$got" -eq 1 ] && grep -q "sim:run: resume: r2.demon.run:7: not a line of a demon run record" err.txt && ok ||
  fail "resume with a bad record: exit $got: $(cat err.txt)"
# Forged lines the reader must not take: a count past 2^63 (it was read as
# its first digits), a fingerprint of 17 digits, a count of 0, a unit the
# driver does not know.
forged=1
for edit in 's/^current \([0-9a-f]*\) .*/current \1 99999999999999999999 1/' \
            's/^current \([0-9a-f]*\) /current \10 /' \
            's/^current \([0-9a-f]*\) [0-9]* /current \1 0 /' \
            's/^unit .*/unit bogus/'; do
  cp r.demon rf$forged.demon
  sed "$edit" r.demon.run >rf$forged.demon.run
  if cmp -s r.demon.run rf$forged.demon.run; then
    fail "forged record $forged: the edit '$edit' changed nothing (the record's layout changed?)"
  else
    timeout 20 "$demon" resume.lua rf$forged.demon >/dev/null 2>err.txt
    got=$?
    [ "$got" -eq 1 ] && grep -q "rf$forged.demon.run:[0-9]*: not a line of a demon run record" err.txt && ok ||
      fail "resume with a forged record ($edit): exit $got: $(cat err.txt)"
  fi
  forged=$((forged + 1))
done
cp r.demon r3.demon
timeout 20 "$demon" resume.lua r3.demon >/dev/null 2>err.txt
got=$?
[ "$got" -eq 1 ] && grep -q "r3.demon has no run record r3.demon.run" err.txt && ok ||
  fail "resume without a record: exit $got: $(cat err.txt)"

finish checkpoint
