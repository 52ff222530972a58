-- SPDX-License-Identifier: GPL-3.0-or-later
-- gravity_windows.lua — walls with windows under gravity, at the Lua level.
--
--  - demon.gravity_walls builds the separators it says it does, and refuses
--    what is not a wall.
--  - A shut wall (floor to ceiling, or with a window narrower than the
--    disks) lets nothing through: the populations stay what they were at every look, over a
--    long shaken run, and no disk ever overlaps a wall or another disk.
--  - An open window lets grains through at the effusion rate of an
--    equilibrium gas: crossings per unit time = sqrt(T/(2 pi m)) times the
--    number of centres per unit width in the band a centre can pass
--    (exact for hard disks in equilibrium, whose velocities are Maxwellian
--    at every place), within four standard errors of independent blocks.
--  - The flux tallies add up, across the resets a change of the floor
--    makes: for each compartment the time at every n sums to the time
--    elapsed, and the time-weighted populations sum to N.
--  - Saw-tooth floor and gravity, with windows: the energy balance
--    d(KE + PE) = injected - dissipated closes to round-off.
--  - A ring of compartments (periodic sides) conserves the grains and counts
--    each where it is, the compartment across the seam included.

local walls = require "demon.gravity_walls"
local flux = require "demon.gravity_flux"

local test = require "testlib"
local check, fails = test.check, test.fails

local function same_list(got, want, what)
  check(#got == #want, "%s: %d separators, expected %d", what, #got, #want)
  for i = 1, #want do
    for _, key in ipairs{ "x", "from", "to" } do
      check(math.abs(got[i][key] - want[i][key]) < 1e-15, "%s: separator %d %s = %.17g, expected %.17g",
        what, i, key, got[i][key], want[i][key])
    end
  end
end

-- ** The builders ************************************************************

same_list(walls.window{ x = 0.5, at = 0.1, width = 0.05 },
  { { x = 0.5, from = 0, to = 0.1 }, { x = 0.5, from = 0.15000000000000002, to = 1 } }, "window")
same_list(walls.window{ x = 0.3, at = 20, width = 4, height = 200 },
  { { x = 0.3, from = 0, to = 0.1 }, { x = 0.3, from = 0.12, to = 1 } }, "window in lengths")
same_list(walls.window{ x = 0.5, at = 0, width = 0.2 }, { { x = 0.5, from = 0.2, to = 1 } }, "window at the floor")
same_list(walls.window{ x = 0.5, at = 0.8, width = 0.2 }, { { x = 0.5, from = 0, to = 0.8 } }, "window at the ceiling")
same_list(walls.wall{ x = 0.5 }, { { x = 0.5, from = 0, to = 1 } }, "shut wall")
same_list(walls.wall{ x = 0.5, openings = { { at = 0.5, width = 0.1 }, { at = 0, width = 0.1 } } },
  { { x = 0.5, from = 0.1, to = 0.5 }, { x = 0.5, from = 0.6, to = 1 } }, "two openings, given in any order")
local row = walls.row{ k = 5, at = 0.1, width = 0.02 }
check(#row == 8, "a row of 5: 4 walls of 2 segments, got %d", #row)
check(math.abs(row[1].x - 0.2) < 1e-15 and math.abs(row[8].x - 0.8) < 1e-15, "a row of 5: walls at j/5")
local ring = walls.row{ k = 3, ring = true }
check(#ring == 3 and math.abs(ring[1].x - 1 / 6) < 1e-15 and math.abs(ring[3].x - 5 / 6) < 1e-15,
  "a ring of 3: shut walls at (j - 1/2)/3")
fails("whole height", walls.window, { x = 0.5, at = 0, width = 1 })
fails("overlap", walls.wall, { x = 0.5, openings = { { at = 0.1, width = 0.2 }, { at = 0.2, width = 0.1 } } })
fails("strictly between 0 and 1", walls.window, { x = 1, at = 0.1, width = 0.1 })
fails("above the ceiling", walls.window, { x = 0.5, at = 0.9, width = 0.2 })
fails("unknown key 'widht'", walls.window, { x = 0.5, at = 0.1, widht = 0.1 })
fails("both at and width", walls.row, { k = 3, at = 0.1 })

-- ** A shut wall lets nothing through **************************************

for _, shut in ipairs{
  { name = "floor to ceiling", seps = walls.wall{ x = 0.5 } },
  -- a window narrower than the disks: a centre would have to keep d/2 from
  -- both tips at once
  { name = "window narrower than a disk", seps = walls.window{ x = 0.5, at = 18, width = 0.9, height = 60 } },
} do
  local sim = demon.new{
    species = { { name = "a", count = 150 }, { name = "b", mass = 2, diameter = 1.4, count = 50 } },
    width = 60, height = 60, gravity = 0.5, restitution = 0.9, tc = 1e-4,
    walls = { bottom = { sawtooth = 2 } }, separators = shut.seps, seed = 7, flux = true,
  }
  local c0 = sim:counts()
  local looks = 0
  sim:run{ per_particle = 400, every = 4, call = function(s)
    local c = s:counts()
    for j = 1, 2 do
      check(c[j].a == c0[j].a and c[j].b == c0[j].b, "%s: compartment %d changed at t = %g", shut.name, j, s:time())
    end
    check(s:overlaps() == 0, "%s: overlaps at t = %g", shut.name, s:time())
    looks = looks + 1
  end }
  local t = sim:totals()
  for j = 1, 2 do
    local out = sim:flux{ compartment = j }.out
    for n = 1, #out do check(out[n] == 0, "%s: %d left compartment %d", shut.name, out[n], j) end
  end
  check(t.hits.face > 1000, "%s: the wall is hit (%d faces)", shut.name, t.hits.face)
  -- the particles really are where the counts say
  local p, n1 = sim:particles(), 0
  for i = 1, #p.x do if p.x[i] < 30 then n1 = n1 + 1 end end
  check(n1 == c0[1].total, "%s: %d particles on the left, counted %d", shut.name, n1, c0[1].total)
  check(looks == 100, "%s: 100 looks", shut.name)
end

-- ** An open window: the effusion rate of an equilibrium gas ******************
-- Elastic disks, elastic walls, gravity: an equilibrium gas, barometric.  A
-- window from 5 to 15 lets centres cross for 5.5 < y < 14.5.

do
  local H, W, g = 200, 100, 0.02
  local sim = demon.new{
    species = { { name = "a", count = 60 } }, width = W, height = H, gravity = g, temperature = 1,
    separators = walls.window{ x = 0.5, at = 5, width = 10, height = H }, seed = 11, flux = true,
  }
  sim:run{ time = 2e4 }                              -- to equilibrium
  local tally = flux.tally(sim)
  local ny = math.floor(H / 0.5)                       -- bins 0.5 high: the band is bins 11 .. 28
  local fields <close> = sim:fields{ nx = 2, ny = ny }
  -- grains that crossed the wall so far, either way: the departures tallied
  local function crossings()
    tally:collect()
    local _, out = tally:pooled()
    local sum = 0
    for n = 1, #out do sum = sum + out[n] end
    return sum
  end
  local blocks, nb, block_time = {}, 10, 1.5e4
  for b = 1, nb do
    local x0 = crossings()
    local Tsum, Tn = 0, 0
    sim:run{ time = block_time, every = 2, call = function(s)
      fields:sample()
      Tsum, Tn = Tsum + s:temperature(), Tn + 1
    end }
    blocks[b] = { crossings = crossings() - x0, T = Tsum / Tn }
  end
  -- measured: departures from compartment 1 per unit time, block by block
  -- (crossings in both directions, halved, for the blocks' spread)
  local grid = fields:grid()
  local band = 0
  for iy = 11, 28 do band = band + grid.number[iy * 2 + 1] + grid.number[iy * 2 + 2] end
  band = band / W                                        -- centres per unit width in the band
  local T = 0
  for b = 1, nb do T = T + blocks[b].T / nb end
  local want = math.sqrt(T / (2 * math.pi)) * band       -- one way, per unit time, both compartments' mean
  local rates, mean = {}, 0
  for b = 1, nb do rates[b] = blocks[b].crossings / 2 / block_time; mean = mean + rates[b] / nb end
  local var = 0
  for b = 1, nb do var = var + (rates[b] - mean) ^ 2 / (nb - 1) end
  local err = math.sqrt(var / nb)
  check(math.abs(mean - want) < 4 * err + 0.02 * want,
    "effusion: %.5f +- %.5f crossings per unit time one way, expected sqrt(T/2pi) x band = %.5f (T = %.4f)",
    mean, err, want, T)
  check(mean > 0.02, "the window is used: %.4f crossings per unit time", mean)
  print(string.format("effusion: %.5f +- %.5f one way per unit time, sqrt(T/2pi) x band = %.5f", mean, err, want))
  check(sim:overlaps() == 0, "no overlaps")
end

-- ** Saw-tooth floor, gravity, windows: the energy balance closes ***********
-- and the tallies survive changes of the floor (each resets the engine's).

do
  local sim = demon.new{
    species = { { name = "a", count = 300 } }, width = 150, height = 100, gravity = 1,
    restitution = 0.85, tc = 1e-4, walls = { bottom = { sawtooth = 1.5 } },
    separators = walls.row{ k = 3, at = 10, width = 4, height = 100 }, seed = 3, flux = true,
  }
  local tally = flux.tally(sim)
  local e0 = sim:energy() + sim:potential_energy()
  local t0 = sim:time()
  for _, v0 in ipairs{ 1.5, 2.5, 1.0 } do
    tally:collect()
    sim:set{ walls = { bottom = { sawtooth = v0 } } }
    sim:run{ collisions = 100000 }
    check(sim:overlaps() == 0, "no overlaps at v0 = %g", v0)
  end
  tally:collect()
  local t = sim:totals()
  local de = sim:energy() + sim:potential_energy() - e0
  local residual = de - (t.energy_in - t.energy_lost)
  local scale = e0 + t.energy_in + t.energy_lost
  check(math.abs(residual) < 1e-10 * scale,
    "d(KE + PE) = %.17g, injected - dissipated = %.17g (relative residual %.2e)", de, t.energy_in - t.energy_lost,
    residual / scale)
  local elapsed, weighted = sim:time() - t0, 0
  for c = 1, 3 do
    local time = tally:compartment(c)
    local st = 0
    for n = 1, #time do
      st = st + time[n]
      weighted = weighted + (n - 1) * time[n]
    end
    check(math.abs(st - elapsed) < 1e-9 * elapsed, "compartment %d: tallied time %.12g over resets, elapsed %.12g",
      c, st, elapsed)
  end
  check(math.abs(weighted / elapsed - 300) < 1e-9 * 300, "time-weighted populations sum to %.12g, N = 300",
    weighted / elapsed)
  local _, out = tally:pooled()
  local so = 0
  for n = 1, #out do so = so + out[n] end
  check(so > 100, "grains pass the windows (%d)", so)
end

-- ** A ring of compartments ***************************************************

do
  local sim = demon.new{
    species = { { name = "a", count = 120 } }, width = 90, height = 60, gravity = 0.3, temperature = 2,
    walls = { left = "periodic", right = "periodic" },
    separators = walls.row{ k = 3, at = 0, width = 10, height = 60, ring = true }, seed = 5, flux = true,
  }
  check(#sim:counts() == 3, "a ring of 3 compartments, got %d", #sim:counts())
  sim:run{ time = 3000, every = 1, call = function(s)
    local c = s:counts()
    check(c[1].total + c[2].total + c[3].total == 120, "grains kept in the ring")
  end }
  local out1 = sim:flux{ compartment = 1 }.out
  local left = 0
  for n = 1, #out1 do left = left + out1[n] end
  -- compartment 1 straddles the seam: its grains leave through both of its
  -- walls, on either side of the seam
  check(left > 50, "grains leave the compartment across the seam (%d)", left)
  local p = sim:particles()
  for i = 1, #p.x do
    local x = p.x[i]
    local want = (x < 15 or x >= 75) and 1 or (x < 45 and 2 or 3)
    check(p.compartment[i] == want, "grain at x = %g counted in compartment %d, expected %d", x, p.compartment[i], want)
  end
  check(sim:overlaps() == 0, "no overlaps in the ring")
end

test.done()
