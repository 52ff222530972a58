-- SPDX-License-Identifier: GPL-3.0-or-later
-- overflow_values.lua — values whose products overflow in the engine are
-- refused, naming the key and the limit (issue 22, item 6; demon.h,
-- DM_SCALE_MAX and the rest; docs/lua-api.md, "Limits").  Before, each of
-- these made a sim: E = inf and overlaps with a thermal wall at 1e308,
-- inf/NaN energies with the others.  And the limits themselves are enough:
-- a sim at every edge of the ranges at once runs, keeps its totals finite
-- and its disks apart, and saves a checkpoint that loads again.

local test = require "testlib"

local one = { { name = "a", count = 20 } }
local function new(extra)
  local c = { species = one, packing = 0.1, seed = 3 }
  for k, v in pairs(extra) do c[k] = v end
  if c.packing == false then c.packing = nil end   -- a box given by its sides
  return demon.new(c)
end

-- Each refused with the key and the range, "demon.new: KEY: ...".
local refused = {
  { "walls.bottom: thermal wall temperature must be a number in [1e-30, 1e+30]",
    { walls = { bottom = { thermal = 1e308 } } } },
  { "walls.bottom: thermal wall temperature must be a number in [1e-30, 1e+30]",
    { walls = { bottom = { thermal = 1e-300 } } } },
  { "walls.top: saw-tooth speed must be a number in [0, 1e+30]",
    { walls = { top = { sawtooth = 1e154 } } } },
  { "width: 1e+300 is outside [1e-30, 1e+30]", { packing = false, width = 1e300, height = 1e300 } },
  { "temperature: 1e+308 is outside [1e-30, 1e+30] (or 0)", { temperature = 1e308 } },
  { "temperature: 1e-300 is outside [1e-30, 1e+30] (or 0)", { temperature = 1e-300 } },
  { "species[1].mass: 1e+300 is outside [1e-30, 1e+30]",
    { species = { { name = "a", count = 20, mass = 1e300 } } } },
  { "species[1].mass: 4.94066e-324 is outside [1e-30, 1e+30]",
    { species = { { name = "a", count = 20, mass = 5e-324 } } } },
  { "species[2].diameter: 1e-300 is outside [1e-30, 1e+30]",
    { species = { { name = "a", count = 2 }, { name = "b", count = 0, diameter = 1e-300 } } } },
  { "gravity: 1e+300 is outside [1e-30, 1e+30] (or 0)", { gravity = 1e300 } },
  -- a box of 10^7 diameters: a position's round-off, 2^-53 of it, would be
  -- 10^-9 of a diameter, the overlap tolerance
  { "width: 1e+07 is more than 1e+06 times the smallest diameter (1)",
    { packing = false, width = 1e7, height = 10 } },
}
for _, case in ipairs(refused) do
  local text, extra = case[1], case[2]
  test.fails_plain("demon.new: " .. text, new, extra)
end

-- The setters refuse the same values.
local s = new {}
test.fails_plain("sim:set: gravity: 1e+300 is outside [1e-30, 1e+30] (or 0)", s.set, s, { gravity = 1e300 })
test.fails_plain("walls.bottom: thermal wall temperature must be a number in [1e-30, 1e+30]",
                 s.set, s, { walls = { bottom = { thermal = 1e308 } } })
test.fails_plain("add: temperature: 1e+308 is outside [1e-30, 1e+30] (or 0)",
                 s.add, s, { species = "a", count = 1, temperature = 1e308 })
test.eq(s:count(), 20, "a refused change leaves the sim as it was")

-- Every edge at once: masses 1e-30 and 1e30 (a ratio of 1e60), the hottest
-- gas and walls, the fastest saw-tooth, the strongest gravity is not mixed
-- in (it would hold the gas on the floor) but has a sim of its own.
local edge = demon.new {
  species = { { name = "light", mass = 1e-30, count = 12 }, { name = "heavy", mass = 1e30, count = 12 } },
  packing = 0.2, temperature = 1e30, seed = 5,
  walls = { bottom = { sawtooth = 1e30 }, top = { thermal = 1e30 } },
  separators = { { x = 0.5, from = 0.4 } },
}
edge:run { collisions = 1000 }
local function all_finite(t, where)
  for k, v in pairs(t) do
    if type(v) == "table" then all_finite(v, where .. "." .. k)
    elseif type(v) == "number" then test.check(v == v and math.abs(v) < math.huge, "%s.%s = %g is finite", where, k, v) end
  end
end
all_finite(edge:totals(), "totals")
test.eq(edge:overlaps(), 0, "no overlap at the edges of the ranges")
local e = edge:energy()
test.check(e > 0 and e < math.huge, "the kinetic energy %g is finite", e)
local path = os.tmpname()
edge:save(path)
local back = demon.load(path)
test.eq(back:count(), 24, "a state at the edges loads again")
os.remove(path)

local heavy = demon.new { species = { { name = "a", count = 10, mass = 1e30 } }, packing = 0.05,
                          gravity = 1e30, temperature = 1e30, walls = { bottom = { sawtooth = 1 } } }
heavy:run { collisions = 200 }
all_finite(heavy:totals(), "gravity 1e30: totals")
test.eq(heavy:overlaps(), 0, "no overlap under gravity 1e30")

-- The smallest box per diameter allowed runs too: 10^6 diameters wide.
local wide = demon.new { species = { { name = "a", count = 30 } }, width = 1e6, height = 10, seed = 2 }
wide:run { collisions = 100 }
test.eq(wide:overlaps(), 0, "no overlap in a box 10^6 diameters wide")
test.done()
