-- SPDX-License-Identifier: GPL-3.0-or-later
-- copy_perturb.lua — sim:copy() is exact, sim:perturb{} makes copies part.
--
-- The identities: a copy is the same state (every bit of every particle,
-- total and tally, written with %a) and runs on as the original does, bit
-- for bit, with saw-tooth walls and with thermal ones (the generator is
-- copied), the flux tallies on; running one leaves the other as it was.
-- A perturbation rotates every velocity: each disk's speed, so the
-- energy, is kept to round-off (a few ulps a disk: 1e-13 relative for
-- the sum), the positions are untouched, each rotation is within 8
-- standard deviations of its Gaussian (120 disks: a miss once in 10^13),
-- the same seed perturbs the same way bit for bit, and two seeds give
-- copies that part: the hard disks' chaos amplifies a 1e-9 rotation to
-- differences as large as the velocities themselves within 200
-- collisions per particle (a Lyapunov exponent of order one collision
-- per particle: e^200 >> 1e9).  Bad arguments are refused by name.

local T = require "testlib"


local function state(sim)
  local s = { sim:particles(), sim:totals(), sim:counts(), sim:walls(), sim:species() }
  if pcall(sim.flux, sim, { compartment = 1 }) then s[#s + 1] = sim:flux_joint { compartment = 1 } end
  return T.text(s)
end

local function mixture(walls, flux)
  return demon.new {
    species = { { name = "heavy", mass = 3, count = 60 }, { name = "light", mass = 1, count = 60 } },
    packing = 0.05, restitution = 0.9, walls = walls,
    separators = { { x = 0.5, from = 0.4 } }, seed = 7, flux = flux,
  }
end

-- ** A copy is the same state, and runs on as the original ************************

for _, case in ipairs {
  { "saw-tooth walls", { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } }, false },
  { "thermal walls, flux tallies", { bottom = { thermal = 1 }, top = { thermal = 1 } }, true },
} do
  local name, walls, flux = case[1], case[2], case[3]
  local sim = mixture(walls, flux)
  sim:run { per_particle = 30 }
  local c = sim:copy()
  T.eq(state(c), state(sim), name .. ": the copy is the same state")
  local before = state(sim)
  c:run { per_particle = 40 }
  T.eq(state(sim), before, name .. ": running the copy leaves the original as it was")
  sim:run { per_particle = 40 }
  T.eq(state(c), state(sim), name .. ": the copy runs on bit for bit as the original")
  local cc = c:copy()
  c:close()
  sim:run { time = 1.7 }
  cc:run { time = 1.7 }
  T.eq(state(cc), state(sim), name .. ": a copy of a copy, its parent closed, runs on as the original")
end

-- ** A perturbation keeps every speed and parts copies ********************************

local saw = { bottom = { sawtooth = 1 }, top = { sawtooth = 1 } }
local sim = mixture(saw, false)
sim:run { per_particle = 30 }
local angle = 1e-9
local a, b, a2 = sim:copy(), sim:copy(), sim:copy()
local p0 = sim:particles()
local e0 = sim:energy()
a:perturb { seed = 1, angle = angle }
b:perturb { seed = 2, angle = angle }
a2:perturb { seed = 1, angle = angle }
T.eq(state(a2), state(a), "the same seed perturbs the same way, bit for bit")
T.near_relative(a:energy(), e0, 1e-13, "the energy after a rotation of every velocity")
local pa = a:particles()
local worst_speed, worst_angle, moved = 0, 0, 0
for i = 1, #p0.x do
  local ux, uy, vx, vy = p0.vx[i], p0.vy[i], pa.vx[i], pa.vy[i]
  local s0, s1 = math.sqrt(ux ^ 2 + uy ^ 2), math.sqrt(vx ^ 2 + vy ^ 2)
  worst_speed = math.max(worst_speed, math.abs(s1 - s0) / s0)
  local turn = math.atan(ux * vy - uy * vx, ux * vx + uy * vy)
  worst_angle = math.max(worst_angle, math.abs(turn))
  moved = math.max(moved, math.abs(p0.x[i] - pa.x[i]), math.abs(p0.y[i] - pa.y[i]))
end
T.check(worst_speed <= 1e-15, "every speed kept to round-off: worst relative change %g", worst_speed)
T.check(worst_angle > 0 and worst_angle <= 8 * angle,
        "every rotation within 8 standard deviations (%g), not all zero: largest %g", 8 * angle, worst_angle)
T.check(moved <= 1e-12, "the positions untouched (to the round-off of bringing them to now): %g", moved)

-- the copies part: velocities as different as they are large
a:run { per_particle = 200 }
b:run { per_particle = 200 }
local qa, qb = a:particles(), b:particles()
local d2, v2 = 0, 0
for i = 1, #qa.x do
  d2 = d2 + (qa.vx[i] - qb.vx[i]) ^ 2 + (qa.vy[i] - qb.vy[i]) ^ 2
  v2 = v2 + qa.vx[i] ^ 2 + qa.vy[i] ^ 2
end
T.check(d2 > 0.5 * v2, "two perturbed copies part: |dv|^2 = %g against |v|^2 = %g", d2, v2)
-- angle 0 changes no velocity
local z = sim:copy()
z:perturb { seed = 3, angle = 0 }
local pz = z:particles()
local same = true
for i = 1, #p0.x do same = same and pz.vx[i] == p0.vx[i] and pz.vy[i] == p0.vy[i] end
T.check(same, "angle = 0 leaves every velocity as it was")

-- ** Bad arguments ***********************************************************
T.fails_plain("sim:perturb: angle: expected a number >= 0", z.perturb, z, { seed = 1, angle = -1 })
T.fails_plain("sim:perturb: angle: expected a number >= 0", z.perturb, z, { seed = 1, angle = 0 / 0 })
T.fails_plain("sim:perturb: seed is missing", z.perturb, z, { angle = 1e-9 })
T.fails_plain("sim:perturb: angle is missing", z.perturb, z, { seed = 1 })
T.fails_plain("sim:perturb: unknown key 'sed'", z.perturb, z, { sed = 1, angle = 1 })
T.fails_plain("sim:copy: expected no argument", z.copy, z, 1)
z:close()
T.fails_plain("attempt to use a closed demon.sim", z.copy, z)
T.done()
