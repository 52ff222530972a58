-- SPDX-License-Identifier: GPL-3.0-or-later
-- The flagship: the "Maxwell demon" of Barrat & Trizac (2003) for a granular
-- mixture.  Equal numbers of heavy and light inelastic disks (same diameter)
-- are shaken by two saw-tooth walls in a square box split by a wall at
-- x = S/2 that runs from y0 = 0.4 L up to the ceiling.  Above a threshold in N
-- the symmetry breaks: one compartment becomes dense, cold and rich in heavy
-- grains, and the system flips between the two asymmetric states at random.
--
--   demon scenarios/maxwell_demon.lua [N] [mass_ratio] [collisions_per_particle] [seed]
--
-- Defaults: N = 1000, mass ratio 3, 4000 collisions per particle (a few
-- seconds), seed 1.  Prints, every 100 collisions per particle, the population
-- of each compartment and the asymmetries eps = (N - 2 N_left) / (2N).

-- A word that is not the number expected is refused (exit status 2), not
-- taken for the default; --help lists the four.
local args = require "demon.args"
local o = args.parse(arg, {
  about = "The flagship: the Maxwell demon of Barrat & Trizac (2003), its populations every 100 collisions per particle.",
  positional = {
    { "N", 1000, "the number of grains", args.whole(2) },
    { "mass_ratio", 3, "the mass ratio of heavy to light", args.positive },
    { "collisions_per_particle", 4000, "the length of the run", args.nonnegative },
    { "seed", 1, "the seed", args.whole(0) },
  },
  cost = "N/2 x collisions_per_particle collisions at about 1e6 a second of one core (the defaults: 2 s)",
})
local N, ratio, length, seed = o.N, o.mass_ratio, o.collisions_per_particle, o.seed

local sim = demon.new{
  species = {
    { name = "heavy", mass = ratio, diameter = 1, count = N // 2 },
    { name = "light", mass = 1,     diameter = 1, count = N - N // 2 },
  },
  packing = 0.015, aspect = 1,          -- the paper's mean packing fraction, L = S
  restitution = 0.9,                    -- alpha_ij = 0.9 for every pair
  walls = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } },  -- sides elastic
  separators = { { x = 0.5, from = 0.4, to = 1.0 } },              -- y0 = 0.4 L
  seed = seed,
}

local width, height = sim:box()
print(string.format("# Maxwell demon: N = %d (%d heavy of mass %g, %d light), box %.1f x %.1f, alpha = 0.9, seed %d",
  N, N // 2, ratio, N - N // 2, width, height, seed))
print("# coll/part      time  left: heavy light  right: heavy light      eps  eps_heavy  eps_light")

local function report(s)
  local c = s:counts()
  local eps, by = s:asymmetry()
  print(string.format("%11.0f %9.1f   %5d %5d        %5d %5d   %+7.3f    %+7.3f    %+7.3f",
    s:per_particle(), s:time(), c[1].heavy, c[1].light, c[2].heavy, c[2].light,
    eps, by.heavy, by.light))
end

report(sim)
local t0 = os.clock()
local stats = sim:run{ per_particle = length, every = 100, call = report }
local seconds = os.clock() - t0
print(string.format("# %d collisions in %.2f s (%.3g per second); energy in %.6g, dissipated %.6g",
  stats.collisions, seconds, stats.collisions / seconds, stats.energy_in, stats.energy_lost))
return sim
