-- SPDX-License-Identifier: GPL-3.0-or-later
-- plate.lua — the vibrating plate through the Lua API:
-- { vibrating = { amplitude, frequency, phase, restitution, waveform } } on
-- the bottom and the top, read back by sim:walls(), sim:plate(side), a
-- change of walls in the middle of a run, a checkpoint, a copy, and bad
-- input (tests/engine/plate.c tests the laws).

local test = require "testlib"
local eq, fails, check, near = test.eq, test.fails, test.check, test.near

local shaken = {
  species = { { name = "heavy", mass = 4, count = 30 }, { name = "light", count = 30 } },
  packing = 0.05, restitution = 0.9, gravity = 0.5, seed = 7,
  walls = { bottom = { vibrating = { amplitude = 0.4, frequency = 0.5, phase = 1, restitution = 0.9 } },
            top = "elastic" },
  separators = { { x = 0.5, from = 0.5 } },
}
local s = demon.new(shaken)
local w = s:walls().bottom.vibrating
eq(w.amplitude, 0.4, "amplitude read back")
eq(w.frequency, 0.5, "frequency read back")
eq(w.phase, 1, "phase read back")
near(w.restitution, 0.9, 1e-15, "restitution read back")
eq(w.waveform, "sine", "a sine by default")
-- the plate where it says: A (1 + sin(2 pi f t + phase)), and its speed
local function expected(t)
  local theta = 2 * math.pi * 0.5 * t + 1
  return 0.4 * (1 + math.sin(theta)), 0.4 * 2 * math.pi * 0.5 * math.cos(theta)
end
local y, v = s:plate("bottom")
local ey, ev = expected(0)
near(y, ey, 1e-15, "the plate at t = 0")
near(v, ev, 1e-15, "its speed at t = 0")
local top, vtop = s:plate("top")
local _, L = s:box()
eq(top, L, "a still ceiling at L")
eq(vtop, 0, "and still")
s:run { time = 37.25 }
y, v = s:plate("bottom")
ey, ev = expected(37.25)
near(y, ey, 1e-12, "the plate at t = 37.25")
near(v, ev, 1e-12, "its speed at t = 37.25")
eq(s:overlaps(), 0, "no disk through the plate")
check(s:totals().hits.bottom > 100, "the plate is hit (%d)", s:totals().hits.bottom)

-- walls = sim:walls() round-trips, and a copy and a checkpoint go on as the run
local again = demon.new(shaken)
again:set { walls = again:walls() }
again:run { time = 37.25 }
eq(again:totals().collisions, s:totals().collisions, "set to its own walls: the same run")
local path = os.tmpname()
s:save(path)
local c = demon.load(path)
os.remove(path)
local d = s:copy()
s:run { collisions = 5000 }
c:run { collisions = 5000 }
d:run { collisions = 5000 }
eq(c:time(), s:time(), "a checkpoint goes on as the run")
eq(d:time(), s:time(), "a copy goes on as the run")
eq(test.text(c:particles().y), test.text(s:particles().y), "every disk where it was")

-- a saw-tooth plate, and plates switched on in the middle of a run
local st = demon.new { species = { { name = "a", count = 40 } }, packing = 0.05, seed = 2,
                       walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } } }
st:run { collisions = 2000 }
local t0 = st:totals()
st:set { walls = { bottom = { vibrating = { amplitude = 0.1, frequency = 5, waveform = "sawtooth" } },
                   top = { vibrating = { amplitude = 0.1, frequency = 5, waveform = "sawtooth" } } } }
eq(st:walls().top.vibrating.waveform, "sawtooth", "waveform read back")
local e0 = st:energy()
st:run { collisions = 20000 }
local t = st:totals()
local given, lost = t.energy_in - t0.energy_in, t.energy_lost - t0.energy_lost
near(st:energy() - e0, given - lost, 1e-12 * (given + lost + e0), "the books, from the change on")
eq(st:overlaps(), 0, "no overlaps")

-- bad input names the key and says what was expected
local function with_bottom(bottom, extra)
  local cfg = { species = { { name = "a", count = 5 } }, packing = 0.02,
                walls = { bottom = bottom } }
  for k, v in pairs(extra or {}) do cfg[k] = v end
  return cfg
end
fails("walls%.bottom%.vibrating: amplitude is missing", demon.new,
      with_bottom { vibrating = { frequency = 1 } })
fails("walls%.bottom%.vibrating: frequency is missing", demon.new,
      with_bottom { vibrating = { amplitude = 1 } })
fails("walls%.bottom%.vibrating%.amplitude: expected a number > 0", demon.new,
      with_bottom { vibrating = { amplitude = -1, frequency = 1 } })
fails("walls%.bottom%.vibrating%.restitution: expected a number in %[0, 1%]", demon.new,
      with_bottom { vibrating = { amplitude = 0.1, frequency = 1, restitution = 2 } })
fails('walls%.bottom%.vibrating%.waveform: expected "sine" or "sawtooth"', demon.new,
      with_bottom { vibrating = { amplitude = 0.1, frequency = 1, waveform = "square" } })
fails("walls%.bottom%.vibrating: unknown key 'amplitud'", demon.new,
      with_bottom { vibrating = { amplitud = 0.1, frequency = 1 } })
fails("walls%.bottom: a vibrating plate is given alone", demon.new,
      with_bottom { vibrating = { amplitude = 0.1, frequency = 1 }, sawtooth = 1 })
fails("walls%.left: only the bottom and the top can vibrate", demon.new,
      { species = { { name = "a", count = 5 } }, packing = 0.02,
        walls = { left = { vibrating = { amplitude = 0.1, frequency = 1 } } } })
fails("lower end stands within a diameter of the vibrating bottom's sweep", demon.new,
      with_bottom({ vibrating = { amplitude = 2, frequency = 1 } },
                  { separators = { { x = 0.5, from = 0.05 } } }))
fails('sim:plate: expected "bottom" or "top", got string .left.', s.plate, s, "left")
-- a failed change leaves the run as it was
local before = s:walls()
fails("walls%.bottom%.vibrating%.frequency: expected a number > 0", s.set, s,
      { walls = { bottom = { vibrating = { amplitude = 0.1, frequency = 0 } } } })
eq(test.text(s:walls()), test.text(before), "the walls as they were")
test.done()
