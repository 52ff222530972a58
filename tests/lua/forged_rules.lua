-- SPDX-License-Identifier: GPL-3.0-or-later
-- forged_rules.lua — a checkpoint that holds what demon.new would refuse
-- is refused by the reader, with the rule demon.new gives (issue 22,
-- items 6 and 9: src/engine/bounds.c, one check for both).  Before, each
-- forged file below loaded: two species of one name, a periodic top over
-- a saw-tooth floor with a separator, a rebase period of 1 or 2^64 - 1, a
-- collapse window of 1 event, a time base of -1e300, and values that
-- overflow (a mass of 5e-324, a saw-tooth speed of 1e154, ...); a
-- compartment's running sums that are not its particles'; and a file of
-- many species cut short says so.
--
-- The fields are forged where the format puts them (src/engine/state.c,
-- "The fields of the file"): the payload after the 64-byte header holds
-- the species count (i32), the species (56 bytes each: a 32-byte name,
-- mass, diameter, count), the restitution (ns^2 doubles), from format 5
-- the inertias (ns doubles) and the roughness (ns^2 doubles), width and
-- height, the four walls (kind i32, v0, T), from format 6 their plates'
-- fields (amplitude, frequency, phase, loss, waveform i32: 36 bytes
-- each), the separators (a count, 80
-- bytes each), the grid (32 bytes), the particles (a count, 99 bytes
-- each with its cell order, then from format 5 their spins), the clock (base, now,
-- rebase_every, events since, tc, gravity, kin, mom, mass; then, from
-- format 5, the drag, the clock's local time and the sides' grips, and
-- from format 6 the plates' phases, 4 doubles), the
-- totals (280 bytes),
-- the guard (window, fraction, automatic, ...).

local test = require "testlib"
local slurp, spit, reseal = test.slurp, test.spit, test.reseal

local path = os.tmpname()
local sim = demon.new {
  species = { { name = "aa", count = 6 }, { name = "bb", count = 5, mass = 2 } },
  packing = 0.15, seed = 9,
  walls = { bottom = { sawtooth = 0.5 }, top = { sawtooth = 0.25 } },
  separators = { { x = 0.5, from = 0.4 } },
}
sim:run { collisions = 3000 }                 -- past a rebase: base > 0
sim:save(path)
local genuine = slurp(path)
local ns, nsep, n = 2, 1, sim:count()

local P = 64                                   -- the payload's first byte is P + 1
local species_at = P + 4
local alpha_at = species_at + 56 * ns
local box_at = alpha_at + 8 * ns * ns + 8 * ns + 8 * ns * ns   -- restitution, inertias, roughness
local walls_at = box_at + 16
local seps_at = walls_at + 4 * 20 + 4 * 36 + 4  -- the walls, their plates, the count
local grid_at = seps_at + 80 * nsep
local particles_at = grid_at + 32
local clock_at = particles_at + 8 + 99 * n + 8 * n              -- and the spins
local drag_at = clock_at + 104
local grips_at = drag_at + 16                 -- the sides' grips (format 5)
local totals_at = grips_at + 32 + 32          -- and the plates' phases (format 6)
local guard_at = totals_at + 280

-- The layout above is the file's: its fields hold what the sim says.
test.eq(string.unpack("<i4", genuine, P + 1), ns, "species count")
test.eq(string.unpack("<d", genuine, species_at + 32 + 1), 1.0, "species[1].mass")
test.eq(string.unpack("<d", genuine, walls_at + 2 * 20 + 4 + 1), 0.5, "walls.bottom v0")
test.eq(string.unpack("<I8", genuine, clock_at + 16 + 1), 32 * n + 1024, "rebase_every")
test.eq(string.unpack("<I8", genuine, guard_at + 1), 10 * n + 1000000, "the automatic guard window")
test.check(string.unpack("<d", genuine, clock_at + 1) > 0, "the base is past 0")
assert(demon.load(path):count() == n, "the genuine file loads")

-- A copy with bytes put at the 0-based offset `at`, resealed.
local function forge(at, bytes, d)
  d = d or genuine
  return reseal(d:sub(1, at) .. bytes .. d:sub(at + #bytes + 1))
end
local function refused(what, d, text)
  spit(path, d)
  test.fails_plain("demon.load: " .. path .. ": " .. text, demon.load, path)
end

local d = string.pack
refused("two species of one name", forge(species_at + 56, "aa\0"),
        "species[2].name: 'aa' is already the name of species[1]")
local top_periodic = forge(walls_at + 3 * 20, d("<i4", 1))
refused("a periodic top over a saw-tooth floor", top_periodic, "walls: top is periodic, so bottom must be too")
refused("periodic floor and top with a separator", forge(walls_at + 2 * 20, d("<i4", 1), top_periodic),
        "a separator is invalid")
refused("rebase every event", forge(clock_at + 16, d("<I8", 1)), "the clock is invalid")
refused("rebase never", forge(clock_at + 16, d("<I8", -1)), "the clock is invalid")
refused("an automatic window of 1", forge(guard_at, d("<I8", 1)),
        "collapse_guard: an automatic window of 1 events is not 10 N + 1000000")
refused("a window of 1 set by hand", forge(guard_at + 16, d("<i4", 0), forge(guard_at, d("<I8", 1))),
        "collapse_guard.events: expected 0 (off) or at least 1000, got 1")
-- (the first check to see it: the clock, or the flux tallies whose times it precedes)
refused("a time base of -1e300", forge(clock_at, d("<d", -1e300)), "")
refused("a mass of 5e-324", forge(species_at + 32, d("<d", 5e-324)),
        "species[1].mass: 4.94066e-324 is outside [1e-30, 1e+30]")
refused("a mass of 1e300", forge(species_at + 56 + 32, d("<d", 1e300)),
        "species[2].mass: 1e+300 is outside [1e-30, 1e+30]")
refused("a saw-tooth of 1e154", forge(walls_at + 2 * 20 + 4, d("<d", 1e154)),
        "a wall is invalid")
refused("a saw-tooth wall turned thermal at 1e308",
        forge(walls_at + 3 * 20, d("<i4", 3) .. d("<d", 0) .. d("<d", 1e308)), "a wall is invalid")
refused("an asymmetric restitution", forge(alpha_at + 8, d("<d", 0.5)),
        "restitution: expected a symmetric matrix, but [1][2] = 0.5 and [2][1] = 1")
refused("an inertia of 2", forge(alpha_at + 8 * ns * ns, d("<d", 2)),
        "species[1].inertia: expected a number in (0, 1], got 2")
refused("a roughness of 1.5", forge(alpha_at + 8 * ns * ns + 8 * ns, d("<d", 1.5)),
        "roughness[1][1]: expected a number in [-1, 1], got 1.5")
refused("a spin of nan", forge(particles_at + 8 + 99 * n, d("<d", 0 / 0)), "a particle's spin is invalid")
refused("gravity 1e300", forge(clock_at + 40, d("<d", 1e300)), "gravity: 1e+300 is outside [1e-30, 1e+30] (or 0)")
refused("a drag of 1e300", forge(drag_at, d("<d", 1e300)), "bad drag")
refused("a negative drag", forge(drag_at, d("<d", -0.5)), "bad drag")
refused("drag with gravity", forge(drag_at, d("<d", 0.1), forge(clock_at + 40, d("<d", 1))), "bad drag")
refused("no drag and a clock of its own", forge(drag_at + 8, d("<d", 1)), "bad clock")
refused("a grip of 3", forge(grips_at + 2 * 8, d("<d", 3)), "a wall is invalid")
-- a disk's m v^2 of 10^200: more than 2^64 events of a run could give it
refused("a disk at 1e100", forge(particles_at + 8 + 16, d("<d", 1e100)),
        "a particle's m v^2 is above 1e150")
-- a finite total no run reaches: 10^3 more collisions could carry it to inf
refused("a kinetic integral of 1e300", forge(totals_at + 272 - 32 - 8, d("<d", 1e300)),
        "a running total is not finite (or above 1e250")

-- A compartment's running sums (kept with the flux tallies, 128 bytes
-- each: kin xx, xy, yy, mom x, y, mass, ...; last in the file before the
-- pairs' restitution laws, 20 bytes each, and the random generator's
-- 8 + 5000 bytes) are those of its particles, carried to
-- the present under gravity: a forged mass or kinetic sum is refused.
local flux = demon.new { species = { { name = "a", count = 12 }, { name = "b", count = 8, mass = 2 } },
                         packing = 0.15, gravity = 0.2, flux = true, seed = 4,
                         separators = { { x = 0.5, from = 0.3 } } }
flux:run { collisions = 2000 }
flux:save(path)
local fg = slurp(path)
local laws = 20 * 2 * 2                        -- format 5: the pairs' laws, then the generator
local last_share = #fg - 5008 - laws - 128
test.eq(string.unpack("<I8", fg, #fg - 5008 + 1), 5000, "the generator's size after the shares")
assert(demon.load(path):count() == 20, "the genuine file with its shares loads")
local sums = "a compartment's running sums (kinetic tensor, momentum, mass) are not those of its particles"
refused("a compartment's mass", forge(last_share + 40, d("<d", 1e3), fg), sums)
refused("a compartment's kinetic sum", forge(last_share, d("<d", 1e3), fg), sums)
-- when each compartment's population last changed, after the flux flag
-- (the guard's 44 bytes after the totals): a time to come tallied a
-- negative time held, which the next load refused (3 of forged.lua's files)
local flux_at = P + 4 + 56 * 2 + 8 * 4 + 8 * 2 + 8 * 4 + 16 + 80 + 4 * 36 + 4 + 80 + 32 + 8 + 99 * 20 + 8 * 20 + 104 + 16 + 32 + 32 + 280 + 44
test.eq(string.unpack("<i4", fg, flux_at + 1), 1, "the flux flag")
local since = string.unpack("<d", fg, flux_at + 4 + 1)
test.check(since >= 0 and since <= flux:time(), "compartment 1 changed at %g, in the run so far", since)
refused("a compartment changed in the future", forge(flux_at + 4, d("<d", 1e300), fg), "bad flux tallies")

-- A file of 512 species cut inside its species, restitution or walls,
-- its length and checksum made right: "truncated" (it said "bad separator
-- count", the first field checked after the zeros read past the end).
local sp = {}
for k = 1, 512 do sp[k] = { name = "s" .. k, count = k == 1 and 3 or 0 } end
demon.new({ species = sp, packing = 0.01 }):save(path)
local many = slurp(path)
for _, cut in ipairs { P + 1000, P + 4 + 56 * 512 + 100, P + 4 + 56 * 512 + 8 * 512 * 512 + 20 } do
  refused("512 species cut at " .. cut, reseal(many:sub(1, cut)), "truncated")
end
os.remove(path)
test.done()
