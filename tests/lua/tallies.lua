-- SPDX-License-Identifier: GPL-3.0-or-later
-- tallies.lua — the tallies per compartment and species are exact
-- bookkeeping: every identity below holds to the last crossing, and to
-- round-off for the sums of doubles.
--
-- In a box split by a wall with an opening, two species (and one):
--  - joint tallies: over (n1, n2) the time adds up to the time since the
--    tallies began, per compartment; summed over n1 + n2 = n it is the
--    one-species tally time[n]; the departures add up to the 1-D ones;
--  - per compartment and species, departures - arrivals = the population
--    lost since the start (the arrivals into one compartment of two are
--    the departures from the other);
--  - the crossings per compartment, species and way add up to
--    totals.gate_crossings, and a compartment is left only through the
--    boundaries it has (the leftmost has none on its left);
--  - the partial kinetic integrals and virials add up to the totals'
--    kinetic_integral and virial, with gravity and without;
--  - the flux off: no joint tallies (a clear error); more than two
--    species: no joint tallies, the 1-D ones as ever.
-- Sums of M doubles of one sign agree to M x DBL_EPSILON relative (each
-- addition rounds once); for the tensors' off-diagonal parts, of either
-- sign, relative to the diagonal's size.

local test = require "testlib"
local EPS = 2.0 ^ -52

-- a and b, sums of `terms` doubles of size up to `scale`, agree to round-off
local function near(a, b, terms, scale, what) test.near(a, b, 4 * terms * EPS * scale, what) end

local function mixture(extra)
  local c = {
    species = { { name = "heavy", mass = 3, count = 70 }, { name = "light", mass = 1, diameter = 0.8, count = 50 } },
    packing = 0.05, restitution = 0.9,
    walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
    separators = { { x = 0.5, from = 0.25 } },
    flux = true, seed = 5,
  }
  for k, v in pairs(extra or {}) do c[k] = v end
  return demon.new(c)
end

local function sum(t) local s = 0 for _, v in ipairs(t) do s = s + v end return s end

-- The joint tallies of compartment c against the 1-D ones, and the time.
local function check_joint(sim, c, elapsed, what)
  local j = sim:flux_joint { compartment = c }
  local names = j.species
  local f = sim:flux { compartment = c }
  local by_n = {}
  for i = 1, #j.time do
    local n = j.n1[i] + j.n2[i]
    by_n[n] = (by_n[n] or 0) + j.time[i]
    assert(j.n1[i] <= j.N1 and j.n2[i] <= j.N2, what .. ": a state beyond N1, N2")
    assert(i == 1 or j.n1[i] > j.n1[i - 1] or (j.n1[i] == j.n1[i - 1] and j.n2[i] > j.n2[i - 1]),
           what .. ": states ordered by n1 then n2")
  end
  local intervals = sum(f.out) + sum(sim:flux { compartment = 3 - c }.out) + 1
  near(sum(j.time), elapsed, intervals, elapsed, what .. ": joint time = elapsed time")
  for n = 0, #f.time - 1 do
    near(by_n[n] or 0, f.time[n + 1], intervals, elapsed, what .. ": joint time over n1 + n2 = " .. n)
  end
  for k = 1, #names do
    local one = sum(sim:flux { compartment = c, species = names[k] }.out)
    assert(sum(j["out" .. k]) == one,
           string.format("%s: joint departures of %s %g, 1-D %g", what, names[k], sum(j["out" .. k]), one))
  end
  return j
end

local function check_tensor(a, b, terms, what)
  local scale = math.abs(b.xx) + math.abs(b.yy)
  for _, ij in ipairs { "xx", "xy", "yx", "yy" } do near(a[ij], b[ij], terms, scale, what .. "." .. ij) end
end

local function check(sim, what, t0, counts0)
  local tot = sim:totals()
  local elapsed = sim:time() - t0
  local j = { check_joint(sim, 1, elapsed, what .. ", left"), check_joint(sim, 2, elapsed, what .. ", right") }
  local counts = sim:counts()
  local crossings = 0
  for k, name in ipairs(j[1].species) do
    local out_left, out_right = sum(j[1]["out" .. k]), sum(j[2]["out" .. k])
    assert(out_left - out_right == counts0[1][name] - counts[1][name],
           string.format("%s: %s: departures - arrivals %g, population lost %d", what, name,
                         out_left - out_right, counts0[1][name] - counts[1][name]))
    for c = 1, 2 do
      local l, r = sim:gate_crossings { compartment = c, species = name }
      crossings = crossings + l + r
      assert((c == 1 and l or r) == 0, what .. ": a crossing through a side of the box")
      assert(l + r == sum(j[c]["out" .. k]), what .. ": crossings = departures tallied")
    end
  end
  assert(crossings == tot.gate_crossings,
         string.format("%s: crossings %d, totals.gate_crossings %d", what, crossings, tot.gate_crossings))
  assert(crossings > 100, what .. ": particles do pass through the opening")
  local p = sim:partial_pressure {}
  check_tensor(p.kinetic_integral, tot.kinetic_integral, tot.events, what .. ": kinetic integral")
  check_tensor(p.virial, tot.virial, tot.collisions, what .. ": virial")
  local heavy = sim:partial_pressure { species = "heavy" }.kinetic_integral.yy
  assert(heavy > 0 and heavy < tot.kinetic_integral.yy, what .. ": the heavy grains' share")
end

local function counts_of(sim)
  local c = sim:counts()
  return { { heavy = c[1].heavy, light = c[1].light }, { heavy = c[2].heavy, light = c[2].light } }
end

for _, g in ipairs { 0, 0.05 } do
  local sim = mixture { gravity = g }
  local what = "gravity " .. g
  local c0 = counts_of(sim)
  sim:run { per_particle = 300 }
  check(sim, what, 0, c0)
  -- mid-way in time (an open interval in the tallies), and after a reset
  sim:run { time = sim:time() + 0.37 }
  check(sim, what .. ", mid-way", 0, c0)
  sim:flux_reset()
  local t1, c1 = sim:time(), counts_of(sim)
  local x0 = sim:totals().gate_crossings
  sim:run { per_particle = 100 }
  local j = sim:flux_joint { compartment = 1 }
  near(sum(j.time) + sum(sim:flux_joint { compartment = 2 }.time), 2 * (sim:time() - t1),
       sim:totals().gate_crossings - x0 + 1, sim:time(), what .. ": joint time since the reset")
end

-- One species: the second population is always 0.
local one = demon.new { species = { { name = "disk", count = 80 } }, packing = 0.05, restitution = 0.9,
                        walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },
                        separators = { { x = 0.5, from = 0.25 } }, flux = true, seed = 2 }
one:run { per_particle = 200 }
local j = one:flux_joint { compartment = 1 }
assert(j.N2 == 0 and j.N1 == 80 and #j.species == 1, "one species: N1 = N, N2 = 0")
for i = 1, #j.n2 do assert(j.n2[i] == 0 and j.out2[i] == 0, "one species: n2 = 0") end
local f = one:flux { compartment = 1 }
for i = 1, #j.n1 do near(j.time[i], f.time[j.n1[i] + 1], 1, 0, "one species: joint time = 1-D time") end

-- No joint tallies without the flux, nor with three species.
local function refused(f, pattern, what)
  local ok, err = pcall(f)
  test.check(not ok and tostring(err):find(pattern), "%s: expected an error with /%s/, got %s", what,
          pattern, ok and "success" or tostring(err))
end
local off = mixture { flux = false }
off:run { collisions = 500 }
refused(function() off:flux_joint {} end, "set flux = true first", "flux off")
refused(function() off:flux_joint { compartment = 3 } end, "compartment", "a compartment out of range")
refused(function() off:gate_crossings { species = "heavvy" } end, "no species named 'heavvy'", "a wrong species")
refused(function() off:partial_pressure { where = 1 } end, "where", "an unknown key")
local three = demon.new { species = { { name = "a", count = 20 }, { name = "b", count = 20 }, { name = "c", count = 20 } },
                          packing = 0.05, separators = { { x = 0.5, from = 0.25 } }, flux = true, seed = 1 }
three:run { collisions = 500 }
refused(function() three:flux_joint {} end, "one or two species only %(there are 3%)", "three species")
assert(#three:flux { compartment = 1 }.time == 61, "three species: the 1-D tallies as ever")
test.done()
